// The cell as a Bullet collision world: every link of the description (robot, track, doors,
// fixtures, tools) and the people, for laser-scanner rays and true human-robot distances.
#pragma once

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"
#include "human_model/person.h"

namespace cell_sim
{

/// Closest points between one person and the robot (cell frame, metres).
struct PersonRobotDistance
{
  double distance_m = 0.0;  ///< 0 when touching or penetrating
  Eigen::Vector3d robot_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d person_point = Eigen::Vector3d::Zero();
  std::string robot_link;
  std::string person_part;
};

/// Owns the Bullet objects. Link shapes come from the description's collision meshes. Each mesh
/// is split into its connected components; each component is treated as convex for distances
/// (the project's generated meshes are unions of convex solids), while rays hit the exact
/// triangles. Not thread-safe: one owner updates poses and queries.
class CellWorld
{
public:
  /// `robot_links`: the links that count as the robot for distances (the mounted tool is added
  /// through setMountedTool). Throws cell_model errors naming a mesh that does not load.
  CellWorld(const cell_model::CellModel& model, const std::vector<std::string>& robot_links);
  ~CellWorld();
  CellWorld(const CellWorld&) = delete;
  CellWorld& operator=(const CellWorld&) = delete;

  /// Places every link (poses in the cell frame, e.g. from CellModel::linkPoses).
  void setLinkPoses(const cell_model::LinkPoses& poses);
  /// The tool link that is on the flange counts as robot ("" = none).
  void setMountedTool(const std::string& tool_link);

  /// Adds a person; returns its index. The shapes are copied.
  std::size_t addPerson(const std::string& name, const std::vector<human_model::PartShape>& shapes);
  /// Places a person's parts; parts not listed are removed from the world (absent, e.g. the open
  /// hand while the fist is shown). An empty list takes the person out of the world.
  void setPersonParts(std::size_t person, const std::vector<human_model::PlacedPart>& parts);
  std::size_t personCount() const;

  /// Distance of a ray from `from` towards `to` to the first surface, or a negative value when
  /// nothing is hit up to `to`.
  double castRay(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;
  /// Ranges (m) of a planar scan in the x-y plane of `sensor_in_cell`: beam i at angle
  /// angle_min + i*increment from its x axis. No hit within max_range gives +infinity.
  /// Shapes of link `ignore_link` (the scanner's own housing) are not hit.
  std::vector<float> castScan(const Eigen::Isometry3d& sensor_in_cell, double angle_min, double increment,
                              std::size_t beams, double max_range, const std::string& ignore_link = "") const;
  /// True minimum distance between a present person and the robot (with the mounted tool).
  /// distance_m is +infinity when the person is not in the world.
  PersonRobotDistance personRobotDistance(std::size_t person) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cell_sim
