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
  if (!(min_stop_s >= 0.0 && std::isfinite(min_stop_s)))
    throw std::invalid_argument("min_stop_s must be >= 0 s and finite");
  if (!(max_future_stamp_s >= 0.0 && std::isfinite(max_future_stamp_s)))
    throw std::invalid_argument("max_future_stamp_s must be >= 0 s and finite");
  if (!(max_stamp_step_back_s >= 0.0 && std::isfinite(max_stamp_step_back_s)))
    throw std::invalid_argument("max_stamp_step_back_s must be >= 0 s and finite");
  if (required_joints.empty())
    throw std::invalid_argument("required_joints must name at least one joint");
  for (std::size_t i = 0; i < required_joints.size(); ++i)
  {
    if (required_joints[i].empty())
      throw std::invalid_argument("required_joints: an empty name");
    if (std::find(required_joints.begin(), required_joints.begin() + i, required_joints[i]) != required_joints.begin() + i)
      throw std::invalid_argument("required_joints: '" + required_joints[i] + "' twice");
  }
  if (!(v_slow_mm_s > 0.0 && v_slow_mm_s <= collaborative_cap_mm_s))
    throw std::invalid_argument("v_slow_mm_s must be > 0 and at most collaborative_cap_mm_s");
  if (!(collaborative_cap_mm_s > 0.0 && collaborative_cap_mm_s <= 250.0))
    throw std::invalid_argument("collaborative_cap_mm_s must be in (0, 250] mm/s (ISO 10218-1)");
  for (const auto& [name, watch] : { std::pair<const char*, InputWatch>{ "distance", distance }, { "scanners", scanners },
                                     { "cell_io", cell_io }, { "joint_states", joint_states } })
    if (!(watch.max_age_s > 0.0 && watch.max_age_s < 10.0))
      throw std::invalid_argument(std::string("inputs.") + name + ".max_age_s must be in (0, 10) s");
  for (const auto& [joint, age] : joint_max_age_s)
  {
    if (std::find(required_joints.begin(), required_joints.end(), joint) == required_joints.end())
      throw std::invalid_argument("joint_max_age_s: '" + joint + "' is not one of required_joints");
    if (!(age > 0.0 && age < 10.0))
      throw std::invalid_argument("joint_max_age_s: '" + joint + "' must be in (0, 10) s");
  }
}

namespace
{
const std::string kRestoredPrefix = "latched before the restart: ";

std::string seconds(double s)
{
  std::ostringstream o;
  o << s << " s";
  return o.str();
}

std::string metres(double m)
{
  std::ostringstream o;
  o << m << " m";
  return o.str();
}
}  // namespace

SafetyLogic::SafetyLogic(const SafetyConfig& config, const std::optional<PersistedState>& previous) : config_(config)
{
  config_.validate();
  motion_ = config_.motion_at_start;
  if (!previous)
    return;  // the first start
  if (!previous->clean_shutdown)
  {
    unclean_start_ = true;  // nobody has seen the cell since: the robot moves only on a start command
    motion_ = false;
  }
  if (previous->emergency_latched)
  {
    latched_ = true;  // a restart is no reset
    motion_ = false;
    const std::string& cause = previous->latch_cause;
    latch_cause_ = cause.compare(0, kRestoredPrefix.size(), kRestoredPrefix) == 0 ? cause
                   : cause.empty()                                             ? kRestoredPrefix + "(no cause recorded)"
                                                                               : kRestoredPrefix + cause;
  }
}

double velocityScaling(double d, double d_min, double d_max)
{
  if (std::isnan(d) || d <= d_min)
    return 0.0;
  if (d > d_max)
    return 1.0;
  return (d - d_min) / (d_max - d_min);
}

