// People in front of a door, from one outer depth camera: each valid pixel back-projected into the
// cell frame with the camera's known pose, the floor, everything on the cell's side of the door
// plane, out of range or part of the static background removed, and what is left grouped by
// where it stands on the floor, a group with two heads split between them. ROS-free.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "cell_model/pinhole.h"

namespace gesture_tracking
{

/// A pinhole depth camera and where it is (the calibrated pose from TF).
struct DepthCamera : cell_model::PinholeIntrinsics
{
  Eigen::Isometry3d cell_T_optical = Eigen::Isometry3d::Identity();  ///< optical frame (z along the view) in `cell`
};

struct SegmentationConfig
{
  double min_range_m = 0.5, max_range_m = 4.5;  ///< pixels outside are ignored (Kinect V2 range)
  double floor_margin_m = 0.06;                 ///< points this low are the floor (cell z = 0)
  double max_height_m = 2.6;                    ///< above this: not a person (the wall, the camera's mount)
  /// Where gestures count, in the cell frame (m): one edge is the door plane (the cabin wall), so
  /// that nothing inside the cell is taken for an operator.
  Eigen::Vector2d region_min{ -7.0, -3.0 }, region_max{ -2.6, 3.0 };
  double grid_cell_m = 0.1;          ///< floor grid that groups points into people
  double min_person_height_m = 0.9;  ///< a group whose top is lower is not a person (a seated one is ~1.3 m)
  int min_points = 150;              ///< fewer points: noise, or a person mostly out of view
  int pixel_step = 1;                ///< use every n-th pixel in both directions (1: all)
  /// Background model of the empty scene: a pixel whose depth has stayed within
  /// background_tolerance_m for background_static_s (data time) belongs to the scene (a parked
  /// trolley), not to a person; anything nearer than it by background_margin_m is foreground again.
  double background_static_s = 120.0;
  double background_tolerance_m = 0.03;
  double background_margin_m = 0.1;
  void validate() const;  ///< throws std::invalid_argument naming the key
};

/// One person's points, cell frame.
struct PersonCloud
{
  std::vector<Eigen::Vector3f> points;  ///< m
  std::vector<float> pixel_area_m2;     ///< each point's footprint on a surface facing the camera, (d/fx)(d/fy)
  Eigen::Vector2d floor_xy{ 0, 0 };     ///< the mean of the points' x, y (m)
  double top_m = 0.0;                   ///< highest point (m)
  /// Some of its pixels lie on the image's left, right or top edge: part of the person may be
  /// out of view (at the sides of a camera looking down, the head leaves the image first), so
  /// its top need not be its head, nor a high point its hand.
  bool cut_by_image_edge = false;
};

/// The background model and the segmentation of one camera. Not thread-safe; one per camera.
class PersonSegmenter
{
public:
  PersonSegmenter(const SegmentationConfig& config, const DepthCamera& camera);

  /// The pose changed (TF): takes effect with the next frame.
  void setCameraPose(const Eigen::Isometry3d& cell_T_optical) { camera_.cell_T_optical = cell_T_optical; }
  const DepthCamera& camera() const { return camera_; }

  /// The people in one frame (CV_16UC1 mm with 0 invalid, or CV_32FC1 m with NaN invalid; the
  /// size of the camera), largest first. stamp_s is the frame's data time; it drives the
  /// background model. Throws std::invalid_argument on another type or size.
  std::vector<PersonCloud> segment(const cv::Mat& depth, double stamp_s);

  /// Pixels the background model holds as the static scene, in the last frame.
  std::size_t backgroundPixels() const { return background_pixels_; }

private:
  template <typename T>
  void collect(const cv::Mat& depth, double stamp_s);
  /// Splits the groups that hold more than one head (people standing closer than the grid
  /// separates): returns the new number of labels.
  int splitAtHeads(int labels, int grid_w, int grid_h);

  SegmentationConfig config_;
  DepthCamera camera_;
  std::vector<float> background_depth_;  ///< per pixel: the depth it has held ...
  std::vector<double> background_since_; ///< ... since this data time
  std::size_t background_pixels_ = 0;
  // Per frame (kept to avoid allocations).
  std::vector<Eigen::Vector3f> points_;
  std::vector<float> areas_;
  std::vector<int> cells_;
  std::vector<char> on_edge_;  ///< per point: its pixel is on the image's left, right or top edge
  std::vector<int> cell_count_, cell_label_;
};

}  // namespace gesture_tracking
