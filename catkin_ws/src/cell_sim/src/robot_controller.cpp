#include "cell_sim/robot_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
constexpr double kCreepToStop_mm_s = 1.0;  // the last fraction of a millimetre to a stop point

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

int rank(SpeedRequest::Mode mode)
{
  switch (mode)
  {
    case SpeedRequest::Mode::EmergencyStop:
      return 2;
    case SpeedRequest::Mode::ProtectiveStop:
      return 1;
    default:
      return 0;
  }
}

// Whether `a` restricts the robot at least as much as `b`. Two Runs are ordered only when one is
// no faster in both respects: a lower scaling with a higher cap may be faster on a fast segment
// and slower on a slow one, so neither may cancel the other.
bool atLeastAsStrict(const SpeedRequest& a, const SpeedRequest& b)
{
  if (rank(a.mode) != rank(b.mode))
    return rank(a.mode) > rank(b.mode);
  if (a.mode != SpeedRequest::Mode::Run)
    return true;  // the same stop (scaling and limit mean nothing there)
  const double inf = std::numeric_limits<double>::infinity();
  const double cap_a = a.speed_limit_mm_s > 0.0 ? a.speed_limit_mm_s : inf;
  const double cap_b = b.speed_limit_mm_s > 0.0 ? b.speed_limit_mm_s : inf;
  return a.scaling <= b.scaling && cap_a <= cap_b;
}

}  // namespace

std::string invalidReason(const SpeedRequest& request)
{
  if (request.mode != SpeedRequest::Mode::Run && request.mode != SpeedRequest::Mode::ProtectiveStop &&
      request.mode != SpeedRequest::Mode::EmergencyStop)
    return "mode: unknown (" + std::to_string(static_cast<int>(request.mode)) + ")";
  if (!std::isfinite(request.scaling))
    return "scaling: must be finite, got " + std::to_string(request.scaling);
  if (!(request.scaling >= 0.0 && request.scaling <= 1.0))
    return "scaling: must be in [0, 1], got " + std::to_string(request.scaling);
  if (!std::isfinite(request.speed_limit_mm_s))
    return "speed_limit_mm_s: must be finite, got " + std::to_string(request.speed_limit_mm_s);
  if (request.speed_limit_mm_s < 0.0)
    return "speed_limit_mm_s: must be >= 0 (0: no limit), got " + std::to_string(request.speed_limit_mm_s);
  return "";
}

SpeedRequest requestFromCommand(unsigned mode, double scaling, unsigned limit_active, double limit_mm_s, std::string* why)
{
  using Mode = SpeedRequest::Mode;
  SpeedRequest r;
  std::string invalid;
  switch (mode)
  {
    case 0:
      r.mode = Mode::Run;
      break;
    case 1:
      r.mode = Mode::ProtectiveStop;
      break;
    case 2:
      r.mode = Mode::EmergencyStop;
      break;
    default:
      invalid = "mode: unknown (" + std::to_string(mode) + ")";
  }
  r.scaling = scaling;
  r.speed_limit_mm_s = limit_active ? limit_mm_s : 0.0;
  if (invalid.empty() && limit_active > 1)
    invalid = "speed_limit_active: must be 0 or 1, got " + std::to_string(limit_active);
  // In the request a limit of 0 means "none": an active one must be > 0.
  if (invalid.empty() && limit_active && !(limit_mm_s > 0.0))
    invalid = "speed_limit_mm_s: must be > 0 with speed_limit_active, got " + std::to_string(limit_mm_s);
  if (invalid.empty())
    invalid = invalidReason(r);
  if (why)
    *why = invalid;
  if (!invalid.empty())
    r = SpeedRequest{ mode == 2 ? Mode::EmergencyStop : Mode::ProtectiveStop, 1.0, 0.0 };
  return r;
}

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
  const std::string invalid = invalidReason(request);
  if (!invalid.empty())
    throw std::invalid_argument("speed request " + invalid);
  if (request == last_requested_)
    return;
  double effective_at = now_s + delayFor(last_requested_, request);
  // A pending request that is stricter (in any respect) is neither cancelled nor overtaken: the
  // new one takes effect after it, with its own delay counted from the moment the stricter one
  // is in force. Taking effect at the same instant would cancel it just the same (a Run 30 ms
  // after a protective stop would release the stop the moment it starts).
  for (const auto& [at, pending] : pending_)
    if (!atLeastAsStrict(request, pending))
      effective_at = std::max(effective_at, at + delayFor(pending, request));
  // A request at least as strict supersedes whatever would take effect after it (a stop
  // overtakes a slower speed change that is still in its delay).
  pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                [&](const std::pair<double, SpeedRequest>& p) {
                                  return p.first >= effective_at && atLeastAsStrict(request, p.second);
                                }),
                 pending_.end());
  // What is left takes effect no later (the stricter ones before, by construction): the queue
  // stays in time order.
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

bool RobotController::loadProgram(std::shared_ptr<const RobotProgram> program)
{
  if (!program)
    throw std::invalid_argument("the controller needs a program");
  if (state_.tcp_speed_mm_s > 0.0)
    return false;
  program_ = std::move(program);
  state_.path = program_->start();
  state_.tcp_speed_mm_s = 0.0;
  if (state_.mode == ControllerState::Mode::ProgramEnd)
    state_.mode = ControllerState::Mode::Running;  // step() sets the mode the requests give
  hold_ = false;
  step(state_.time_s);
  return true;
}

double RobotController::targetSpeed() const
{
  if (emergency_latched_ || waiting_for_run_after_reset_ || effective_.mode != SpeedRequest::Mode::Run ||
      state_.mode == ControllerState::Mode::ProgramEnd || hold_)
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
      double target = targetSpeed();
      // A stop point ahead (a fine waypoint): brake at the controller's deceleration so as to come
      // to rest on it, from one interval early (the distance left after this interval at the
      // current speed), then creep the last fraction of a millimetre.
      const double to_stop_m = program_->distanceToStop(state_.path);
      if (std::isfinite(to_stop_m))
      {
        const double brake_m = std::max(0.0, to_stop_m - state_.tcp_speed_mm_s / 1000.0 * dt);
        target = std::min(target, std::max(std::sqrt(2.0 * timing_.deceleration_mm_s2 * 1000.0 * brake_m), kCreepToStop_mm_s));
      }
      const double rate = emergency_latched_ ? timing_.emergency_deceleration_mm_s2
                          : target < state_.tcp_speed_mm_s ? timing_.deceleration_mm_s2
                                                           : timing_.acceleration_mm_s2;
      double distance = ramp(state_.tcp_speed_mm_s, target, rate, dt);
      if (std::isfinite(to_stop_m) && distance >= to_stop_m)
      {
        distance = to_stop_m;  // on the stop point, at rest
        state_.tcp_speed_mm_s = 0.0;
      }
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
