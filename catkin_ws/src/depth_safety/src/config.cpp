#include "depth_safety/config.h"

#include <stdexcept>

#include "depth_render/depth_renderer.h"

namespace depth_safety
{

using cell_model::ConfigReader;
using cell_model::Range;

namespace
{

// The structs' own validate() names the field; as a configuration error it names the parameter.
template <typename F>
void validated(ConfigReader& r, F&& validate)
{
  try
  {
    validate();
  }
  catch (const std::invalid_argument& e)
  {
    r.check(false, std::string("parameter ~") + e.what());
  }
}

}  // namespace

std::vector<std::string> depthSafetyKeys()
{
  return { "fixed_frame", "max_future_stamp_s", "max_joint_extrapolation_s", "robot_root_link", "tool_mount_link", "tools",
           "padding_offset_m", "padding_scale", "render_ahead", "margin_m", "background_margin_m", "lateral_margin_px",
           "max_depth_m", "min_rate_hz", "max_invalid_fraction", "max_age_s", "max_repeats", "health_rate_hz", "rho_m",
           "occlusion", "max_obstacle_depth_m", "min_neighbours", "neighbour_tolerance_m", "fill_invalid_px",
           "max_frame_age_s", "recompute_on_joint_states", "cameras", "require_all_cameras", "max_sample_age_s",
           "max_health_age_s", "min_rate_hz_fused", "marker_rate_hz", "max_stamp_step_back_s", "joint_max_hold_s/", "separation/",
           "discontinuity/", "calibration/" };
}

DepthSafetyConfig readDepthSafetyConfig(ConfigReader& r)
{
  DepthSafetyConfig c;
  // Every nodelet.
  r.getNonEmpty("fixed_frame", c.fixed_frame);
  r.get("max_future_stamp_s", c.max_future_stamp_s, Range::leftOpen(0.0, 1.0));
  r.get("max_joint_extrapolation_s", c.max_joint_extrapolation_s, Range::rightOpen(0.0, 1.0));
  r.getNonEmpty("robot_root_link", c.robot_root_link);
  r.getNonEmpty("tool_mount_link", c.tool_mount_link);
  r.get("tools", c.tools);
  for (const std::string& joint : r.keys("joint_max_hold_s"))
    r.get("joint_max_hold_s/" + joint, c.joint_max_hold_s[joint], Range::leftOpen(0.0, 2.0));

  // RobotRender.
  r.get("padding_offset_m", c.padding.offset_m);
  r.get("padding_scale", c.padding.scale);
  r.get("render_ahead", c.render_ahead);
  validated(r, [&] { c.padding.validate(); });

  // RobotFilter.
  double margin = c.filter.margin_m, background_margin = c.filter.background_margin_m, max_depth = c.filter.max_depth_m;
  r.get("margin_m", margin, Range::rightOpen(0.0, 0.5));
  r.get("background_margin_m", background_margin, Range::rightOpen(0.0, 0.5));
  r.get("lateral_margin_px", c.filter.lateral_margin_px, Range::closed(0, 20));
  r.get("max_depth_m", max_depth, Range::open(0.5, 20.0));
  c.filter.margin_m = static_cast<float>(margin);
  c.filter.background_margin_m = static_cast<float>(background_margin);
  c.filter.max_depth_m = static_cast<float>(max_depth);
  r.get("min_rate_hz", c.health.min_rate_hz);
  r.get("max_invalid_fraction", c.health.max_invalid_fraction);
  r.get("max_age_s", c.health.max_age_s);
  r.get("max_repeats", c.health.max_repeats);
  r.get("health_rate_hz", c.health_rate_hz, Range::leftOpen(0.0, 1000.0));
  // The virtual robot is drawn out to the renderer's far plane: the filter's range must end
  // before it, or a robot surface between the two would stay in the image as an obstacle.
  const double far_m = depth_render::PinholeCamera{}.far_m;
  r.check(max_depth < far_m, "parameter ~max_depth_m (" + ConfigReader::str(max_depth) + ") must be below the renderer's far plane (" +
                                 ConfigReader::str(far_m) + " m)");
  validated(r, [&] { c.health.validate(); });
  CalibrationConfig& k = c.calibration;
  r.get("calibration/enabled", k.enabled);
  r.get("calibration/period_s", k.period_s);
  r.get("calibration/pixel_step", k.pixel_step);
  r.get("calibration/max_range_m", k.max_range_m);
  r.get("calibration/foreground_m", k.foreground_m);
  r.get("calibration/robot_margin_m", k.robot_margin_m);
  r.get("calibration/association_m", k.association_m);
  r.get("calibration/final_association_m", k.final_association_m);
  r.get("calibration/iterations", k.iterations);
  int min_points = static_cast<int>(k.min_points);
  r.get("calibration/min_points", min_points, Range::closed(10, 1000000));
  k.min_points = static_cast<std::size_t>(min_points);
  r.get("calibration/max_translation_mm", k.max_translation_mm);
  r.get("calibration/max_rotation_deg", k.max_rotation_deg);
  r.get("calibration/max_residual_mm", k.max_residual_mm);
  r.get("calibration/confirm_checks", k.confirm_checks);
  validated(r, [&] { k.validate(); });

  // Distance.
  std::string occlusion = toString(c.distance.occlusion);
  double max_obstacle_depth = c.obstacles.max_depth_m, tolerance = c.obstacles.neighbour_tolerance_m;
  r.get("rho_m", c.distance.rho_m);
  r.get("occlusion", occlusion);
  r.get("max_obstacle_depth_m", max_obstacle_depth);
  r.get("min_neighbours", c.obstacles.min_neighbours);
  r.get("neighbour_tolerance_m", tolerance);
  r.get("fill_invalid_px", c.obstacles.fill_invalid_px);
  r.get("max_frame_age_s", c.max_frame_age_s, Range::leftOpen(0.0, 1.0));
  r.get("recompute_on_joint_states", c.recompute_on_joint_states);
  c.obstacles.max_depth_m = static_cast<float>(max_obstacle_depth);
  c.obstacles.neighbour_tolerance_m = static_cast<float>(tolerance);
  validated(r, [&] {
    c.distance.occlusion = occlusionFromString(occlusion);
    c.distance.validate();
    c.obstacles.validate();
  });
  // The filter writes the robot and the background at max_depth_m: obstacles must end before it,
  // or every removed pixel is an obstacle.
  r.check(max_obstacle_depth < max_depth, "parameter ~max_obstacle_depth_m (" + ConfigReader::str(max_obstacle_depth) +
                                              ") must be below ~max_depth_m (" + ConfigReader::str(max_depth) +
                                              "): the filter writes removed pixels at max_depth_m");

  // DistanceFusion (its rho is the Distance nodelets': one key).
  c.fusion.cameras = { "kinect_inner_left", "kinect_inner_right" };
  c.fusion.rho_m = c.distance.rho_m;
  r.get("cameras", c.fusion.cameras);
  r.get("require_all_cameras", c.fusion.require_all_cameras);
  r.get("max_sample_age_s", c.fusion.max_sample_age_s);
  r.get("max_health_age_s", c.fusion.max_health_age_s);
  r.get("separation/use_for_d_min", c.fusion.separation.use_for_d_min);
  r.get("separation/human_speed_mps", c.fusion.separation.human_speed_mps);
  r.get("separation/reaction_time_s", c.fusion.separation.reaction_time_s);
  r.get("separation/stopping_time_s", c.fusion.separation.stopping_time_s);
  r.get("separation/intrusion_m", c.fusion.separation.intrusion_m);
  r.get("separation/sensing_uncertainty_m", c.fusion.separation.sensing_uncertainty_m);
  r.get("separation/robot_uncertainty_m", c.fusion.separation.robot_uncertainty_m);
  r.get("discontinuity/max_rate_mps", c.fusion.discontinuity.max_rate_mps);
  r.get("discontinuity/tolerance_m", c.fusion.discontinuity.tolerance_m);
  r.get("discontinuity/hold_s", c.fusion.discontinuity.hold_s);
  r.get("discontinuity/occlusion_margin_m", c.fusion.discontinuity.occlusion_margin_m);
  r.get("min_rate_hz_fused", c.min_rate_hz_fused, Range::leftOpen(0.0, 1000.0));
  r.get("marker_rate_hz", c.marker_rate_hz, Range::leftOpen(0.0, 100.0));
  r.get("max_stamp_step_back_s", c.max_stamp_step_back_s, Range::leftOpen(0.0, 1.0));
  validated(r, [&] { c.fusion.validate(); });
  // A frame's result comes after results for newer joint states, which are at most the Distance
  // nodelets' max_frame_age_s newer than the frame before: that step back is no fault.
  r.check(c.max_stamp_step_back_s >= c.max_frame_age_s,
          "parameter ~max_stamp_step_back_s (" + ConfigReader::str(c.max_stamp_step_back_s) + ") must be at least ~max_frame_age_s (" +
              ConfigReader::str(c.max_frame_age_s) + "): a frame's result follows newer joint states' by up to that");
  return c;
}

}  // namespace depth_safety
