// The calibration check of an inner camera: its live depth compared with the static cell (walls,
// floor, table, track, parked tools) rendered from its calibrated pose. The static scene does not
// move, so where the camera sees it the two must agree to within the sensor's noise; a camera
// knocked off its calibration sees it shifted. The check gives
//  - the residual: the median distance (along the model surface's normal) between the live points
//    and the model at the calibrated pose, in mm, and
//  - the pose error: the rigid motion that best aligns the live points with the model (projective
//    point-to-plane ICP, robust weights), i.e. how far and by what angle the camera has moved,
// and flags the camera when either exceeds its limit. Pixels that show the robot, or anything in
// front of the static scene (a person, a part), are left out: people walking through the view do
// not move the static scene, whatever they do to the distance. ROS-free; metres and radians inside,
// the figures in mm and degrees as a person reads them.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "depth_safety/depth_distance.h"
#include "cell_model/depth_traits.h"

namespace depth_safety
{

struct CalibrationConfig
{
  bool enabled = true;
  double period_s = 0.5;             ///< data seconds between two checks of a camera
  int pixel_step = 4;                ///< every n-th pixel in u and v is used
  double max_range_m = 4.0;          ///< static scene farther than this is left out (noise grows with depth squared)
  double foreground_m = 0.15;        ///< live this far in front of the model: something in front of the static scene
  double robot_margin_m = 0.05;      ///< model pixels with the robot less than this behind them (or in front) are left out
  double association_m = 0.15;       ///< ICP: pairs farther apart than this along the normal carry no weight (first pass)
  double final_association_m = 0.04; ///< ... shrinking to this by the last pass
  int iterations = 10;
  std::size_t min_points = 300;      ///< fewer static points: the check cannot decide
  double max_translation_mm = 10.0;  ///< pose error limits: a camera moved by more is a camera fault
  double max_rotation_deg = 0.5;
  double max_residual_mm = 12.0;     ///< median residual at the calibrated pose limit
  int confirm_checks = 2;            ///< consecutive failing checks before the camera is faulted (one bad frame is not)
  void validate() const;             ///< throws std::invalid_argument naming the field
};

struct CalibrationResult
{
  bool decided = false;   ///< enough static scene was seen to judge
  bool ok = true;         ///< within the limits (or undecided)
  std::size_t points = 0; ///< static-scene points the figures are over
  std::size_t candidates = 0;  ///< sampled pixels where the model shows the static scene
  double residual_mm = std::numeric_limits<double>::quiet_NaN();          ///< median at the calibrated pose
  double aligned_residual_mm = std::numeric_limits<double>::quiet_NaN();  ///< median after the pose correction
  double translation_mm = std::numeric_limits<double>::quiet_NaN();       ///< pose error, |t|
  double rotation_deg = std::numeric_limits<double>::quiet_NaN();         ///< pose error, angle
  /// Maps live points (optical frame as calibrated) onto the model: the camera's true pose is
  /// calibrated * correction.
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  std::string reason;  ///< why not ok, or why undecided
};

/// One check. live: the camera's depth in its encoding (`live_step` bytes per row); model_m: the
/// static cell rendered exactly (no padding, no lateral spreading) at the calibrated pose, metres,
/// 0 or NaN where nothing; robot_m: the robot's (padded) render, 0 or NaN where none, or nullptr.
/// Model and robot images are intrinsics.width floats per row.
CalibrationResult checkCalibration(const float* live_m, std::size_t live_step, const float* model_m, const float* robot_m,
                                   const PinholeIntrinsics& intrinsics, const CalibrationConfig& config);

/// The live image in any encoding of depth_traits.h (converted to metres, invalid pixels as NaN).
template <typename T>
CalibrationResult checkCalibration(const T* live, std::size_t live_step, const float* model_m, const float* robot_m,
                                   const PinholeIntrinsics& intrinsics, const CalibrationConfig& config)
{
  std::vector<float> metres(static_cast<std::size_t>(intrinsics.width) * intrinsics.height);
  for (int v = 0; v < intrinsics.height; ++v)
  {
    const T* row = reinterpret_cast<const T*>(reinterpret_cast<const std::uint8_t*>(live) + v * live_step);
    float* out = metres.data() + static_cast<std::size_t>(v) * intrinsics.width;
    for (int u = 0; u < intrinsics.width; ++u)
      out[u] = cell_model::DepthTraits<T>::valid(row[u]) ? cell_model::DepthTraits<T>::toMetres(row[u]) : std::numeric_limits<float>::quiet_NaN();
  }
  return checkCalibration(metres.data(), static_cast<std::size_t>(intrinsics.width) * sizeof(float), model_m, robot_m,
                          intrinsics, config);
}

/// Whether a frame stamped stamp_s is due for a check when the last was at last_s (data time; a
/// stamp going back by more than a second, a looping bag, restarts the cadence).
bool calibrationDue(const CalibrationConfig& config, double last_s, double stamp_s);

/// The verdicts over time: a camera is faulted after confirm_checks failing checks in a row and
/// cleared by the first passing one; undecided checks change nothing.
class CalibrationMonitor
{
public:
  explicit CalibrationMonitor(const CalibrationConfig& config);
  /// Whether a check is due for a frame stamped stamp_s (data time; a stamp going back restarts).
  bool due(double stamp_s) const;
  void onResult(double stamp_s, const CalibrationResult& result);
  bool faulted() const { return failing_ >= config_.confirm_checks; }
  /// "calibration check: camera moved 48 mm, 2.0 deg (static scene residual 23 mm over 2400 points)"
  std::string reason() const;
  const CalibrationResult& last() const { return last_; }
  bool hasResult() const { return has_result_; }
  std::uint64_t checks() const { return checks_; }

private:
  CalibrationConfig config_;
  double last_check_s_ = -std::numeric_limits<double>::infinity();
  int failing_ = 0;
  bool has_result_ = false;
  CalibrationResult last_, last_failing_;
  std::uint64_t checks_ = 0;
};

/// "camera moved 48 mm, 2.0 deg (static scene residual 23 mm over 2400 points)"
std::string describe(const CalibrationResult& result);

}  // namespace depth_safety
