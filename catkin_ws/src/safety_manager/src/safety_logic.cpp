#include "safety_manager/safety_logic.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace safety_manager
{

Phase parsePhase(const std::string& name)
{
  for (const Phase p : { Phase::SO, Phase::QA, Phase::AF, Phase::FP, Phase::MF })
    if (name == phaseName(p))
      return p;
  return Phase::Unknown;
}

const char* phaseName(Phase phase)
{
  switch (phase)
  {
    case Phase::SO:
      return "SO";
    case Phase::QA:
      return "QA";
    case Phase::AF:
      return "AF";
    case Phase::FP:
      return "FP";
    case Phase::MF:
      return "MF";
    default:
      return "unknown";
  }
}

bool isCollaborative(Phase phase)
{
  return phase == Phase::SO || phase == Phase::QA || phase == Phase::MF;
}

namespace
{
struct CommandNames
{
  const char* name;  ///< for people
  const char* key;   ///< for configuration files
};
constexpr std::array<CommandNames, kCommands> kCommandNames{ {
    { "activate communication", "activate_communication" },
    { "deactivate communication", "deactivate_communication" },
    { "start motion", "start_motion" },
    { "stop motion", "stop_motion" },
    { "speed limitation on", "speed_limit_on" },
    { "speed limitation off", "speed_limit_off" },
    { "request to enter", "request_enter" },
} };
}  // namespace

const char* commandName(Command command)
{
  const auto i = static_cast<std::size_t>(command);
  return i < kCommands ? kCommandNames[i].name : "unknown";
}

const char* commandKey(Command command)
{
  const auto i = static_cast<std::size_t>(command);
  return i < kCommands ? kCommandNames[i].key : "unknown";
}

void SafetyConfig::validate() const
{
  if (!(d_min_m > 0.0 && d_min_m < d_max_m))
    throw std::invalid_argument("d_min_m must be > 0 and below d_max_m");
  if (!(d_max_m < 10.0))
    throw std::invalid_argument("d_max_m must be below 10 m");
  if (!(hysteresis_m >= 0.0 && hysteresis_m < d_max_m - d_min_m))
    throw std::invalid_argument("hysteresis_m must be in [0, d_max_m - d_min_m)");
  if (!(fault_clear_s >= 0.0 && fault_clear_s < 60.0))
    throw std::invalid_argument("fault_clear_s must be in [0, 60) s");
  if (!(start_settle_s >= 0.0 && start_settle_s < 60.0))
    throw std::invalid_argument("start_settle_s must be in [0, 60) s");
  if (!(resume_dwell_s >= 0.0 && resume_dwell_s < 60.0))
    throw std::invalid_argument("resume_dwell_s must be in [0, 60) s");
  if (!(v_slow_mm_s > 0.0 && v_slow_mm_s <= collaborative_cap_mm_s))
    throw std::invalid_argument("v_slow_mm_s must be > 0 and at most collaborative_cap_mm_s");
  if (!(collaborative_cap_mm_s > 0.0 && collaborative_cap_mm_s <= 250.0))
    throw std::invalid_argument("collaborative_cap_mm_s must be in (0, 250] mm/s (ISO 10218-1)");
  for (const auto& [name, watch] : { std::pair<const char*, InputWatch>{ "distance", distance }, { "scanners", scanners },
                                     { "cell_io", cell_io }, { "joint_states", joint_states } })
    if (!(watch.max_age_s > 0.0 && watch.max_age_s < 10.0))
      throw std::invalid_argument(std::string("inputs.") + name + ".max_age_s must be in (0, 10) s");
}

SafetyLogic::SafetyLogic(const SafetyConfig& config) : config_(config)
{
  config_.validate();
  motion_ = config_.motion_at_start;
}

void SafetyLogic::onDistance(const DistanceInput& input, double now_s)
{
  distance_ = input;
  distance_at_ = now_s;
  // The fused stamp may step back by a few ms (a frame's result after newer joint states'); a
  // large step back is a restarted clock (a looping bag): follow it.
  if (input.stamp_s > distance_data_s_ || input.stamp_s < distance_data_s_ - 1.0)
  {
    if (input.stamp_s < distance_data_s_ - 1.0)
      clear_since_ = -1.0;
    distance_data_s_ = input.stamp_s;
  }
}

void SafetyLogic::onScanners(const ScannerInput& input, double now_s)
{
  scanners_ = input;
  scanners_at_ = now_s;
}

void SafetyLogic::onCell(const CellInput& input, double now_s)
{
  cell_ = input;
  cell_at_ = now_s;
}

void SafetyLogic::onJointStates(double now_s) { joints_at_ = now_s; }

void SafetyLogic::setPhase(Phase phase, double now_s)
{
  if (phase != phase_)
    events_.push_back({ now_s, std::string("phase ") + phaseName(phase_), std::string("phase ") + phaseName(phase), "phase set" });
  phase_ = phase;
}

// What is wrong now, by channel.
struct SafetyLogic::Faults
{
  std::vector<std::string> camera;   // the depth channel cannot be trusted
  std::vector<std::string> scanner;  // the scanners cannot be trusted
  std::vector<std::string> other;    // cell I/O: a protective stop until it is back
  bool person_inside = false;        // the scanners see someone in the cabin
};

SafetyLogic::Faults SafetyLogic::rawFaults(double now_s) const
{
  Faults f;
  auto stale = [&](const char* what, double at, const InputWatch& watch, std::vector<std::string>& into) {
    if (now_s - at > watch.max_age_s)
    {
      std::ostringstream s;
      if (at < -1e8)
        s << what << ": none yet";
      else
        s << what << ": none for " << now_s - at << " s (max " << watch.max_age_s << " s)";
      into.push_back(s.str());
      return true;
    }
    return false;
  };
  if (!stale("distance", distance_at_, config_.distance, f.camera) && distance_)
  {
    if (!distance_->valid)
    {
      f.camera.push_back("distance not valid");
      for (const auto& r : distance_->reasons)
        f.camera.push_back("distance: " + r);
    }
    else if (distance_->discontinuity)
      f.camera.push_back("distance discontinuity (calibration or filter fault)");
    else if (std::isnan(distance_->distance_m))
      f.camera.push_back("distance is NaN");
  }
  stale("joint states", joints_at_, config_.joint_states, f.camera);  // the virtual robot is unknown
  if (!stale("scanners", scanners_at_, config_.scanners, f.scanner) && scanners_)
  {
    if (!scanners_->ok)
    {
      f.scanner.push_back("scanners not trusted");
      for (const auto& r : scanners_->reasons)
        f.scanner.push_back("scanners: " + r);
    }
    f.person_inside = scanners_->persons_in_cabin > 0 || scanners_->protective_intruded;
  }
  stale("cell I/O", cell_at_, config_.cell_io, f.other);
  return f;
}

SafetyLogic::Faults SafetyLogic::faults(double now_s)
{
  Faults f = rawFaults(now_s);
  if (!started_)
    return f;  // before the start the settle time debounces, and nothing moves
  auto hold = [&](std::vector<std::string>& reasons, double& last_at, const char* what) {
    if (!reasons.empty())
      last_at = now_s;
    else if (now_s - last_at < config_.fault_clear_s)
    {
      std::ostringstream s;
      s << what << " gone " << now_s - last_at << " s ago: held for fault_clear_s (" << config_.fault_clear_s << " s)";
      reasons.push_back(s.str());
    }
  };
  hold(f.camera, camera_fault_at_, "camera-side fault");
  hold(f.scanner, scanner_fault_at_, "scanner fault");
  return f;
}

bool SafetyLogic::onCommand(Command command, double now_s, std::string* why)
{
  auto refuse = [&](const std::string& reason) {
    if (why)
      *why = reason;
    events_.push_back({ now_s, "", "", std::string("command '") + commandName(command) + "' refused: " + reason });
    return false;
  };
  if (command == Command::ActivateCommunication || command == Command::DeactivateCommunication)
  {
    communication_ = command == Command::ActivateCommunication;
    events_.push_back({ now_s, "", "", std::string("command '") + commandName(command) + "'" });
    return true;
  }
  if (!communication_)
    return refuse("communication is not active");
  const Faults f = faults(now_s);
  switch (command)
  {
    case Command::StartMotion:
      if (latched_)
        return refuse("emergency stop latched: reset first");
      motion_ = true;
      break;
    case Command::StopMotion:
      motion_ = false;  // stopping is always allowed
      break;
    case Command::SpeedLimitOn:
      speed_limit_ = true;
      break;
    case Command::SpeedLimitOff:
      // SafeMove may be switched off only with every door closed and the cell verified empty.
      if (!cell_ || !cell_->all_doors_closed || !f.other.empty())
        return refuse("a door is open (or the doors are unknown)");
      if (!f.scanner.empty() || f.person_inside)
        return refuse("the cell is not verified empty");
      speed_limit_ = false;
      break;
    case Command::RequestEnter:
      if (!isCollaborative(phase_))
        return refuse(std::string("phase ") + phaseName(phase_) + " does not allow a person in the cell");
      enter_requested_ = true;
      speed_limit_ = true;  // a person coming in: SafeMove on
      break;
    default:
      break;
  }
  events_.push_back({ now_s, "", "", std::string("command '") + commandName(command) + "'" });
  return true;
}

bool SafetyLogic::requestReset(double now_s, std::string* why)
{
  const Faults f = faults(now_s);
  std::string reason;
  if (!f.scanner.empty())
    reason = "the scanners are not trusted: " + f.scanner.front();
  else if (f.person_inside)
    reason = "the scanners see a person in the cabin";
  else if (!f.camera.empty())
    reason = "a camera-side fault remains: " + f.camera.front();
  else if (!f.other.empty())
    reason = f.other.front();
  else if (cell_ && cell_->emergency_stop_pressed)
    reason = "the emergency-stop button is pressed";
  if (!reason.empty())
  {
    if (why)
      *why = reason;
    events_.push_back({ now_s, "", "", "reset refused: " + reason });
    return false;
  }
  if (latched_)
    events_.push_back({ now_s, "EMERGENCY_STOP", "STOPPED", "reset" });
  latched_ = false;
  latch_cause_.clear();
  motion_ = false;  // permission back, motion not: a start command is needed
  return true;
}

Decision SafetyLogic::evaluate(double now_s)
{
  const Faults f = faults(now_s);
  Decision d;
  auto all_reasons = [&](std::initializer_list<const std::vector<std::string>*> lists) {
    for (const auto* l : lists)
      d.reasons.insert(d.reasons.end(), l->begin(), l->end());
  };
  const bool doors_closed = cell_ && f.other.empty() && cell_->all_doors_closed;
  const bool cell_empty = f.scanner.empty() && !f.person_inside;
  d.spindle_allowed = doors_closed && cell_empty;

  // Until the scanners, the cell I/O and the joint states have been good for start_settle_s
  // without a break, the cell is starting: stopped, not latched (a cell coming up, its sensors
  // still settling, needs no reset). The cameras are not waited for: without them the scanners
  // decide (fig. 19).
  if (!started_)
  {
    const Faults raw = rawFaults(now_s);  // the settle time is the start's own debounce
    const bool good = raw.scanner.empty() && raw.other.empty() && now_s - joints_at_ <= config_.joint_states.max_age_s;
    if (!good)
      good_since_ = -1.0;
    else if (good_since_ < 0.0)
      good_since_ = now_s;
    started_ = good && now_s - good_since_ >= config_.start_settle_s;
  }
  const bool all_seen = started_;
  // Emergency stops (Safe Stand Still), latched: the stricter channel wins.
  std::string latch;
  if (!all_seen)
    ;
  else if (cell_ && cell_->emergency_stop_pressed)
    latch = "emergency-stop button pressed";
  else if (!f.camera.empty() && !cell_empty)
    latch = f.person_inside ? "camera-side fault with a person in the cabin (scanners)"
                            : "camera-side fault and the scanners not trusted";
  else if (!isCollaborative(phase_) && phase_ != Phase::Unknown && (!doors_closed || !cell_empty))
    latch = std::string("phase ") + phaseName(phase_) + (!doors_closed ? ": a door is open" : ": the cell is not empty");
  if (!latch.empty() && !latched_)
  {
    latched_ = true;
    latch_cause_ = latch;
  }
  if (!all_seen && !latched_)
  {
    d.mode = Decision::Mode::ProtectiveStop;
    d.state = "STARTING";
    d.rule = "waiting for the scanners, the cell I/O and the joint states to settle";
    all_reasons({ &f.camera, &f.scanner, &f.other });
  }
  else if (latched_)
  {
    d.mode = Decision::Mode::EmergencyStop;
    d.state = "EMERGENCY_STOP";
    d.rule = latch_cause_;
    d.reset_needed = true;
    all_reasons({ &f.camera, &f.scanner, &f.other });
  }
  else
  {
    // Speed and separation monitoring: a stricter level at once; back towards full speed one
    // level at a time, each only once the distance has stayed above the level's threshold plus
    // the hysteresis for the dwell time.
    double scaling = 1.0;
    if (f.camera.empty() && distance_)
    {
      const double dist = distance_->distance_m;
      const Level target = dist <= config_.d_min_m ? Level::Stop : dist <= config_.d_max_m ? Level::Reduced : Level::Full;
      if (target >= level_)
      {
        level_ = target;
        clear_since_ = -1.0;
      }
      else
      {
        const double threshold = (level_ == Level::Stop ? config_.d_min_m : config_.d_max_m) + config_.hysteresis_m;
        if (dist > threshold)
        {
          // The dwell is the data's: the distance has said "clear" for resume_dwell_s of data
          // time, whatever the pace of delivery (a replay decides as the live run did).
          const double data_now = distance_data_s_;
          if (clear_since_ < 0.0)
            clear_since_ = data_now;
          if (data_now - clear_since_ >= config_.resume_dwell_s)
          {
            level_ = static_cast<Level>(static_cast<int>(level_) - 1);
            clear_since_ = level_ == target ? -1.0 : data_now;  // the next level needs its own dwell
          }
        }
        else
          clear_since_ = -1.0;
      }
      if (level_ == Level::Reduced && config_.continuous_scaling)
        scaling = std::clamp(distance_->alpha, 0.0, 1.0);
    }
    else
    {
      level_ = Level::Stop;  // when the cameras come back, the way up starts from a stop
      clear_since_ = -1.0;
    }
    const bool camera_fault_cell_empty = !f.camera.empty();  // (with a person it latched above)
    std::vector<std::string> caps;
    double cap = std::numeric_limits<double>::infinity();
    auto add_cap = [&](double value, const std::string& why) {
      cap = std::min(cap, value);
      caps.push_back(why);
    };
    if (!doors_closed)
      add_cap(config_.collaborative_cap_mm_s, "a door is open: SafeMove on");
    if (speed_limit_)
      add_cap(config_.collaborative_cap_mm_s, "speed limitation on");
    if (camera_fault_cell_empty)
      add_cap(config_.collaborative_cap_mm_s, "camera-side fault, the scanners see an empty cell: collaborative cap");
    if (!camera_fault_cell_empty && level_ == Level::Reduced && !config_.continuous_scaling)
      add_cap(config_.v_slow_mm_s, distance_ && distance_->distance_m <= config_.d_max_m
                                       ? "a person within d_max"
                                       : "resuming: the distance must stay above d_max plus the hysteresis for the dwell time");

    std::string stop;
    if (!f.other.empty())
      stop = f.other.front();
    else if (!f.scanner.empty())
      stop = "the scanners are not trusted";  // cameras working: the channel's diversity is gone
    else if (scanners_ && scanners_->protective_intruded)
      stop = "scanners: a person in the protective zone";  // whatever the distance says: the stricter wins
    else if (!motion_)
      stop = "no start command";
    else if (!camera_fault_cell_empty && level_ == Level::Stop)
      stop = !distance_ ? "no distance yet"
             : distance_->distance_m <= config_.d_min_m
                 ? "a person within d_min"
                 : "resuming: the distance must stay above d_min plus the hysteresis for the dwell time";
    if (!stop.empty())
    {
      d.mode = Decision::Mode::ProtectiveStop;
      d.state = stop == "no start command" ? "STOPPED" : "PROTECTIVE_STOP";
      d.rule = stop;
    }
    else
    {
      d.mode = Decision::Mode::Run;
      d.scaling = scaling;
      d.limit_active = std::isfinite(cap);
      d.limit_mm_s = d.limit_active ? cap : 0.0;
      d.state = camera_fault_cell_empty ? "COLLABORATIVE_CAP" : level_ == Level::Reduced ? "REDUCED_SPEED" : "FULL_SPEED";
      d.rule = caps.empty() ? "nothing near" : caps.back();
    }
    all_reasons({ &f.camera, &f.scanner, &f.other, &caps });
  }
  if (d.state != last_state_)
  {
    events_.push_back({ now_s, last_state_, d.state, d.rule });
    last_state_ = d.state;
  }
  return d;
}

std::vector<Event> SafetyLogic::takeEvents()
{
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

}  // namespace safety_manager
