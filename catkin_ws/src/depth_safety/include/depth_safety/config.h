// config/depth_safety.yaml: the parameters of every nodelet of the depth pipeline (RobotRender,
// RobotFilter, Distance, DistanceFusion), read in one place. Each nodelet reads the whole file, so a
// misspelt key in any part refuses every one of them, the couplings between the parts are checked
// where both are known, and all four report the same hash of it. d_min and d_max are not here: they
// are the safety manager's (config/safety_manager.yaml), which computes eq. 10 itself and refuses a
// rho that does not reach beyond d_max. ROS-free.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cell_model/config_reader.h"
#include "depth_safety/calibration_check.h"
#include "depth_safety/depth_distance.h"
#include "depth_safety/distance_fusion.h"
#include "depth_safety/robot_depth_model.h"
#include "depth_safety/robot_filter.h"
#include "cell_model/sensor_health.h"

namespace depth_safety
{

struct DepthSafetyConfig
{
  // Every nodelet.
  std::string fixed_frame = "cell";
  double max_future_stamp_s = 0.1;        ///< a stamp further ahead of the clock is refused
  double max_joint_extrapolation_s = 0.02;  ///< render and distance: a frame this much newer than its joint state
  // Which links are the robot (RobotRender and Distance must agree): the subtree of
  // robot_root_link, and the tools while mounted on tool_mount_link.
  std::string robot_root_link = "track_carriage";
  std::string tool_mount_link = "tool_mount";
  std::vector<std::string> tools{ "spindle", "fluidjet_lance", "qa_head" };
  /// Joints published slowly (the door PLC): held this long (data s) where the others may be
  /// extrapolated only max_joint_extrapolation_s. Joint -> seconds; empty: none.
  std::map<std::string, double> joint_max_hold_s;

  // RobotRender.
  PaddingConfig padding;
  bool render_ahead = true;

  // RobotFilter (lateral_margin_px is also the render's: it spreads the robot's silhouette).
  RobotFilterConfig filter;
  cell_model::HealthConfig health;
  double health_rate_hz = 10.0;
  /// The calibration check (RobotRender publishes the exact static cell for it, the filter runs it).
  CalibrationConfig calibration;

  // Distance.
  DistanceConfig distance;  ///< rho_m is also the fusion's
  ObstacleConfig obstacles;
  double max_frame_age_s = 0.1;
  bool recompute_on_joint_states = true;

  // DistanceFusion.
  FusionConfig fusion;
  double min_rate_hz_fused = 50.0;
  double marker_rate_hz = 10.0;
  double max_stamp_step_back_s = 0.2;
};

/// Reads every key of the file from `r`, checking ranges and couplings (ConfigError naming the
/// key). The caller reads its own launch-given keys (camera, key_file, ...), then finishes `r`.
DepthSafetyConfig readDepthSafetyConfig(cell_model::ConfigReader& r);

/// The keys of the file in the effective configuration (for DepthSafetyConfig's part of the hash:
/// the same in every nodelet of the pipeline, whatever its launch-given keys).
std::vector<std::string> depthSafetyKeys();

}  // namespace depth_safety