void SafetyLogic::onDistance(const DistanceInput& input, double now_steady_s, double now_data_s)
{
  distance_at_ = now_steady_s;
  // The receiver's clock itself went back (a looping bag, a restarted simulator): the stamps
  // start afresh, and so does the dwell.
  const bool clock_restarted = data_clock_ && now_data_s < *data_clock_ - config_.max_stamp_step_back_s;
  if (clock_restarted)
  {
    events_.push_back({ now_steady_s, "", "",
                        "data clock went back by " + seconds(*data_clock_ - now_data_s) + ": distance stamps start afresh" });
    newest_stamp_.reset();
    clear_since_ = -1.0;
  }
  if (std::isfinite(now_data_s) && (!data_clock_ || clock_restarted || now_data_s > *data_clock_))
    data_clock_ = now_data_s;

  std::string problem;
  if (!std::isfinite(input.stamp_s))
    problem = "stamp not finite";
  else if (!std::isfinite(now_data_s))
    problem = "the data clock is not finite";
  else if (input.stamp_s - now_data_s > config_.max_future_stamp_s)
    problem = "stamp in the future by " + seconds(input.stamp_s - now_data_s) + " (max_future_stamp_s " +
              seconds(config_.max_future_stamp_s) + ")";
  else if (newest_stamp_ && *newest_stamp_ - input.stamp_s > config_.max_stamp_step_back_s)
    problem = "stamp went back by " + seconds(*newest_stamp_ - input.stamp_s) + " (max_stamp_step_back_s " +
              seconds(config_.max_stamp_step_back_s) + ")";
  if (!problem.empty())
  {
    // Never a clear distance, and never data time for the dwell.
    DistanceInput bad = input;
    bad.valid = false;
    bad.reasons.insert(bad.reasons.begin(), problem);
    distance_ = std::move(bad);
    return;
  }
  distance_ = input;
  // A few ms back are accepted but do not move the dwell's clock back.
  if (!newest_stamp_ || input.stamp_s > *newest_stamp_)
    newest_stamp_ = input.stamp_s;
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

std::string SafetyLogic::onJointStates(const std::vector<std::string>& names, const std::vector<double>& positions, double now_s)
{
  // Merged per name: a message of some joints (the doors alone) feeds those joints' watchdogs.
  const std::string problem = joints_.add(names, positions, now_s, now_s);
  if (problem.empty())
    joint_problem_.clear();
  else
    joint_problem_ = problem;  // does not feed the watchdog; named when a joint's expires
  return problem;
}

void SafetyLogic::setPhase(Phase phase, double now_s)
{
  if (phase != phase_)
    events_.push_back({ now_s, std::string("phase ") + phaseName(phase_), std::string("phase ") + phaseName(phase), "phase set" });
  phase_ = phase;
  if (!isCollaborative(phase_))
    enter_requested_ = false;  // a request to enter lapses when the phase allows nobody in
}

bool SafetyLogic::requestPhase(Phase phase, double now_s, std::string* why)
{
  std::string reason;
  if (phase == Phase::Unknown)
    reason = "unknown phase";
  else if (!isCollaborative(phase))
  {
    if (!cell_ || cell_at_ + config_.cell_io.max_age_s < now_s)
      reason = "the cell I/O is not known";
    else if (!cell_->all_doors_closed)
      reason = "a door is open";
    else if (!scanners_ || !scanners_->ok || scanners_at_ + config_.scanners.max_age_s < now_s)
      reason = "the scanners are not trusted";
    else if (scanners_->persons_in_cabin > 0)
      reason = std::to_string(scanners_->persons_in_cabin) + " person(s) in the cell";
  }
  if (!reason.empty())
  {
    if (why)
      *why = reason;
    events_.push_back({ now_s, "", "", std::string("phase ") + phaseName(phase) + " refused: " + reason });
    return false;
  }
  setPhase(phase, now_s);
  return true;
}

void SafetyLogic::requestStop(double now_s, const std::string& who)
{
  motion_ = false;
  events_.push_back({ now_s, "", "", "stop requested by " + who });
}

// What is wrong now, by channel. The lists hold a line for a fault gone but still held; each flag
// has its value now (raw) and held, and why it is held when no longer present.
struct SafetyLogic::Faults
{
  struct Flag
  {
    bool now = false, held = false;
    std::string why_held;  // when held but no longer present
  };
  std::vector<std::string> camera;   // the depth channel cannot be trusted
  std::vector<std::string> scanner;  // the scanners cannot be trusted
  std::vector<std::string> other;    // cell I/O missing or a configuration mismatch: a protective stop until it is gone
  Flag person;     // the scanners see someone in the cabin (the protective zone included)
  Flag intrusion;  // the scanners see someone in the protective zone
  Flag door_open;  // a door open, or the doors unknown (cell I/O missing)
  Flag estop;      // the emergency-stop button pressed (its latest known state)
  Flag spindle;    // the spindle running with a door open or a person in the cabin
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
    else if (!(distance_->rho_m > config_.d_max_m + config_.hysteresis_m))
      f.other.push_back("configuration mismatch: the depth pipeline watches " + metres(distance_->rho_m) +
                        " around the robot (its rho_m), not beyond d_max_m plus hysteresis_m " +
                        metres(config_.d_max_m + config_.hysteresis_m) +
                        ": a person between them would read as nobody, and full speed could never resume");
  }
  const std::string joints_stale = joints_.stale(config_.required_joints, now_s, config_.jointAges());
  if (!joints_stale.empty())  // the virtual robot is unknown
    f.camera.push_back("joint states: " + joints_stale + (joint_problem_.empty() ? "" : "; the latest refused: " + joint_problem_));
  if (!stale("scanners", scanners_at_, config_.scanners, f.scanner) && scanners_)
  {
    if (!scanners_->ok)
    {
      f.scanner.push_back("scanners not trusted");
      for (const auto& r : scanners_->reasons)
        f.scanner.push_back("scanners: " + r);
    }
    f.person.now = scanners_->persons_in_cabin > 0 || scanners_->protective_intruded;
    f.intrusion.now = scanners_->protective_intruded;
  }
  const bool cell_fresh = !stale("cell I/O", cell_at_, config_.cell_io, f.other) && cell_;
  f.door_open.now = !cell_fresh || !cell_->all_doors_closed;
  f.estop.now = cell_ && cell_->emergency_stop_pressed;  // the latest known: pressed until known released
  f.spindle.now = cell_ && cell_->spindle_running && (!cell_->all_doors_closed || f.person.now);
  for (Faults::Flag* flag : { &f.person, &f.intrusion, &f.door_open, &f.estop, &f.spindle })
    flag->held = flag->now;
  return f;
}

