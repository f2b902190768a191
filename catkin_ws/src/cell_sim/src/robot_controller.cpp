#include "cell_sim/robot_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cell_sim
{
namespace
{

void requireNonNegative(double value, const char* name)
{
  if (!(value >= 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("controller timing '") + name + "' must be >= 0");
}

void requirePositive(double value, const char* name)
{
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("controller timing '") + name + "' must be > 0");
}

// Distance (m) covered while the speed (mm/s) ramps from v0 towards `target` at `rate` (mm/s^2)
// for `dt` seconds; updates v0.
double ramp(double& v, double target, double rate, double dt)
{
  const double change = std::abs(target - v);
  const double t_reach = change / rate;
  double distance_mm;
  if (t_reach >= dt)
  {
    const double v1 = v + std::copysign(rate * dt, target - v);
    distance_mm = 0.5 * (v + v1) * dt;
    v = v1;
  }
  else
  {
    distance_mm = 0.5 * (v + target) * t_reach + target * (dt - t_reach);
    v = target;
  }
  return distance_mm / 1000.0;
}

}  // namespace

void ControllerTiming::validate() const
{
  requireNonNegative(speed_change_delay_s, "speed_change_delay_s");
  requireNonNegative(protective_stop_delay_s, "protective_stop_delay_s");
  requireNonNegative(emergency_stop_delay_s, "emergency_stop_delay_s");
  requireNonNegative(resume_delay_s, "resume_delay_s");
  requirePositive(deceleration_mm_s2, "deceleration_mm_s2");
  requirePositive(emergency_deceleration_mm_s2, "emergency_deceleration_mm_s2");
  requirePositive(acceleration_mm_s2, "acceleration_mm_s2");
}

RobotController::RobotController(std::shared_ptr<const RobotProgram> program, const ControllerTiming& timing,
                                 const SpeedRequest& initial)
  : program_(std::move(program)), timing_(timing), effective_(initial), last_requested_(initial)
{
  if (!program_)
    throw std::invalid_argument("the controller needs a program");
  timing_.validate();
  state_.path = program_->start();
  state_.programmed_speed_mm_s = program_->segmentSpeed(0);
  state_.target_speed_mm_s = targetSpeed();
  if (initial.mode == SpeedRequest::Mode::EmergencyStop)
    throw std::invalid_argument("a controller cannot start in an emergency stop");
  if (initial.mode == SpeedRequest::Mode::ProtectiveStop)
    state_.mode = ControllerState::Mode::ProtectiveStop;
}

double RobotController::delayFor(const SpeedRequest& from, const SpeedRequest& to) const
{
  using Mode = SpeedRequest::Mode;
  if (to.mode == Mode::EmergencyStop)
    return timing_.emergency_stop_delay_s;
  if (to.mode == Mode::ProtectiveStop)
    return from.mode == Mode::ProtectiveStop ? 0.0 : timing_.protective_stop_delay_s;
  if (from.mode != Mode::Run)
    return timing_.resume_delay_s;
  const bool lower_limit =
      to.speed_limit_mm_s > 0.0 && (from.speed_limit_mm_s <= 0.0 || to.speed_limit_mm_s < from.speed_limit_mm_s);
  return (to.scaling < from.scaling || lower_limit) ? timing_.speed_change_delay_s : timing_.resume_delay_s;
}

void RobotController::command(const SpeedRequest& request, double now_s)
{
  if (!(request.scaling >= 0.0 && request.scaling <= 1.0))
    throw std::invalid_argument("speed request scaling must be in [0, 1]");
  if (!(request.speed_limit_mm_s >= 0.0) || !std::isfinite(request.speed_limit_mm_s))
    throw std::invalid_argument("speed request limit must be finite and >= 0");
  if (request == last_requested_)
    return;
  const double effective_at = now_s + delayFor(last_requested_, request);
  // A later request supersedes whatever would take effect after it (a stop overtakes a slower
  // speed change that is still in its delay).
  while (!pending_.empty() && pending_.back().first >= effective_at)
    pending_.pop_back();
  pending_.emplace_back(effective_at, request);
  last_requested_ = request;
}

bool RobotController::reset(double now_s)
{
  step(now_s);
  if (!emergency_latched_ || state_.tcp_speed_mm_s > 0.0)
    return false;
  emergency_latched_ = false;
  waiting_for_run_after_reset_ = true;
  pending_.clear();
  effective_ = SpeedRequest{ SpeedRequest::Mode::ProtectiveStop, 0.0, 0.0 };
  last_requested_ = effective_;
  state_.motors_on = true;
  state_.brakes_engaged = false;
  state_.mode = ControllerState::Mode::ProtectiveStop;
  return true;
}

double RobotController::targetSpeed() const
{
  if (emergency_latched_ || waiting_for_run_after_reset_ || effective_.mode != SpeedRequest::Mode::Run ||
      state_.mode == ControllerState::Mode::ProgramEnd)
    return 0.0;
  double target = program_->segmentSpeed(state_.path.segment) * effective_.scaling;
  if (effective_.speed_limit_mm_s > 0.0)
    target = std::min(target, effective_.speed_limit_mm_s);
  return target;
}

void RobotController::applyDueRequests()
{
  while (!pending_.empty() && pending_.front().first <= state_.time_s)
  {
    const SpeedRequest& r = pending_.front().second;
    if (!emergency_latched_)  // a latched emergency stop ignores everything but reset()
    {
      effective_ = r;
      if (r.mode == SpeedRequest::Mode::EmergencyStop)
        emergency_latched_ = true;
      else if (r.mode == SpeedRequest::Mode::Run)
        waiting_for_run_after_reset_ = false;
    }
    pending_.pop_front();
  }
}

const ControllerState& RobotController::step(double now_s)
{
  while (state_.time_s < now_s)
  {
    // Integrate up to the next change of request, or to now.
    double until = now_s;
    if (!pending_.empty() && pending_.front().first <= now_s)
      until = std::max(state_.time_s, pending_.front().first);
    const double dt = until - state_.time_s;
    if (dt > 0.0 && state_.mode != ControllerState::Mode::ProgramEnd)
    {
      const double target = targetSpeed();
      const double rate = emergency_latched_ ? timing_.emergency_deceleration_mm_s2
                          : target < state_.tcp_speed_mm_s ? timing_.deceleration_mm_s2
                                                           : timing_.acceleration_mm_s2;
      const double distance = ramp(state_.tcp_speed_mm_s, target, rate, dt);
      bool ended = false;
      state_.path = program_->advance(state_.path, distance, &ended);
      if (ended)
      {
        state_.mode = ControllerState::Mode::ProgramEnd;
        state_.tcp_speed_mm_s = 0.0;
      }
    }
    state_.time_s = until;
    applyDueRequests();
  }
  applyDueRequests();
  if (emergency_latched_ && state_.tcp_speed_mm_s <= 0.0)
  {
    state_.brakes_engaged = true;
    state_.motors_on = false;
  }
  state_.programmed_speed_mm_s = program_->segmentSpeed(state_.path.segment);
  state_.target_speed_mm_s = targetSpeed();
  if (state_.mode != ControllerState::Mode::ProgramEnd)
  {
    if (emergency_latched_)
      state_.mode = ControllerState::Mode::EmergencyStop;
    else if (effective_.mode == SpeedRequest::Mode::ProtectiveStop || waiting_for_run_after_reset_)
      state_.mode = ControllerState::Mode::ProtectiveStop;
    else
      state_.mode = ControllerState::Mode::Running;
  }
  return state_;
}

}  // namespace cell_sim
