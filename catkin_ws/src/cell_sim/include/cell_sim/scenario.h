// Scenario files: the initial cell state, the robot program, people with timed actions, door
// actions and timed faults. Every key is documented in README.md ("Scenario files"); an unknown
// key or a bad value stops loading with a message naming it.
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cell_sim/robot_controller.h"
#include "cell_sim/sensor_models.h"
#include "human_model/person.h"

namespace cell_sim
{

class ScenarioError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

constexpr double kForever = std::numeric_limits<double>::infinity();

struct PersonAction
{
  enum class Type
  {
    Walk,        ///< through `waypoints` at `speed_mps`
    Stand,       ///< stop (optionally turning to `heading_rad`)
    Reach,       ///< a hand towards `target` for `duration_s`
    RaiseHands,  ///< raise `raise_left`/`raise_right` with the given hand states for `duration_s`
    Sit,         ///< sit at `seat_height_m` for `duration_s`
    Leave,       ///< disappear from the world
    Appear,      ///< (re)appear at `xy` facing `heading_rad`
  };
  Type type = Type::Stand;
  double at_s = 0.0;
  std::vector<Eigen::Vector2d> waypoints;
  double speed_mps = 1.2;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  bool left = false, right = false;  ///< which hands (reach, raise_hands)
  human_model::HandState left_state = human_model::HandState::Open;
  human_model::HandState right_state = human_model::HandState::Open;
  double duration_s = kForever;
  double seat_height_m = 0.45;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  std::optional<double> heading_rad;
};

struct PersonSpec
{
  std::string name;
  human_model::Sex sex = human_model::Sex::Male;
  double percentile = 50.0;
  std::optional<double> stature_m;  ///< overrides sex/percentile
  std::uint32_t body_seed = 0;      ///< segment variation
  Eigen::Vector2d start_xy = Eigen::Vector2d::Zero();
  double start_heading_rad = 0.0;
  bool present = true;
  /// The actions' times count from the moment this door is fully open ("" = from the scenario's
  /// start): a person who walks in when the cell opens for them (the session's intervention).
  /// Until then they stand at the start.
  std::string start_when_open;
  std::vector<PersonAction> actions;  ///< sorted by time
};

struct DoorAction
{
  double at_s = 0.0;
  std::string door;
  bool open = true;
};

struct FaultSpec
{
  enum class Type
  {
    CameraFreeze,      ///< the same image repeated (rate_hz == 0) or the frame rate dropped to rate_hz
    CameraSilent,      ///< no images, no camera_info
    CameraBlinded,     ///< `fraction` of the pixels invalid
    CameraDrift,       ///< the camera really sits at its calibrated pose moved by (xyz, rpy)
    JointStatesDelay,  ///< joint states published `delay_s` late (stamped with their true time)
    JointStatesStop,   ///< no joint states (target "robot" or "doors": that publisher's, when split)
    ScannerSilent,     ///< no scans
  };
  Type type = Type::CameraSilent;
  double at_s = 0.0;
  double duration_s = kForever;
  std::string target;  ///< camera or scanner name; for joint states "" (all), "robot" or "doors"
  double rate_hz = 0.0;
  double fraction = 0.0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  double delay_s = 0.0;

  bool activeAt(double t) const { return t >= at_s && t < at_s + duration_s; }
  std::string describe() const;
};

struct RobotSpec
{
  std::string tool;  ///< tool on the flange at the start ("" = none)
  bool loop = true;
  std::vector<ProgramWaypoint> program;
  ControllerTiming timing;
  /// The robot runs only while speed commands keep coming at most this far apart (simulated
  /// time); it starts in a protective stop. Running without commands is no scenario's choice
  /// (CellSimulatorOptions::robot_without_safety).
  double command_timeout_s = 0.5;
};

struct SensorSpec
{
  bool depth_float = false;                 ///< 32FC1 metres instead of 16UC1 millimetres
  std::vector<std::string> cameras;         ///< enabled cameras (default: all of config/sensors.yaml)
  std::vector<std::string> scanners;        ///< enabled scanners (default: all)
  DepthNoiseConfig depth_noise;
  ScanNoiseConfig scan_noise;
};

/// The part on the working table (the polishing process's world): which part of the process
/// configuration's thresholds.yaml, and where its frame lies (origin at a corner of the surface
/// to finish, z on the surface; x, y along its sides, turned by yaw about z).
struct PartPlacementSpec
{
  std::string name;  ///< "" = no part
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  std::uint64_t seed = 1;  ///< of its surface's starting state
};

struct Scenario
{
  std::string name;
  std::string description;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  RobotSpec robot;
  std::map<std::string, double> doors;  ///< initial positions (0 = closed; "open" = the joint's upper limit)
  std::vector<std::string> open_doors;  ///< doors given as "open" (resolved by the simulator)
  bool emergency_stop_pressed = false;
  bool spindle_running = false;  ///< the spindle motion sensor (only with the spindle mounted)
  std::vector<PersonSpec> people;
  std::vector<DoorAction> door_actions;
  std::vector<FaultSpec> faults;
  SensorSpec sensors;
  PartPlacementSpec part;
};

/// Parses a scenario file; `origin` names it in error messages. Throws ScenarioError.
Scenario parseScenario(const std::string& yaml_text, const std::string& origin);
Scenario loadScenario(const std::string& path);
/// A fault file (config/faults/): `faults:` with a list in the scenario's fault syntax, and an
/// optional `description:`. Its faults are added to a scenario's at run time (the simulator's
/// ~fault_file), so that one scenario can be run with any fault. Throws ScenarioError.
std::vector<FaultSpec> parseFaults(const std::string& yaml_text, const std::string& origin);
std::vector<FaultSpec> loadFaults(const std::string& path);

}  // namespace cell_sim