bool SafetyLogic::update(Held& held, bool present, double now_s) const
{
  const bool was_held = now_s - held.last_at < config_.fault_clear_s || now_s - held.first_at < config_.min_stop_s;
  if (present)
  {
    if (!was_held)
      held.first_at = now_s;  // a new onset
    held.last_at = now_s;
    return true;
  }
  return was_held;
}

SafetyLogic::Faults SafetyLogic::faults(double now_s)
{
  Faults f = rawFaults(now_s);
  if (!started_)
    return f;  // before the start the settle time debounces, and nothing moves
  auto why_held = [&](const Held& h, const std::string& what) {
    std::ostringstream s;
    if (now_s - h.last_at < config_.fault_clear_s)
      s << what << " gone " << now_s - h.last_at << " s ago: held for fault_clear_s (" << config_.fault_clear_s << " s)";
    else
      s << what << " began " << now_s - h.first_at << " s ago: held for min_stop_s (" << config_.min_stop_s << " s)";
    return s.str();
  };
  auto hold = [&](std::vector<std::string>& reasons, Held& h, const char* what) {
    if (update(h, !reasons.empty(), now_s) && reasons.empty())
      reasons.push_back(why_held(h, what));
  };
  hold(f.camera, camera_held_, "camera-side fault");
  hold(f.scanner, scanner_held_, "scanner fault");
  hold(f.other, other_held_, "cell I/O or configuration fault");
  auto hold_flag = [&](Faults::Flag& flag, Held& h, const char* what) {
    flag.held = update(h, flag.now, now_s);
    if (flag.held && !flag.now)
      flag.why_held = why_held(h, what);
  };
  hold_flag(f.person, person_held_, "a person in the cabin (scanners)");
  hold_flag(f.intrusion, intrusion_held_, "scanners: a person in the protective zone");
  hold_flag(f.door_open, door_held_, "a door open");
  hold_flag(f.estop, estop_held_, "the emergency-stop button pressed");
  hold_flag(f.spindle, spindle_held_, "the spindle running with a door open or a person inside");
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
      unclean_start_ = false;
      break;
    case Command::StopMotion:
      motion_ = false;  // stopping is always allowed
      break;
    case Command::SpeedLimitOn:
      speed_limit_ = true;
      break;
    case Command::SpeedLimitOff:
      // SafeMove may be switched off only with every door closed and the cell verified empty.
      if (f.door_open.held || !f.other.empty())
        return refuse(f.door_open.now ? "a door is open (or the doors are unknown)" : f.door_open.why_held);
      if (!f.scanner.empty() || f.person.held)
        return refuse("the cell is not verified empty" + (f.person.held && !f.person.now ? ": " + f.person.why_held : ""));
      speed_limit_ = false;
      break;
    case Command::RequestEnter:
    {
      std::string reason;
      if (!allowEnter(&reason))
        return refuse(reason);
      break;
    }
    default:
      break;
  }
  events_.push_back({ now_s, "", "", std::string("command '") + commandName(command) + "'" });
  return true;
}

