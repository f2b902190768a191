#include "depth_safety/distance_fusion.h"

#include "cell_model/format.h"

#include "cell_model/require_range.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace depth_safety
{
namespace
{

using cell_model::requireRange;

std::string fmt(double v) { return cell_model::fixed3(v); }

}  // namespace


void SeparationConfig::validate() const
{
  requireRange(human_speed_mps, 0.0, 5.0, "separation.human_speed_mps");
  requireRange(reaction_time_s, 0.0, 2.0, "separation.reaction_time_s");
  requireRange(stopping_time_s, 0.0, 5.0, "separation.stopping_time_s");
  requireRange(intrusion_m, 0.0, 2.0, "separation.intrusion_m");
  requireRange(sensing_uncertainty_m, 0.0, 1.0, "separation.sensing_uncertainty_m");
  requireRange(robot_uncertainty_m, 0.0, 1.0, "separation.robot_uncertainty_m");
}

double protectiveSeparation(const SeparationConfig& c, double v_r)
{
  v_r = std::max(0.0, std::isfinite(v_r) ? v_r : 0.0);
  const double stopping_distance = 0.5 * v_r * c.stopping_time_s;  // B
  return c.human_speed_mps * (c.reaction_time_s + c.stopping_time_s) + v_r * c.reaction_time_s + stopping_distance +
         c.intrusion_m + c.sensing_uncertainty_m + c.robot_uncertainty_m;
}

void DiscontinuityConfig::validate() const
{
  requireRange(max_rate_mps, 0.1, 100.0, "discontinuity.max_rate_mps");
  requireRange(tolerance_m, 0.0, 2.0, "discontinuity.tolerance_m");
  requireRange(hold_s, 0.0, 60.0, "discontinuity.hold_s");
  requireRange(occlusion_margin_m, 0.05, 2.0, "discontinuity.occlusion_margin_m");
}

namespace
{
constexpr double kRestartAfterStepBack_s = 1.0;
}

DiscontinuityDetector::DiscontinuityDetector(const DiscontinuityConfig& config, double rho_m) : config_(config), rho_m_(rho_m)
{
  config_.validate();
}

void DiscontinuityDetector::reset()
{
  has_last_ = false;
  last_jump_s_ = -1.0;
  reason_.clear();
}

bool DiscontinuityDetector::update(double stamp_s, double distance_m, double occlusion_depth_m, double frame_stamp_s)
{
  if (!std::isfinite(frame_stamp_s))
    frame_stamp_s = stamp_s;
  if (!std::isfinite(occlusion_depth_m) || !std::isfinite(distance_m))
    occlusion_depth_m = 0.0;
  const double d = std::isfinite(distance_m) ? std::min(distance_m, rho_m_) : rho_m_;
  // A camera's frame result is stamped with the frame and may arrive after results for newer
  // joint states: small reorderings are normal. Only a large step back (a looping bag) restarts.
  if (has_last_ && stamp_s < last_stamp_s_ - kRestartAfterStepBack_s)
    reset();
  if (has_last_)
  {
    const double dt = std::max(std::abs(stamp_s - last_stamp_s_), std::abs(frame_stamp_s - last_frame_stamp_s_));
    const double jump = std::abs(d - last_distance_m_);
    // Into an occlusion (the new sample's obstacle in front) or out of one (the last sample's).
    const bool occlusion = (d < last_distance_m_ && occlusion_depth_m >= config_.occlusion_margin_m) ||
                           (d > last_distance_m_ && last_occlusion_depth_m_ >= config_.occlusion_margin_m);
    if (jump > config_.max_rate_mps * dt + config_.tolerance_m && occlusion)
      ++occlusion_jumps_;
    else if (jump > config_.max_rate_mps * dt + config_.tolerance_m)
    {
      last_jump_s_ = stamp_s;
      reason_ = "distance jumped " + fmt(jump) + " m (from " + fmt(last_distance_m_) + " to " + fmt(d) + ") in " + fmt(dt) +
                " s";
    }
  }
  last_stamp_s_ = has_last_ ? std::max(stamp_s, last_stamp_s_) : stamp_s;
  has_last_ = true;
  last_distance_m_ = d;
  last_occlusion_depth_m_ = occlusion_depth_m;
  last_frame_stamp_s_ = frame_stamp_s;
  return flagged(stamp_s);
}

void FusionConfig::validate() const
{
  if (cameras.empty())
    throw std::invalid_argument("cameras must name at least one camera");
  if (std::set<std::string>(cameras.begin(), cameras.end()).size() != cameras.size())
    throw std::invalid_argument("cameras must be distinct");
  requireRange(max_sample_age_s, 1e-3, 10.0, "max_sample_age_s");
  requireRange(max_health_age_s, 1e-3, 10.0, "max_health_age_s");
  requireRange(rho_m, 0.05, 5.0, "rho_m");
  separation.validate();
  discontinuity.validate();
}

DistanceFusion::DistanceFusion(const FusionConfig& config) : config_(config)
{
  config_.validate();
  for (std::size_t i = 0; i < config_.cameras.size(); ++i)
    cameras_.push_back({ false, {}, false, false, "", 0.0, DiscontinuityDetector(config_.discontinuity, config_.rho_m) });
}

void DistanceFusion::onSample(std::size_t camera, const CameraSample& sample)
{
  CameraState& c = cameras_.at(camera);
  c.has_sample = true;
  c.sample = sample;
  if (sample.valid)
    c.discontinuity.update(sample.stamp_s, sample.distance_m, sample.occlusion_depth_m, sample.frame_stamp_s);
}

void DistanceFusion::onHealth(std::size_t camera, bool ok, const std::string& reason, double arrival_steady_s)
{
  CameraState& c = cameras_.at(camera);
  c.has_health = true;
  c.health_ok = ok;
  c.health_reason = reason;
  c.health_steady_s = arrival_steady_s;
}

FusedResult DistanceFusion::fuse(double now) const
{
  FusedResult r;
  r.camera_used.assign(cameras_.size(), false);
  r.protective_distance_m = protectiveSeparation(config_.separation, tcp_speed_mps_);
  double oldest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cameras_.size(); ++i)
  {
    const CameraState& c = cameras_[i];
    const std::string& name = config_.cameras[i];
    if (!c.has_health)
      r.reasons.push_back(name + ": no health report");
    else if (now - c.health_steady_s > config_.max_health_age_s)
      r.reasons.push_back(name + ": health report " + fmt(now - c.health_steady_s) + " s old");
    else if (!c.health_ok)
      r.reasons.push_back(name + ": unhealthy (" + c.health_reason + ")");
    else if (!c.has_sample)
      r.reasons.push_back(name + ": no distance yet");
    else if (now - c.sample.arrival_steady_s > config_.max_sample_age_s)
      r.reasons.push_back(name + ": distance " + fmt(now - c.sample.arrival_steady_s) + " s old");
    else if (!c.sample.valid)
      r.reasons.push_back(name + ": " + c.sample.reason);
    else
    {
      r.camera_used[i] = true;
      oldest = std::min(oldest, c.sample.stamp_s);
      if (c.discontinuity.flagged(c.sample.stamp_s))
      {
        r.discontinuity = true;
        r.discontinuity_reason += (r.discontinuity_reason.empty() ? "" : "; ") + name + ": " + c.discontinuity.reason();
      }
      if (r.camera < 0 || c.sample.distance_m < r.distance_m)
      {
        r.camera = static_cast<int>(i);
        r.distance_m = c.sample.distance_m;
        r.robot_point = c.sample.robot_point;
        r.obstacle_point = c.sample.obstacle_point;
        r.robot_link = c.sample.robot_link;
      }
    }
  }
  const auto working = static_cast<std::size_t>(std::count(r.camera_used.begin(), r.camera_used.end(), true));
  if (!std::isfinite(r.distance_m))
    r.camera = -1;  // nothing within rho: no camera "saw" it
  if (working == 0)
  {
    r.reasons.push_back("no working camera: the distance is unknown");
    r.distance_m = std::numeric_limits<double>::quiet_NaN();
    r.stamp_s = 0.0;
    for (const auto& c : cameras_)
      if (c.has_sample)
        r.stamp_s = std::max(r.stamp_s, c.sample.stamp_s);
    return r;
  }
  r.stamp_s = oldest;
  r.valid = !config_.require_all_cameras || working == cameras_.size();
  if (!r.valid)
  {
    r.reasons.push_back("only " + std::to_string(working) + " of " + std::to_string(cameras_.size()) +
                        " cameras working: part of the cell is unwatched (require_all_cameras)");
  }
  return r;
}

}  // namespace depth_safety
