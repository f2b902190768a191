// The safety manager's rules (paper sections 2, 3.1, 4, 6.3: the Safety PLC and SafeMove), as a
// ROS-free state machine. Inputs come in with the steady time they arrived at; evaluate() gives
// the speed command to send and the safety state with the rule and the inputs behind it. The
// stricter of two disagreeing inputs always wins; anything missing, late or at fault leads to a
// stop, never to "clear". A stop, once made, sticks: for at least min_stop_s, and until what
// caused it has been clear for its own dwell (resume_dwell_s of data time for the distance,
// fault_clear_s for everything else); a restart never clears a latch nor moves by itself.
#pragma once

#include <cstddef>
#include <optional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "safety_manager/state_file.h"

#include "cell_model/joint_states.h"
#include "cell_model/safety_commands.h"

namespace safety_manager
{

/// The working phases of section 3.1 (fig. 5): set-up/operator (SO), quality assessment (QA),
/// abrasive finishing (AF), fluid-jet polishing (FP), manual finishing (MF).
enum class Phase
{
  Unknown,
  SO,
  QA,
  AF,
  FP,
  MF,
};
/// "SO" ... "MF"; anything else is Unknown.
Phase parsePhase(const std::string& name);
const char* phaseName(Phase phase);
/// The HRC table of fig. 5: SO, QA and MF allow a person in the cell; AF and FP do not (and an
/// unknown phase does not either).
bool isCollaborative(Phase phase);

/// The contactless commands (cell_model/safety_commands.h), the safety manager's inputs.
using cell_model::Command;
using cell_model::commandKey;
using cell_model::commandName;
using cell_model::kCommands;

/// How an input is watched: it must keep coming at least every max_age_s (steady time).
struct InputWatch
{
  double max_age_s = 0.2;
};

struct SafetyConfig
{
  double d_min_m = 0.05;            ///< at or below: Safe Tool Zone (protective stop)
  double d_max_m = 0.25;            ///< above: full speed; (d_min, d_max]: reduced
  double hysteresis_m = 0.03;       ///< back up a level only above the threshold plus this ...
  double resume_dwell_s = 0.5;      ///< ... held this long (data time: the distance's stamps, s)
  bool continuous_scaling = false;  ///< reduced speed: false = the constant v_slow cap, true = eq. 10's alpha
  double v_slow_mm_s = 20.0;        ///< the experiments' reduced speed
  double collaborative_cap_mm_s = 250.0;  ///< ISO 10218-1: any open door, speed limitation on, cameras failed
  bool motion_at_start = false;     ///< true: moving is permitted from the start (no start command needed)
  /// STARTING ends once the scanners, the cell I/O and the joint states have all been good this
  /// long without a break (steady s): a cell coming up flickers, and a flicker after the start
  /// with the cameras not yet working would latch an emergency stop.
  double start_settle_s = 1.0;
  /// A camera-side or scanner fault counts until it has been gone this long (steady s): an input
  /// at the edge of its limits (a camera at 10 Hz, a discontinuity flag expiring) must not make
  /// the state flap between the fault's reaction and normal operation.
  double fault_clear_s = 1.0;
  /// Every stop (PROTECTIVE_STOP, EMERGENCY_STOP, and REDUCED_SPEED as the lesser stop of full
  /// speed) lasts at least this long (steady s), whatever its cause does meanwhile: a one-sample
  /// cause must still reach the robot as a stop, and the robot must not be made to stop and go
  /// faster than its drives and the people near it can follow.
  double min_stop_s = 0.5;
  /// A distance stamped more than this ahead of the receiver's data clock (s) is invalid: a
  /// future stamp would count the resume dwell as already passed.
  double max_future_stamp_s = 0.05;
  /// A distance stamped more than this before the newest accepted one (s) is invalid (a few ms
  /// back are normal: a frame's result after newer joint states'). A data clock that itself goes
  /// back by more than this (a looping bag, a restarted simulator) starts the stamps afresh.
  double max_stamp_step_back_s = 0.1;
  /// Joint states are merged per name (cell_model::JointStateMerger: the robot driver and the door
  /// PLC publish separately): each of these must keep coming within its own age
  /// (joint_states.max_age_s, or joint_max_age_s for the joint), or the fault names it.
  std::vector<std::string> required_joints{ "track_joint", "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6" };
  std::map<std::string, double> joint_max_age_s;  ///< per joint, where it differs (a door PLC at 10 Hz)
  InputWatch distance{ 0.1 };       ///< depth_safety/distance (the fused distance)
  InputWatch scanners{ 0.1 };       ///< scanner_zones/state
  InputWatch cell_io{ 0.2 };        ///< cell/io
  InputWatch joint_states{ 0.05 };  ///< joint_states (each required joint, unless joint_max_age_s says otherwise)
  cell_model::JointAges jointAges() const { return { joint_states.max_age_s, joint_max_age_s }; }
  void validate() const;            ///< throws std::invalid_argument naming the field
};


/// Eq. 10: 0 at or below d_min, (d - d_min) / (d_max - d_min) up to d_max, 1 beyond. NaN gives 0
/// (unknown is not far).
double velocityScaling(double distance_m, double d_min_m, double d_max_m);

struct DistanceInput
{
  double stamp_s = 0.0;         ///< data time of the distance (the resume dwell counts in it)
  bool valid = false;           ///< a working camera gave a fresh distance
  double distance_m = 0.0;      ///< d_near (+inf: nothing within rho)
  /// The fusion's surveillance half side: +inf distance means "at least rho_m", and a rho_m below
  /// d_max (a configuration mismatch between the two) is a fault. +inf: a source without one.
  double rho_m = std::numeric_limits<double>::infinity();
  /// d_min in force at the fusion (its ISO/TS 15066 S_p with separation/use_for_d_min; 0: none):
  /// the larger of it and the configured d_min_m decides, and d_max is never below it.
  double d_min_m = 0.0;
  bool discontinuity = false;   ///< section 6.3: suspected calibration or filter fault
  std::vector<std::string> reasons;  ///< why not valid (camera health)
};

struct ScannerInput
{
  bool ok = false;  ///< the scanners' channel can be trusted
  std::size_t persons_in_cabin = 0;
  bool protective_intruded = false;
  std::vector<std::string> reasons;
};

struct CellInput
{
  bool all_doors_closed = false;
  /// The spindle is allowed only with the doors closed and nobody inside: running with a door open
  /// or a person in the cabin is an emergency stop (latched; the robot carries the spindle).
  bool spindle_running = false;
  bool emergency_stop_pressed = false;
};

struct Decision
{
  enum class Mode
  {
    Run,             ///< move at scaling, capped when limit_active
    ProtectiveStop,  ///< Safe Tool Zone: speed 0, power on, resumes by itself
    EmergencyStop,   ///< Safe Stand Still: brakes, power off, latched until reset
  };
  Mode mode = Mode::EmergencyStop;
  double scaling = 0.0;          ///< 0..1 on the programmed speed
  bool limit_active = false;
  double limit_mm_s = 0.0;       ///< the TCP speed cap when active
  bool spindle_allowed = false;  ///< the spindle may run (doors closed, nobody inside)
  std::string state;             ///< STARTING, STOPPED, FULL_SPEED, REDUCED_SPEED, COLLABORATIVE_CAP, PROTECTIVE_STOP, EMERGENCY_STOP
  std::string rule;              ///< the rule that decided
  std::vector<std::string> reasons;  ///< which inputs, one line each
  bool reset_needed = false;
};

struct Event
{
  double time_s = 0.0;  ///< steady
  std::string from, to, cause;
};

/// Not thread-safe. Times are steady seconds unless named data time.
class SafetyLogic
{
public:
  /// `previous`: what the last run left (StateFile::load(); nullopt on the first start). Latched
  /// then: it starts in EMERGENCY_STOP, reset needed, the cause saying it was latched before the
  /// restart. Not ended cleanly (a crash, a power cut): motion_at_start is ignored and a start
  /// command is needed, since nobody has seen what happened to the cell meanwhile.
  explicit SafetyLogic(const SafetyConfig& config, const std::optional<PersistedState>& previous = std::nullopt);

