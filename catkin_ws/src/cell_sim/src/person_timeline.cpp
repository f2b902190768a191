#include "cell_sim/person_timeline.h"

#include <cmath>

namespace cell_sim
{

bool insideCabin(const Eigen::Vector2d& xy) { return std::abs(xy.x()) < 2.5 && std::abs(xy.y()) < 1.8; }

PersonTimeline::PersonTimeline(const PersonSpec& spec, const human_model::Person& person) : person_(person)
{
  Phase initial;
  initial.action.type = PersonAction::Type::Stand;
  initial.present = spec.present;
  initial.start_xy = spec.start_xy;
  initial.start_heading = spec.start_heading_rad;
  phases_.push_back(initial);
  for (const auto& action : spec.actions)
  {
    // Each action starts from wherever the previous one has brought the person by then.
    const PersonInstant before = evaluate(phases_.back(), action.at_s);
    Phase next;
    next.action = action;
    next.start_s = action.at_s;
    next.present = before.present;
    next.start_xy = before.body.position_xy;
    next.start_heading = before.body.heading_rad;
    next.start_gait_phase = before.body.gait_phase;
    if (before.body.sitting &&
        (action.type == PersonAction::Type::RaiseHands || action.type == PersonAction::Type::Reach))
    {
      next.seated = true;
      next.seat_height_m = before.body.seat_height_m;
    }
    if (action.type == PersonAction::Type::Leave)
      next.present = false;
    if (action.type == PersonAction::Type::Appear)
    {
      next.present = true;
      next.start_xy = action.xy;
      next.start_heading = action.heading_rad.value_or(0.0);
    }
    if (action.type == PersonAction::Type::Stand && action.heading_rad)
      next.start_heading = *action.heading_rad;
    phases_.push_back(next);
  }
}

PersonInstant PersonTimeline::at(double t_s) const
{
  std::size_t i = 0;
  while (i + 1 < phases_.size() && phases_[i + 1].start_s <= t_s)
    ++i;
  return evaluate(phases_[i], t_s);
}

PersonInstant PersonTimeline::evaluate(const Phase& phase, double t_s) const
{
  PersonInstant out;
  out.present = phase.present;
  out.body.position_xy = phase.start_xy;
  out.body.heading_rad = phase.start_heading;
  out.body.gait_phase = phase.start_gait_phase;
  out.activity = phase.present ? "standing" : "gone";
  if (!phase.present)
    return out;
  if (phase.seated)
  {
    out.body.sitting = true;
    out.body.seat_height_m = phase.seat_height_m;
    out.activity = "sitting";
  }
  const PersonAction& a = phase.action;
  const double dt = std::max(0.0, t_s - phase.start_s);
  const bool within = dt < a.duration_s;
  switch (a.type)
  {
    case PersonAction::Type::Walk:
    {
      double travel = a.speed_mps * dt;
      Eigen::Vector2d from = phase.start_xy;
      bool moving = false;
      for (const auto& to : a.waypoints)
      {
        const Eigen::Vector2d leg = to - from;
        const double length = leg.norm();
        if (length > 1e-9)
          out.body.heading_rad = std::atan2(leg.y(), leg.x());
        if (travel < length)
        {
          out.body.position_xy = from + leg * (travel / length);
          moving = true;
          break;
        }
        travel -= length;
        from = to;
        out.body.position_xy = to;
      }
      double walked = a.speed_mps * dt;
      if (!moving)
      {
        walked = 0.0;
        from = phase.start_xy;
        for (const auto& to : a.waypoints)
        {
          walked += (to - from).norm();
          from = to;
        }
      }
      out.body.gait_phase = std::fmod(phase.start_gait_phase + walked / person_.strideLength(a.speed_mps), 1.0);
      out.body.walk_speed_mps = moving ? a.speed_mps : 0.0;
      out.activity = moving ? "walking" : "standing";
      break;
    }
    case PersonAction::Type::Reach:
      if (within)
      {
        // An arm does not jump: the palm moves from where it hangs to the target (and back at
        // the end) over kReachMotion_s with a smooth-step profile, peaking near 2 m/s for a
        // 0.6 m reach (the ISO/TS 15066 hand speed).
        constexpr double kReachMotion_s = 0.5;
        const double in = std::min(1.0, dt / kReachMotion_s), back = std::min(1.0, (a.duration_s - dt) / kReachMotion_s);
        const double x = std::max(0.0, std::min(in, back));
        const double w = x * x * (3.0 - 2.0 * x);
        const human_model::Skeleton rest = person_.skeleton(out.body);
        if (a.left)
          out.body.reach_left = rest[static_cast<std::size_t>(human_model::Joint::HandLeft)] +
                                w * (a.target - rest[static_cast<std::size_t>(human_model::Joint::HandLeft)]);
        if (a.right)
          out.body.reach_right = rest[static_cast<std::size_t>(human_model::Joint::HandRight)] +
                                 w * (a.target - rest[static_cast<std::size_t>(human_model::Joint::HandRight)]);
        out.activity = "reaching";
      }
      break;
    case PersonAction::Type::RaiseHands:
      if (within)
      {
        out.body.raise_left = a.left;
        out.body.raise_right = a.right;
        out.body.left_hand = a.left_state;
        out.body.right_hand = a.right_state;
        out.activity = "hands_raised";
      }
      break;
    case PersonAction::Type::Sit:
      if (within)
      {
        out.body.sitting = true;
        out.body.seat_height_m = a.seat_height_m;
        out.activity = "sitting";
      }
      break;
    case PersonAction::Type::Stand:
    case PersonAction::Type::Leave:
    case PersonAction::Type::Appear:
      break;
  }
  return out;
}

}  // namespace cell_sim
