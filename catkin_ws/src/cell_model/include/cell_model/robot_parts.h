// The robot's parts: which links of a cell description are the robot (its links and the tools
// mounted on it) and where each is at given joint positions. Used by every pipeline that tells
// the robot from the rest of the cell (the depth cameras' filter and distance, the scanners'
// reference of the static cell).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"

namespace cell_model
{

/// The robot's parts for the depth-space pipeline: the robot links and the tools that are the
/// robot while mounted on `mount_link`; where each part is at given joint positions. A part's
/// index is its link label minus 1 in the virtual images (robot links first, then the tools).
/// Cheap to copy; no rendering.
class RobotParts
{
public:
  /// Throws ModelError when a link or the mount link is not in the description.
  RobotParts(const CellModel& model, const std::vector<std::string>& robot_links,
             const std::vector<std::string>& tool_links, const std::string& mount_link);

  const std::vector<std::string>& links() const { return links_; }
  bool isTool(std::size_t part) const { return part >= robot_link_count_; }
  /// The joints that move robot links (what `q` must hold).
  const std::vector<std::string>& requiredJoints() const { return required_joints_; }
  /// Throws ModelError naming a required joint that is missing from `q` or not finite.
  void checkJoints(const JointPositions& q) const;
  /// cell_T_link of every part (index as links()) at `q`: a mounted tool at the mount link, a
  /// tool that is not mounted at its parked pose. Throws when `mounted_tool` is not a tool.
  std::vector<Eigen::Isometry3d> poses(const JointPositions& q, const std::string& mounted_tool) const;
  /// new_T_old of every part in the camera's optical frame, for moveRobotPoints(): how each part
  /// moved between two sets of poses (as from poses()); `cell_T_optical` places the camera.
  static std::vector<Eigen::Isometry3f> motionInCamera(const std::vector<Eigen::Isometry3d>& old_poses,
                                                       const std::vector<Eigen::Isometry3d>& new_poses,
                                                       const Eigen::Isometry3d& cell_T_optical);
  const CellModel& model() const { return model_; }
  const std::string& mountLink() const { return mount_link_; }

private:
  CellModel model_;
  std::vector<std::string> links_;
  std::size_t robot_link_count_ = 0;
  std::string mount_link_;
  std::vector<std::string> required_joints_;
};

/// The joints that move any of `links` (towards the root of the description).
std::vector<std::string> jointsMoving(const CellModel& model, const std::vector<std::string>& links);

}  // namespace cell_model
