#include "robot_interface/speed_override.h"

#include "cell_model/format.h"

#include "cell_model/require_range.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace robot_interface
{
namespace
{

using cell_model::requireRange;

std::string seconds(double s) { return cell_model::fixed3(s) + " s"; }

bool isStop(const SpeedCommand& c) { return c.mode != SpeedCommand::Mode::Run; }

const char* name(SpeedCommand::Mode m)
{
  switch (m)
  {
    case SpeedCommand::Mode::Run:
      return "run";
    case SpeedCommand::Mode::ProtectiveStop:
      return "protective stop (Safe Tool Zone)";
    case SpeedCommand::Mode::EmergencyStop:
      return "emergency stop (Safe Stand Still)";
  }
  return "?";
}

}  // namespace

void OverrideConfig::validate() const
{
  requireRange(max_ratio_percent, 1, 100, "max_ratio_percent");
  requireRange(min_step_percent, 1, 50, "min_step_percent");
  requireRange(refresh_s, 0.05, 60.0, "refresh_s");
  requireRange(command_max_age_s, 0.01, 5.0, "command_max_age_s");
  requireRange(safe_io_max_age_s, 0.01, 5.0, "safe_io_max_age_s");
  requireRange(stop_confirm_s, 0.0, 5.0, "stop_confirm_s");
  requireRange(programmed_speed_mm_s, 0.0, 10000.0, "programmed_speed_mm_s");
}

OverrideAdapter::OverrideAdapter(const OverrideConfig& config) : config_(config) { config_.validate(); }

int OverrideAdapter::ratioFor(const SpeedCommand& c) const
{
  if (isStop(c) || !std::isfinite(c.scaling))
    return 0;
  // Never faster than commanded: round down.
  double ratio = std::clamp(c.scaling, 0.0, 1.0) * config_.max_ratio_percent;
  if (c.speed_limit_active && config_.programmed_speed_mm_s > 0.0)
  {
    const double cap = std::isfinite(c.speed_limit_mm_s) ? std::max(0.0, c.speed_limit_mm_s) : 0.0;
    ratio = std::min(ratio, 100.0 * cap / config_.programmed_speed_mm_s);
  }
  return static_cast<int>(std::floor(ratio + 1e-9));
}

void OverrideAdapter::onCommand(const SpeedCommand& command, double now)
{
  const bool was_stop = has_command_ && isStop(command_);
  const bool was_capped = has_command_ && command_.speed_limit_active;
  if (!isStop(command))
    stop_since_s_ = -1.0;
  else if (!was_stop || command.mode != command_.mode)
    stop_since_s_ = now;
  if (!command.speed_limit_active || isStop(command))
    cap_since_s_ = -1.0;
  else if (!was_capped || cap_since_s_ < 0.0)
    cap_since_s_ = now;
  command_ = command;
  command_s_ = now;
  has_command_ = true;
}

void OverrideAdapter::onSafeIO(const SafeIOImage& image, double now)
{
  io_ = image;
  io_s_ = now;
  has_io_ = true;
}

OverrideDecision OverrideAdapter::decide(double now) const
{
  OverrideDecision d;
  if (!has_command_)
    d.faults.push_back("no speed command yet");
  else if (now - command_s_ > config_.command_max_age_s)
    d.faults.push_back("no speed command for " + seconds(now - command_s_) + " (max " + seconds(config_.command_max_age_s) + ")");
  if (!has_io_)
    d.faults.push_back("no safe I/O image yet: the stops cannot be confirmed");
  else if (now - io_s_ > config_.safe_io_max_age_s)
    d.faults.push_back("safe I/O image " + seconds(now - io_s_) + " old (max " + seconds(config_.safe_io_max_age_s) +
                       "): the stops cannot be confirmed");
  d.ratio_percent = d.faults.empty() ? ratioFor(command_) : 0;
  if (d.faults.empty())
  {
    // What the safety manager commands must show in the safe I/O: the stop is the PLC's.
    if (stop_since_s_ >= 0.0 && now - stop_since_s_ > config_.stop_confirm_s)
    {
      const bool shown = command_.mode == SpeedCommand::Mode::EmergencyStop ? io_.emergency_stop
                                                                            : (io_.protective_stop || io_.emergency_stop);
      if (!shown)
        d.faults.push_back(std::string("the safety manager commands a ") + name(command_.mode) + " since " +
                           seconds(now - stop_since_s_) + " and the safe I/O does not show it: only the network override is slowing the robot");
    }
    if (cap_since_s_ >= 0.0 && now - cap_since_s_ > config_.stop_confirm_s &&
        !(io_.speed_limit_active && io_.speed_limit_mm_s <= command_.speed_limit_mm_s + 1e-6))
      d.faults.push_back("the safety manager commands a speed limit of " + std::to_string(command_.speed_limit_mm_s) +
                         " mm/s and the safe I/O does not show SafeMove supervising it");
  }
  d.send = !has_sent_ || std::abs(d.ratio_percent - sent_ratio_) >= config_.min_step_percent ||
           (d.ratio_percent == 0 && sent_ratio_ != 0) || now - sent_s_ >= config_.refresh_s;
  return d;
}

void OverrideAdapter::onSent(int ratio_percent, bool accepted, double now)
{
  if (!accepted)
  {
    has_sent_ = false;  // try again at the next decision
    return;
  }
  has_sent_ = true;
  sent_ratio_ = ratio_percent;
  sent_s_ = now;
}

}  // namespace robot_interface