bool SafetyLogic::requestReset(double now_s, std::string* why)
{
  const Faults f = faults(now_s);
  auto flag_text = [](const Faults::Flag& flag, const std::string& present) { return flag.now ? present : flag.why_held; };
  std::string reason;
  if (!started_)
    reason = "the cell is still starting: the scanners, the cell I/O and the joint states have not settled";
  else if (!f.scanner.empty())
    reason = "the scanners are not trusted: " + f.scanner.front();
  else if (f.person.held)
    reason = flag_text(f.person, "the scanners see a person in the cabin");
  else if (!f.camera.empty())
    reason = "a camera-side fault remains: " + f.camera.front();
  else if (!f.other.empty())
    reason = f.other.front();
  else if (f.estop.held)
    reason = flag_text(f.estop, "the emergency-stop button is pressed");
  else if (f.spindle.held)
    reason = flag_text(f.spindle, "the spindle is running with a door open or a person inside");
  else if (!isCollaborative(phase_) && phase_ != Phase::Unknown && f.door_open.held)
    reason = std::string("phase ") + phaseName(phase_) + ": " + flag_text(f.door_open, "a door is open");
  else if (latched_ && now_s - latched_at_ < config_.min_stop_s)
    reason = "the emergency stop is held for min_stop_s (" + seconds(config_.min_stop_s) + "): latched " +
             seconds(now_s - latched_at_) + " ago";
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

double SafetyLogic::dMin() const
{
  const double fused = distance_ && distance_->valid && std::isfinite(distance_->d_min_m) ? distance_->d_min_m : 0.0;
  return std::max(config_.d_min_m, fused);
}

double SafetyLogic::seenDistance() const
{
  // Nothing within rho says "at least rho", not "nothing anywhere": with d_min raised to S_p
  // beyond rho, that is not far enough.
  return distance_ ? std::min(distance_->distance_m, distance_->rho_m) : std::numeric_limits<double>::quiet_NaN();
}

double SafetyLogic::dMax() const { return std::max(config_.d_max_m, dMin()); }

bool SafetyLogic::requestStart(double now_s, std::string* why)
{
  std::string reason;
  if (!started_)
    reason = "the cell is still starting";
  else if (latched_)
    reason = "emergency stop latched: reset first";
  if (!reason.empty())
  {
    if (why)
      *why = reason;
    events_.push_back({ now_s, "", "", "start refused: " + reason });
    return false;
  }
  motion_ = true;
  unclean_start_ = false;
  events_.push_back({ now_s, "", "", "start" });
  return true;
}

bool SafetyLogic::allowEnter(std::string* why)
{
  if (!isCollaborative(phase_))
  {
    *why = std::string("phase ") + phaseName(phase_) + " does not allow a person in the cell";
    return false;
  }
  enter_requested_ = true;
  speed_limit_ = true;  // a person coming in: SafeMove on
  return true;
}

bool SafetyLogic::requestEnter(double now_s, std::string* why)
{
  std::string reason;
  if (!allowEnter(&reason))
  {
    if (why)
      *why = reason;
    events_.push_back({ now_s, "", "", "enter refused: " + reason });
    return false;
  }
  events_.push_back({ now_s, "", "", "enter requested: speed limit on" });
  return true;
}

Decision SafetyLogic::evaluate(double now_s)
{
  // Until the scanners, the cell I/O and the joint states have been good for start_settle_s
  // without a break, the cell is starting: stopped, not latched (a cell coming up, its sensors
  // still settling, needs no reset). The cameras are not waited for: without them the scanners
  // decide (fig. 19).
  if (!started_)
  {
    const Faults raw = rawFaults(now_s);  // the settle time is the start's own debounce
    const bool good = raw.scanner.empty() && raw.other.empty() && joints_.stale(config_.required_joints, now_s, config_.jointAges()).empty();
    if (!good)
      good_since_ = -1.0;
    else if (good_since_ < 0.0)
      good_since_ = now_s;
    started_ = good && now_s - good_since_ >= config_.start_settle_s;
  }
  const Faults f = faults(now_s);
  Decision d;
  auto all_reasons = [&](std::initializer_list<const std::vector<std::string>*> lists) {
    for (const auto* l : lists)
      d.reasons.insert(d.reasons.end(), l->begin(), l->end());
  };
  std::vector<std::string> held;  // flags no longer present but still held
  for (const Faults::Flag* flag : { &f.person, &f.intrusion, &f.door_open, &f.estop, &f.spindle })
    if (flag->held && !flag->now)
      held.push_back(flag->why_held);
  if (unclean_start_)
    held.push_back("the previous run did not end cleanly: a start command is needed (motion_at_start ignored)");
  // Triggers look at the inputs as they are now; what is held decides when it is over.
  const bool cell_empty = f.scanner.empty() && !f.person.now;
  const bool cell_clear_held = f.scanner.empty() && !f.person.held;
  d.spindle_allowed = !f.door_open.held && cell_clear_held;

  // Emergency stops (Safe Stand Still), latched: the stricter channel wins.
  std::string latch;
  if (!started_)
    ;
  else if (f.estop.now)
    latch = "emergency-stop button pressed";
  else if (f.spindle.now)
    latch = f.person.now ? "spindle running with a person in the cabin" : "spindle running with a door open";
  else if (!f.camera.empty() && !cell_empty)
    latch = f.person.now ? "camera-side fault with a person in the cabin (scanners)"
                         : "camera-side fault and the scanners not trusted";
  else if (!isCollaborative(phase_) && phase_ != Phase::Unknown && (f.door_open.now || !cell_empty))
    latch = std::string("phase ") + phaseName(phase_) + (f.door_open.now ? ": a door is open" : ": the cell is not empty");
  if (!latch.empty() && !latched_)
  {
    latched_ = true;
    latched_at_ = now_s;
    latch_cause_ = latch;
  }
  if (!started_ && !latched_)
  {
    d.mode = Decision::Mode::ProtectiveStop;
    d.state = "STARTING";
    d.rule = "waiting for the scanners, the cell I/O and the joint states to settle";
    all_reasons({ &f.camera, &f.scanner, &f.other, &held });
  }
  else if (latched_)
  {
    d.mode = Decision::Mode::EmergencyStop;
    d.state = "EMERGENCY_STOP";
    d.rule = latch_cause_;
    d.reset_needed = true;
    all_reasons({ &f.camera, &f.scanner, &f.other, &held });
  }
  else
  {
    // Speed and separation monitoring: a stricter level at once; back towards full speed one
    // level at a time, each only once the distance has stayed above the level's threshold plus
    // the hysteresis for the dwell time (data time), and the level has lasted min_stop_s (steady).
    double scaling = 1.0;
    const bool camera_fault = !f.camera.empty();
    if (!camera_fault && distance_ && newest_stamp_)
    {
      if (camera_was_faulted_)
      {
        // When the cameras come back, the way up starts from a stop (the fault was held already).
        camera_was_faulted_ = false;
        if (level_ != Level::Stop)
          level_since_ = -1e9;
        level_ = Level::Stop;
        clear_since_ = -1.0;
      }
      const double dist = seenDistance();
      const Level target = dist <= dMin() ? Level::Stop : dist <= dMax() ? Level::Reduced : Level::Full;
      if (target >= level_)
      {
        if (target > level_)
          level_since_ = now_s;
        level_ = target;
        clear_since_ = -1.0;
      }
      else
      {
        const double threshold = (level_ == Level::Stop ? dMin() : dMax()) + config_.hysteresis_m;
        if (dist > threshold)
        {
          // The dwell is the data's: the distance has said "clear" for resume_dwell_s of data
          // time, whatever the pace of delivery (a replay decides as the live run did). Only
          // accepted stamps count (onDistance).
          const double data_now = *newest_stamp_;
          if (clear_since_ < 0.0)
            clear_since_ = data_now;
          if (data_now - clear_since_ >= config_.resume_dwell_s && now_s - level_since_ >= config_.min_stop_s)
          {
            level_ = static_cast<Level>(static_cast<int>(level_) - 1);
            level_since_ = now_s;
            clear_since_ = level_ == target ? -1.0 : data_now;  // the next level needs its own dwell
          }
        }
        else
          clear_since_ = -1.0;
      }
      if (target > Level::Full)
        person_hold_ = true;
      if (level_ == Level::Full)
        person_hold_ = false;
      if (level_ == Level::Reduced && config_.continuous_scaling)
        scaling = velocityScaling(dist, dMin(), dMax());
    }
    else
    {
      // The distance is unknown: what it last demanded because of a person stays (it cannot
      // have been clear for its dwell), and the way up starts from a stop once it is back.
      camera_was_faulted_ = true;
      clear_since_ = -1.0;
    }
    const bool held_stop = camera_fault && person_hold_ && level_ == Level::Stop;
    const bool held_reduced = camera_fault && person_hold_ && level_ == Level::Reduced;
    std::vector<std::string> caps;
    double cap = std::numeric_limits<double>::infinity();
    auto add_cap = [&](double value, const std::string& why) {
      cap = std::min(cap, value);
      caps.push_back(why);
    };
    if (f.door_open.held)
      add_cap(config_.collaborative_cap_mm_s, "a door is open: SafeMove on");
    if (speed_limit_)
      add_cap(config_.collaborative_cap_mm_s, "speed limitation on");
    if (camera_fault)  // (with a person it latched above)
      add_cap(config_.collaborative_cap_mm_s, "camera-side fault, the scanners see an empty cell: collaborative cap");
    if (!camera_fault && level_ == Level::Reduced && !config_.continuous_scaling)
      add_cap(config_.v_slow_mm_s, distance_ && seenDistance() <= dMax()
                                       ? "a person within d_max"
                                       : "resuming: the distance must stay above d_max plus the hysteresis for the dwell time");
    if (held_reduced)
      add_cap(config_.v_slow_mm_s, "a person was within d_max when the camera-side fault began: v_slow until the distance is back and clear");

    std::string stop;
    bool no_start = false;
    if (!f.other.empty())
      stop = f.other.front();
    else if (!f.scanner.empty())
      stop = "the scanners are not trusted";  // cameras working: the channel's diversity is gone
    else if (f.intrusion.held)
      stop = "scanners: a person in the protective zone";  // whatever the distance says: the stricter wins
    else if (!motion_)
    {
      no_start = true;
      stop = unclean_start_ ? "no start command: the previous run did not end cleanly (motion_at_start ignored)" : "no start command";
    }
    else if (held_stop)
      stop = "a person was within d_min when the camera-side fault began: stopped until the distance is back and clear";
    else if (!camera_fault && level_ == Level::Stop)
      stop = !distance_ ? "no distance yet"
             : seenDistance() <= dMin()
                 ? "a person within d_min"
                 : "resuming: the distance must stay above d_min plus the hysteresis for the dwell time";
    if (!stop.empty())
    {
      d.mode = Decision::Mode::ProtectiveStop;
      d.state = no_start ? "STOPPED" : "PROTECTIVE_STOP";
      d.rule = stop;
    }
    else
    {
      d.mode = Decision::Mode::Run;
      d.scaling = held_reduced ? 1.0 : scaling;
      d.limit_active = std::isfinite(cap);
      d.limit_mm_s = d.limit_active ? cap : 0.0;
      d.state = camera_fault ? "COLLABORATIVE_CAP" : level_ == Level::Reduced ? "REDUCED_SPEED" : "FULL_SPEED";
      d.rule = caps.empty() ? "nothing near" : caps.back();
    }
    all_reasons({ &f.camera, &f.scanner, &f.other, &held, &caps });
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
