// The virtual depth image of the robot (paper section 6.1): the robot's meshes, padded for
// conservative filtering, placed by forward kinematics and rendered for a pinhole camera; and the
// virtual depth image of the static cell around it (the background), so that the filter leaves
// only what does not belong in the cell (people, foreign objects) as obstacles.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"
#include "cell_model/robot_parts.h"
#include "depth_render/depth_renderer.h"

namespace depth_safety
{

/// Enlarges every robot mesh: each vertex moves `offset_m` along its normal (the average of the
/// normals of its faces), then the mesh is scaled by `scale` about its centroid. Offset 0 and
/// scale 1 give the exact model.
struct PaddingConfig
{
  double offset_m = 0.02;
  double scale = 1.0;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// The minimum of the valid (> 0) depths within `radius_px` pixels (a square window) of each
/// pixel; 0 where there is none. Used on the background so that a surface edge jittering by a
/// pixel or two in the real image still lies behind the (nearer) background there.
void nearestWithin(const cv::Mat& depth_m, int radius_px, cv::Mat& out);

/// A mesh moved outwards along its vertex normals by `offset_m`, then scaled about its centroid.
cell_model::TriangleMesh padMesh(const cell_model::TriangleMesh& mesh, const PaddingConfig& padding);

class RobotDepthModel
{
public:
  /// `robot_links`: the links that are the robot (e.g. the subtree of the track carriage);
  /// `tool_links`: links that are the robot while mounted on `mount_link`. Collision meshes are
  /// used (the low-poly render meshes). Throws cell_model errors naming a mesh that does not load.
  RobotDepthModel(const cell_model::CellModel& model, const std::vector<std::string>& robot_links,
                  const std::vector<std::string>& tool_links, const std::string& mount_link, const PaddingConfig& padding,
                  int max_width, int max_height);

  /// Renders the robot at joint positions `q` (every joint that moves a robot link must be there
  /// and finite, otherwise cell_model::ModelError names it) with `mounted_tool` ("" = none) seen
  /// from a camera whose optical frame has pose `cell_T_optical`. depth_m: CV_32FC1 metres,
  /// 0 where there is no robot, aligned pixel for pixel with the camera.
  /// `link_labels` (optional): CV_16UC1, 1 + the index in partLinks() of the robot part seen at
  /// each pixel, 0 where there is no robot.
  /// Only the pixels inside the projection of the parts' bounding boxes are rasterised and read
  /// back (depth_render::projectedBounds; the rest is 0): the same images as a whole-image render,
  /// byte for byte, at a fraction of the cost when the robot fills a fraction of the view.
  void render(const depth_render::PinholeCamera& camera, const Eigen::Isometry3d& cell_T_optical,
              const cell_model::JointPositions& q, const std::string& mounted_tool, cv::Mat& depth_m,
              cv::Mat* link_labels = nullptr);
  /// render() drawing the whole image (the reference the region render is tested against).
  void setWholeImage(bool whole) { whole_image_ = whole; }

  /// Renders the static cell: every link with geometry that is neither a robot link nor a tool
  /// (cabin, floor, table, part, depot, doors at their positions in `q`, missing joints at 0),
  /// and the tools that are not mounted, at their parked poses. Exact meshes (no padding).
  /// depth_m: CV_32FC1 metres, 0 where nothing is hit.
  void renderBackground(const depth_render::PinholeCamera& camera, const Eigen::Isometry3d& cell_T_optical,
                        const cell_model::JointPositions& q, const std::string& mounted_tool, cv::Mat& depth_m);

  /// The joints that move robot links (what `q` must hold).
  const std::vector<std::string>& requiredJoints() const { return parts_info_.requiredJoints(); }
  /// The joints that move background links (the doors).
  const std::vector<std::string>& backgroundJoints() const { return background_joints_; }
  /// The robot's parts: the meaning of the link labels.
  const cell_model::RobotParts& parts() const { return parts_info_; }

private:
  struct Part
  {
    std::size_t part;  // index in parts_info_.links() (unused for the background)
    std::string link;
    depth_render::MeshId mesh;
    Eigen::Isometry3d origin;
    Eigen::AlignedBox3f bounds;  // of the mesh as uploaded (padded for the robot), in its own frame
  };
  cell_model::RobotParts parts_info_;
  std::vector<Part> parts_;          // robot and tool meshes (padded)
  std::vector<Part> background_;     // static links (unpadded)
  std::vector<Part> parked_tools_;   // tools in the background when not mounted (unpadded)
  std::vector<std::string> background_joints_;
  depth_render::DepthRenderer renderer_;
  depth_render::RenderOutput output_;
  bool whole_image_ = false;
};

}  // namespace depth_safety
