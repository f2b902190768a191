#include "gesture_tracking/gesture_machine.h"

#include <cmath>
#include <stdexcept>

namespace gesture_tracking
{

bool poseCommand(const PersonObservation& person, double min_confidence, Command& command)
{
  auto sure = [&](const HandObservation& h, HandState s) { return h.state == s && h.confidence >= min_confidence; };
  const HandObservation &l = person.left, &r = person.right;
  if (l.raised && r.raised)
  {
    if (sure(l, HandState::Open) && sure(r, HandState::Open))
      command = Command::StartMotion;
    else if (sure(l, HandState::Closed) && sure(r, HandState::Closed))
      command = Command::StopMotion;
    else if (sure(l, HandState::Closed) && sure(r, HandState::Open))
      command = Command::SpeedLimitOn;
    else if (sure(l, HandState::Open) && sure(r, HandState::Closed))
      command = Command::SpeedLimitOff;
    else
      return false;
    return true;
  }
  if (r.raised && !l.raised)
  {
    if (sure(r, HandState::Open))
      command = Command::ActivateCommunication;
    else if (sure(r, HandState::Closed))
      command = Command::DeactivateCommunication;
    else
      return false;
    return true;
  }
  if (l.raised && !r.raised && sure(l, HandState::Open))
  {
    command = Command::RequestEnter;
    return true;
  }
  return false;
}

void GestureConfig::validate() const
{
  for (std::size_t i = 0; i < kCommands; ++i)
    if (!(hold_s[i] > 0.0) || !std::isfinite(hold_s[i]))
      throw std::invalid_argument(std::string("gestures.hold_s.") + commandKey(static_cast<Command>(i)) +
                                  ": must be > 0");
  if (!(max_gap_s >= 0.0))
    throw std::invalid_argument("gestures.max_gap_s: must be >= 0");
  if (!(min_confidence >= 0.0 && min_confidence <= 1.0))
    throw std::invalid_argument("gestures.min_confidence: must be in [0, 1]");
  if (!(lost_s > 0.0))
    throw std::invalid_argument("gestures.lost_s: must be > 0");
  if (!(idle_timeout_s > 0.0))
    throw std::invalid_argument("gestures.idle_timeout_s: must be > 0");
}

GestureMachine::GestureMachine(const GestureConfig& config) : config_(config) { config_.validate(); }

std::string GestureMachine::engagedPerson() const
{
  return engaged_ ? engaged_->camera + "/" + std::to_string(engaged_->id) : std::string();
}

CommandEvent GestureMachine::deactivate(double stamp_s, const std::string& reason)
{
  CommandEvent e{ Command::DeactivateCommunication, stamp_s, engaged_->camera, engaged_->id, reason };
  engaged_.reset();
  return e;
}

std::vector<CommandEvent> GestureMachine::update(const std::string& camera, double stamp_s,
                                                 const std::vector<PersonObservation>& people)
{
  std::vector<CommandEvent> out;
  for (const PersonObservation& person : people)
  {
    const Key key{ camera, person.id };
    Hold& hold = holds_[key];
    hold.last_seen_s = stamp_s;
    Command pose;
    const bool posing = poseCommand(person, config_.min_confidence, pose);
    if (posing)
    {
      if (!hold.holding || hold.pose != pose || stamp_s - hold.last_pose_s > config_.max_gap_s)
      {
        hold.holding = true;
        hold.pose = pose;
        hold.since_s = stamp_s;
        hold.fired = false;
      }
      hold.last_pose_s = stamp_s;
    }
    else if (hold.holding && stamp_s - hold.last_pose_s > config_.max_gap_s)
      hold.holding = false;  // released: the same pose may command again

    if (!posing || !hold.holding || hold.fired ||
        stamp_s - hold.since_s < config_.hold_s[static_cast<std::size_t>(hold.pose)])
      continue;
    hold.fired = true;  // one command per hold, whether it counted or not
    if (!engaged_)
    {
      if (hold.pose == Command::ActivateCommunication)
      {
        engaged_ = key;
        last_command_s_ = stamp_s;
        out.push_back({ hold.pose, stamp_s, camera, person.id, "gesture" });
      }
      continue;
    }
    if (!(*engaged_ == key) || hold.pose == Command::ActivateCommunication)
      continue;
    last_command_s_ = stamp_s;
    if (hold.pose == Command::DeactivateCommunication)
      out.push_back(deactivate(stamp_s, "gesture"));
    else
      out.push_back({ hold.pose, stamp_s, camera, person.id, "gesture" });
  }

  // This camera's people not in the frame: forgotten after lost_s.
  for (auto it = holds_.begin(); it != holds_.end();)
  {
    if (it->first.camera == camera && stamp_s - it->second.last_seen_s > config_.lost_s)
    {
      if (engaged_ && *engaged_ == it->first)
        out.push_back(deactivate(stamp_s, "engaged person lost"));
      it = holds_.erase(it);
    }
    else
      ++it;
  }
  if (engaged_ && stamp_s - last_command_s_ > config_.idle_timeout_s)
    out.push_back(deactivate(stamp_s, "idle"));
  return out;
}

std::vector<CommandEvent> GestureMachine::cameraLost(const std::string& camera, double stamp_s)
{
  std::vector<CommandEvent> out;
  for (auto it = holds_.begin(); it != holds_.end();)
    it = it->first.camera == camera ? holds_.erase(it) : std::next(it);
  if (engaged_ && engaged_->camera == camera)
    out.push_back(deactivate(stamp_s, "camera lost"));
  return out;
}

}  // namespace gesture_tracking