  /// `now_data_s` is the receiver's data clock (the ROS clock) at arrival. A stamp more than
  /// max_future_stamp_s ahead of it, or more than max_stamp_step_back_s behind the newest accepted
  /// stamp, makes the distance invalid (a camera-side fault); only accepted stamps advance the
  /// data time the resume dwell counts in.
  void onDistance(const DistanceInput& input, double now_steady_s, double now_data_s);
  void onScanners(const ScannerInput& input, double now_s);
  void onCell(const CellInput& input, double now_s);
  /// Feeds the joint-state watchdog only when jointStateProblem() against required_joints finds
  /// nothing; returns the problem otherwise (empty: accepted). The latest problem is named in the
  /// watchdog's reason when it expires.
  std::string onJointStates(const std::vector<std::string>& names, const std::vector<double>& positions, double now_s);
  void setPhase(Phase phase, double now_s);
  /// A phase asked for from outside (the process layer, the panel): an automatic phase (AF, FP)
  /// is refused, with why, unless the cell I/O says every door is closed and the trusted scanners
  /// see nobody in the cabin now; a collaborative phase is always granted; Unknown is refused.
  /// The rules of the phase then apply as with setPhase().
  bool requestPhase(Phase phase, double now_s, std::string* why = nullptr);
  /// A stop asked for from outside (the process layer on a failure, the HMI): always granted, as
  /// the gesture's stop motion is, but needs no communication; a start is needed to move again.
  void requestStop(double now_s, const std::string& who);

