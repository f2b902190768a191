// From per-camera distances to what the safety manager needs: the minimum over the working
// cameras, the velocity scaling of eq. 10, the ISO/TS 15066 protective separation distance, and
// the discontinuity check of section 6.3. ROS-free; times in seconds (data stamps for "how old
// is the data", steady time for "is the input alive").
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace depth_safety
{

/// ISO/TS 15066 speed and separation monitoring, constant-speed form:
/// S_p = v_h (T_R + T_S) + v_r T_R + B + C + Z_d + Z_r, with B = v_r T_S / 2 (constant deceleration).
struct SeparationConfig
{
  bool use_for_d_min = false;        ///< d_min in force = max(d_min, S_p); off by default (the paper's values)
  double human_speed_mps = 1.6;      ///< v_h (2.0 for hand/arm approach)
  double reaction_time_s = 0.1;      ///< T_R: sensing, processing and the controller's reaction
  double stopping_time_s = 0.339;    ///< T_S: 20 -> 0 mm/s measured delay (table 1)
  double intrusion_m = 0.0;          ///< C: reach beyond the detected surface
  double sensing_uncertainty_m = 0.02;  ///< Z_d
  double robot_uncertainty_m = 0.01;    ///< Z_r
  void validate() const;  ///< throws std::invalid_argument naming the field
};
double protectiveSeparation(const SeparationConfig& config, double robot_speed_mps);

/// Section 6.3: the minimum distance cannot change faster than the closing speed of a person and
/// the robot. A larger jump between two samples of one camera means a calibration or filter fault
/// is suspected. "Nothing within rho" counts as rho (obstacles enter the region at its boundary).
struct DiscontinuityConfig
{
  double max_rate_mps = 4.0;   ///< person (2 m/s hand) plus robot TCP, upper bound
  double tolerance_m = 0.1;    ///< noise, padding and silhouette changes between frames
  double hold_s = 1.0;         ///< the flag stays up this long after the last jump (data time)
  /// The occlusion rule at work is no fault: a person stepping between the camera and the robot
  /// makes the distance drop at once (the robot behind them counts as touching their shadow), and
  /// rise at once when they step out. A jump into (or out of) a sample whose closest obstacle
  /// stands at least this far in front of where the rule took it is therefore not flagged. A
  /// moved camera's mis-filtered robot surface lies on the robot (a few cm in front at most), so
  /// its jumps still are.
  double occlusion_margin_m = 0.2;
  void validate() const;
};

class DiscontinuityDetector
{
public:
  DiscontinuityDetector(const DiscontinuityConfig& config, double rho_m);
  /// One sample (data stamp, distance or +inf, how far behind the measured obstacle the occlusion
  /// rule took its closest point: 0 when it did not, and the stamp of the frame its obstacles come
  /// from: NaN = stamp_s). Returns whether a discontinuity is flagged now.
  /// The time a jump is allowed is the longer of the two samples' stamps apart and their frames
  /// apart: a new frame's obstacles may have moved for the whole time since the last sample's
  /// frame, even when its result is stamped a millisecond after a joint-state result of the old
  /// frame (the robot's part moves with the joint states, the obstacles only with the frames).
  bool update(double stamp_s, double distance_m, double occlusion_depth_m = 0.0,
              double frame_stamp_s = std::numeric_limits<double>::quiet_NaN());
  /// Jumps explained by the occlusion rule so far (not flagged).
  std::uint64_t occlusionJumps() const { return occlusion_jumps_; }
  bool flagged(double stamp_s) const { return last_jump_s_ >= 0.0 && stamp_s - last_jump_s_ <= config_.hold_s; }
  const std::string& reason() const { return reason_; }
  void reset();

private:
  DiscontinuityConfig config_;
  double rho_m_;
  bool has_last_ = false;
  double last_stamp_s_ = 0.0, last_distance_m_ = 0.0, last_jump_s_ = -1.0, last_occlusion_depth_m_ = 0.0;
  double last_frame_stamp_s_ = 0.0;
  std::uint64_t occlusion_jumps_ = 0;
  std::string reason_;
};

/// One camera's latest answer as the fusion sees it.
struct CameraSample
{
  double stamp_s = 0.0;        ///< data stamp (robot pose)
  double frame_stamp_s = 0.0;  ///< the depth frame's
  double arrival_steady_s = 0.0;
  bool valid = false;
  std::string reason;          ///< why not valid
  double distance_m = std::numeric_limits<double>::infinity();
  Eigen::Vector3d robot_point = Eigen::Vector3d::Zero(), obstacle_point = Eigen::Vector3d::Zero();
  std::string robot_link;
  double occlusion_depth_m = 0.0;  ///< closest point taken this far behind the measured obstacle (0: not occluded)
};

struct FusionConfig
{
  std::vector<std::string> cameras;  ///< at least one
  /// true: the distance is valid only while every camera works. Each camera watches what the
  /// other cannot see (occlusions), so one failing leaves part of the cell unwatched: a
  /// camera-side fault (section 6.3: the scanners decide). false: the minimum over the working ones.
  bool require_all_cameras = true;
  double max_sample_age_s = 0.1;     ///< steady seconds a camera's distance stays usable
  double max_health_age_s = 0.5;     ///< steady seconds a health report stays usable
  double rho_m = 0.5;  ///< the cameras' distances saturate here (eq. 8); d_min and d_max are the safety manager's
  SeparationConfig separation;
  DiscontinuityConfig discontinuity;
  void validate() const;  ///< rho > 0, ages > 0, cameras non-empty and distinct
};

struct FusedResult
{
  bool valid = false;
  std::vector<std::string> reasons;
  double stamp_s = 0.0;  ///< the oldest data stamp among the samples used
  double distance_m = std::numeric_limits<double>::infinity();
  int camera = -1;       ///< index in FusionConfig::cameras
  Eigen::Vector3d robot_point = Eigen::Vector3d::Zero(), obstacle_point = Eigen::Vector3d::Zero();
  std::string robot_link;
  double protective_distance_m = 0.0;  ///< ISO/TS 15066 S_p at the robot's speed
  bool discontinuity = false;
  std::string discontinuity_reason;
  std::vector<bool> camera_used;
};

class DistanceFusion
{
public:
  explicit DistanceFusion(const FusionConfig& config);  ///< validates; throws std::invalid_argument
  /// Throws std::out_of_range for an unknown camera index.
  void onSample(std::size_t camera, const CameraSample& sample);
  void onHealth(std::size_t camera, bool ok, const std::string& reason, double arrival_steady_s);
  void onRobotSpeed(double tcp_speed_mps) { tcp_speed_mps_ = tcp_speed_mps; }
  /// The answer now: min over cameras whose health is ok and fresh and whose latest sample is
  /// valid and fresh. A camera with a discontinuity stays in the minimum (the stricter value)
  /// and raises the flag. No usable camera, or (require_all_cameras) one not usable: invalid
  /// never "clear"; the minimum of the working ones is still given for display.
  FusedResult fuse(double steady_now_s) const;
  const FusionConfig& config() const { return config_; }
  const CameraSample& latest(std::size_t camera) const { return cameras_.at(camera).sample; }
  /// A camera's distance jumps the occlusion rule explained (not flagged).
  std::uint64_t occlusionJumps(std::size_t camera) const { return cameras_.at(camera).discontinuity.occlusionJumps(); }
  double tcpSpeedMps() const { return tcp_speed_mps_; }

private:
  struct CameraState
  {
    bool has_sample = false;
    CameraSample sample;
    bool health_ok = false;
    bool has_health = false;
    std::string health_reason;
    double health_steady_s = 0.0;
    DiscontinuityDetector discontinuity;
  };
  FusionConfig config_;
  std::vector<CameraState> cameras_;
  double tcp_speed_mps_ = 0.0;
};

}  // namespace depth_safety
