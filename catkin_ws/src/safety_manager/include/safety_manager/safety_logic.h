// The safety manager's rules (paper sections 2, 3.1, 4, 6.3: the Safety PLC and SafeMove), as a
// ROS-free state machine. Inputs come in with the steady time they arrived at; evaluate() gives
// the speed command to send and the safety state with the rule and the inputs behind it. The
// stricter of two disagreeing inputs always wins; anything missing, late or at fault leads to a
// stop, never to "clear".
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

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

/// Contactless commands (the gestures of section 7.1). The numbers are cell_msgs/SafetyCommand's.
enum class Command
{
  ActivateCommunication = 0,
  DeactivateCommunication = 1,
  StartMotion = 2,
  StopMotion = 3,
  SpeedLimitOn = 4,
  SpeedLimitOff = 5,
  RequestEnter = 6,
};
constexpr std::size_t kCommands = 7;
/// For people: "activate communication", ... ("unknown" out of range).
const char* commandName(Command command);
/// For configuration files: "activate_communication", ... ("unknown" out of range).
const char* commandKey(Command command);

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
  InputWatch distance{ 0.1 };       ///< depth_safety/distance (the fused distance)
  InputWatch scanners{ 0.1 };       ///< scanner_zones/state
  InputWatch cell_io{ 0.2 };        ///< cell/io
  InputWatch joint_states{ 0.05 };  ///< joint_states
  void validate() const;            ///< throws std::invalid_argument naming the field
};

struct DistanceInput
{
  double stamp_s = 0.0;         ///< data time of the distance (the resume dwell counts in it)
  bool valid = false;           ///< a working camera gave a fresh distance
  double distance_m = 0.0;      ///< d_near (+inf: nothing within rho)
  double alpha = 0.0;           ///< eq. 10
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

/// Not thread-safe. Times are steady seconds.
class SafetyLogic
{
public:
  explicit SafetyLogic(const SafetyConfig& config);

  void onDistance(const DistanceInput& input, double now_s);
  void onScanners(const ScannerInput& input, double now_s);
  void onCell(const CellInput& input, double now_s);
  void onJointStates(double now_s);
  void setPhase(Phase phase, double now_s);

  /// A command; false (and why) when it does not count: communication not active, a safety stop
  /// in force, or its conditions not met. Activate/deactivate count always.
  bool onCommand(Command command, double now_s, std::string* why = nullptr);
  /// Accepted only with the cell clear (the scanners trusted and nobody inside) and every fault
  /// gone; restores the permission to move, never motion itself (a start is needed after it).
  bool requestReset(double now_s, std::string* why = nullptr);

  /// The speed command and the state now. Records an event when the state changes.
  Decision evaluate(double now_s);
  /// Events since the last call, oldest first.
  std::vector<Event> takeEvents();

  bool communicationActive() const { return communication_; }
  bool speedLimitRequested() const { return speed_limit_; }
  Phase phase() const { return phase_; }
  bool enterRequested() const { return enter_requested_; }

private:
  enum class Level
  {
    Full,
    Reduced,
    Stop,
  };
  struct Faults;
  Faults rawFaults(double now_s) const;
  /// rawFaults with each channel's fault held for fault_clear_s after it went.
  Faults faults(double now_s);

  SafetyConfig config_;
  std::optional<DistanceInput> distance_;
  std::optional<ScannerInput> scanners_;
  std::optional<CellInput> cell_;
  double distance_at_ = -1e9, scanners_at_ = -1e9, cell_at_ = -1e9, joints_at_ = -1e9;
  Phase phase_ = Phase::Unknown;
  bool communication_ = false, motion_ = false, speed_limit_ = true, enter_requested_ = false;
  bool latched_ = false;
  bool started_ = false;      // the scanners, the cell I/O and the joint states have settled
  double good_since_ = -1.0;  // steady time since which they have all been good (before the start)
  double camera_fault_at_ = -1e9, scanner_fault_at_ = -1e9;  // last seen (steady)
  std::string latch_cause_;
  Level level_ = Level::Stop;
  double clear_since_ = -1.0;  // data time since which the next level up has been clear
  double distance_data_s_ = 0.0;  // the newest distance stamp
  std::string last_state_;
  std::vector<Event> events_;
};

}  // namespace safety_manager