  /// A command; false (and why) when it does not count: communication not active, a safety stop
  /// in force, or its conditions not met. Activate/deactivate count always.
  bool onCommand(Command command, double now_s, std::string* why = nullptr);
  /// Accepted only once started, with the cell clear (the scanners trusted and nobody inside) and
  /// every fault and every latch cause gone for fault_clear_s, and the emergency stop at least
  /// min_stop_s old; restores the permission to move, never motion itself (a start is needed).
  bool requestReset(double now_s, std::string* why = nullptr);
  /// An operator's start at the panel (a signed request, not a gesture: it needs no
  /// communication): refused while latched or still starting; gives the permission to move, which
  /// every safety rule still limits, as a gesture's start does.
  bool requestStart(double now_s, std::string* why = nullptr);
  /// An operator's request to enter the cabin (at the panel or the HMI: a signed request, needing
  /// no communication; the gesture's RequestEnter is the same request): refused unless the phase
  /// allows a person in the cell; switches SafeMove's speed limit on. It opens no door and lifts no
  /// stop: the person coming in is then seen and every rule applies. The request lapses when
  /// the phase becomes one that allows nobody in (setPhase).
  bool requestEnter(double now_s, std::string* why = nullptr);

  /// The speed command and the state now. Records an event when the state changes.
  Decision evaluate(double now_s);
  /// Events since the last call, oldest first.
  std::vector<Event> takeEvents();

  /// The thresholds in force (published in safety/state).
  double dMinInForce() const { return dMin(); }
  double dMaxInForce() const { return dMax(); }
  bool communicationActive() const { return communication_; }
  bool speedLimitRequested() const { return speed_limit_; }
  Phase phase() const { return phase_; }
  bool enterRequested() const { return enter_requested_; }
  /// The emergency-stop latch and its cause, to be persisted on every change (a restart must find
  /// it latched); persisted() is the whole state to save while running (clean_shutdown false).
  bool latched() const { return latched_; }
  const std::string& latchCause() const { return latch_cause_; }
  PersistedState persisted() const { return { latched_, latch_cause_, false }; }

private:
  enum class Level
  {
    Full,
    Reduced,
    Stop,
  };
  /// A cause held after it went: it counts while present, for fault_clear_s after it was last
  /// seen and for min_stop_s after it began.
  struct Held
  {
    double first_at = -1e9, last_at = -1e9;  // steady
  };
  struct Faults;
  Faults rawFaults(double now_s) const;
  /// rawFaults with each cause held (Held) after it went.
  Faults faults(double now_s);
  bool update(Held& held, bool present, double now_s) const;
  /// The phase allows a person in the cell: marks the enter requested and SafeMove on; else why not.
  bool allowEnter(std::string* why);
  /// The thresholds in force: the configured ones, raised by the fusion's d_min (S_p).
  double dMin() const;
  double dMax() const;
  /// The fused distance as a bound: +inf (nothing within rho) is rho. NaN without a distance.
  double seenDistance() const;

  SafetyConfig config_;
  std::optional<DistanceInput> distance_;
  std::optional<ScannerInput> scanners_;
  std::optional<CellInput> cell_;
  double distance_at_ = -1e9, scanners_at_ = -1e9, cell_at_ = -1e9;
  Phase phase_ = Phase::Unknown;
  bool communication_ = false, motion_ = false, speed_limit_ = true, enter_requested_ = false;
  bool latched_ = false;
  bool started_ = false;      // the scanners, the cell I/O and the joint states have settled
  double good_since_ = -1.0;  // steady time since which they have all been good (before the start)
  Held camera_held_, scanner_held_, other_held_, intrusion_held_, person_held_, door_held_, estop_held_, spindle_held_;
  std::string latch_cause_;
  double latched_at_ = -1e9;        // steady; a latch restored from before the restart has none
  bool unclean_start_ = false;      // the previous run did not end cleanly: no motion_at_start
  Level level_ = Level::Stop;
  double level_since_ = -1e9;       // steady time the distance rule's level last changed
  bool person_hold_ = false;        // the level is above Full because a valid distance said so
  bool camera_was_faulted_ = false;  // the way up after a camera-side fault starts from a stop
  double clear_since_ = -1.0;       // data time since which the next level up has been clear
  std::optional<double> newest_stamp_;    // the newest accepted distance stamp (data time)
  std::optional<double> data_clock_;      // the newest data clock seen with a distance
  std::string joint_problem_;       // the latest joint state refused, and why
  cell_model::JointStateMerger joints_;
  std::string last_state_;
  std::vector<Event> events_;
};

}  // namespace safety_manager
