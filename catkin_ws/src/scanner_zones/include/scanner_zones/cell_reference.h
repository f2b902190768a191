// What the scanners see that belongs in the cell and is not an intruder (paper section 4.2: the
// scanners' reference contour, with "muting" of the robot and the sliding plate): the cell
// description cut at the scan plane, the robot, the track carriage and the doors where the joint
// states put them, every surface grown by a tolerance.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"
#include "cell_model/robot_parts.h"
#include "scanner_zones/geometry.h"

namespace scanner_zones
{

struct ReferenceConfig
{
  double plane_height_m = 0.5;   ///< height of the scan plane above the floor (the scanners' height)
  double band_m = 0.05;          ///< half-thickness of the slab cut around the plane (beam size, mounting)
  double tolerance_m = 0.05;     ///< a scan point this close to a reference surface belongs to it (m)
  double resolution_m = 0.01;    ///< of the reference raster (m)
  Eigen::Vector2d min_xy{ -4.0, -3.5 };  ///< the raster covers [min_xy, max_xy] (cell frame, m);
  Eigen::Vector2d max_xy{ 4.0, 3.5 };    ///< outside it nothing is reference
  void validate() const;                 ///< throws std::invalid_argument naming the field
};

/// Not thread-safe. Built once from the description (the collision meshes, which the simulator's
/// rays hit too); update() moves the robot, the tools and the doors.
class CellReference
{
public:
  /// `robot`: the links that move with the robot and the tools; every other link with collision
  /// geometry is static or moved by its own joints (the doors). Throws cell_model::ModelError for
  /// a mesh that does not load, std::invalid_argument for a bad config.
  CellReference(const cell_model::CellModel& model, const cell_model::RobotParts& robot, const ReferenceConfig& config);
  ~CellReference();

  /// Every movable joint of the description must be in `q` (finite), `mounted_tool` one of the
  /// tools or "": throws cell_model::ModelError naming what is missing otherwise. Cheap when
  /// nothing moved.
  void update(const cell_model::JointPositions& q, const std::string& mounted_tool);
  bool ready() const { return ready_; }

  /// Where the description's root link sits in the cell frame (the TF from `cell` to it: a stock
  /// support package's root is placed by a TF, not at the cell's origin). Identity by default;
  /// the static outlines are cut again when it changes, the moving ones at the next update().
  void setRootPose(const Eigen::Isometry3d& cell_T_root);
  const Eigen::Isometry3d& rootPose() const { return cell_T_root_; }

  /// Whether a scan point at `p` (cell frame, m) belongs to the cell; only after update().
  bool isReference(const Eigen::Vector2d& p) const;
  /// The robot (with its mounted tool) projected onto the floor: the convex hull of its shapes'
  /// bounding boxes (a little larger than the meshes: d_0 errs on the short side).
  const Polygon& robotFootprint() const { return footprint_; }
  const Region& robotFootprintRegion() const { return footprint_region_; }
  /// The cut at the scan plane as outlines, static parts and moving parts (these grown by the
  /// tolerance already), for rviz.
  std::vector<Polygon> outlines() const;

private:
  void drawPieces(const std::vector<Polygon>& pieces, cv::Mat& raster) const;
  cv::Point toRaster(const Eigen::Vector2d& p) const;  // column = x, row = y
  std::vector<Polygon> cut(const std::vector<std::size_t>& shapes, const std::vector<Eigen::Isometry3d>& link_poses) const;

  void cutStatic();

  ReferenceConfig config_;
  Eigen::Isometry3d cell_T_root_ = Eigen::Isometry3d::Identity();
  const cell_model::RobotParts& robot_;
  cell_model::CellModel model_;
  std::vector<cell_model::LinkShape> shapes_;
  std::vector<Eigen::AlignedBox3d> boxes_;  // per shape, in the shape's frame
  struct MovingCut
  {
    bool valid = false;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    Polygon outline;  // grown by the tolerance
  };
  std::vector<MovingCut> moving_cache_;  // per shape
  std::vector<std::size_t> static_shapes_, moving_shapes_;
  std::vector<std::string> moving_joints_;
  cv::Mat static_raster_, moving_raster_;  // CV_8U, 255 = reference; row = y, column = x
  std::vector<Polygon> static_outlines_, moving_outlines_;
  Polygon footprint_;
  Region footprint_region_;
  cv::Rect moving_dirty_{ 0, 0, 0, 0 };  // where the moving raster has something drawn
  cell_model::JointPositions last_q_;
  std::string last_tool_;
  bool ready_ = false;
};

}  // namespace scanner_zones
