// The simulated cell, ROS-free: robot controller emulation, doors, people, depth cameras, laser
// scanners, cell I/O, faults and ground truth, advanced event by event on a simulated clock.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cell_model/cell_model.h"
#include "cell_sim/cell_world.h"
#include "cell_sim/person_timeline.h"
#include "cell_sim/robot_controller.h"
#include "cell_sim/scenario.h"
#include "cell_sim/sensor_models.h"
#include "depth_render/depth_renderer.h"

namespace cell_sim
{

/// One depth camera of config/sensors.yaml.
struct CameraConfig
{
  std::string name;
  std::string role;  ///< inner or outer
  cell_model::PinholeIntrinsics intrinsics;
  double rate_hz = 30.0;
  double min_range_m = 0.5, max_range_m = 4.5;
};

/// One laser scanner of config/sensors.yaml (REP 117 scan parameters).
struct ScannerConfig
{
  std::string name;
  double angle_min = 0.0, angle_max = 0.0, angle_increment = 0.0;
  double rate_hz = 33.3;
  double range_min_m = 0.05, range_max_m = 8.0;
  std::size_t beams() const;
};

struct SensorsConfig
{
  std::vector<CameraConfig> cameras;
  std::vector<ScannerConfig> scanners;
};
/// Reads config/sensors.yaml; throws std::runtime_error naming the file and the key.
SensorsConfig loadSensorsConfig(const std::string& path);

/// Labels of the ground-truth label images.
enum : std::uint16_t
{
  kLabelNothing = 0,
  kLabelCell = 1,         ///< fixtures, walls, doors, parked tools, sensors
  kLabelRobot = 2,        ///< the robot links, the track carriage and the mounted tool
  kLabelFirstPerson = 3,  ///< person i has label kLabelFirstPerson + i
};

struct JointStateSample
{
  double stamp_s = 0.0;            ///< the instant the positions belong to
  std::vector<std::string> names;  ///< robot axes, then the doors
  std::vector<double> positions;
  ControllerState controller;
  std::string tool;
};

struct DepthFrame
{
  std::string camera;
  double stamp_s = 0.0;
  cv::Mat image;              ///< CV_16UC1 mm (0 invalid) or CV_32FC1 m (NaN invalid)
  cv::Mat labels;             ///< CV_16UC1 ground-truth labels of the ideal image (empty when disabled)
  cv::Mat ideal_m;            ///< CV_32FC1 noise-free depth, 0 = nothing (ground truth; empty when disabled)
  Eigen::Isometry3d true_pose = Eigen::Isometry3d::Identity();  ///< optical frame in cell (with drift)
};

struct ScanFrame
{
  std::string scanner;
  double stamp_s = 0.0;
  std::vector<float> ranges;
};

struct CellIOSample
{
  double stamp_s = 0.0;
  std::vector<std::string> door_names;
  std::vector<double> door_positions;
  std::vector<bool> door_closed;
  std::vector<std::string> tool_names;
  std::vector<bool> tool_parked;
  std::string mounted_tool;
  bool spindle_running = false;
  bool emergency_stop_pressed = false;
};

struct PersonTruth
{
  std::string name;
  PersonInstant instant;
  bool inside_cabin = false;
  human_model::Skeleton skeleton{};
  PersonRobotDistance distance;
};

struct GroundTruthSample
{
  double stamp_s = 0.0;
  double min_distance_m = 0.0;  ///< +inf when nobody is present
  std::string closest_person;
  std::vector<PersonTruth> people;
};

/// Everything produced at one event time. A camera frame may be a repeat (freeze fault).
struct StepOutputs
{
  double time_s = 0.0;
  std::vector<JointStateSample> joint_states;  ///< may be several when a delay fault releases them
  /// The controller's state at every joint-state step, also while a joint-state fault holds the
  /// joint states back: it reaches the cell over the safety I/O, not the joint-state link.
  std::optional<JointStateSample> robot_status;
  std::vector<DepthFrame> depth_frames;
  std::vector<ScanFrame> scans;
  std::optional<CellIOSample> cell_io;
  std::optional<GroundTruthSample> distance_truth;  ///< at 100 Hz, with every other controller step
  std::optional<GroundTruthSample> people_truth;    ///< at the camera rate, with skeletons
  bool finished = false;                            ///< the scenario has reached its end
};

/// Where the simulator's time goes (CPU seconds of the calling thread, and call counts).
struct SimulatorProfile
{
  double render_s = 0, noise_s = 0, scan_s = 0, distance_s = 0, scene_s = 0;
  std::size_t renders = 0, scans = 0, distances = 0, scene_updates = 0;
  std::size_t static_renders = 0;  ///< renders of a camera's static cell (its first frame, a door, a drift)
  double moving_pixels = 0;        ///< pixels of the moving parts' regions, summed over the renders
};

/// The robot program as the controller runs it (the session executor's view of the robot).
struct ProgramStatus
{
  enum class State
  {
    Idle,
    Running,       ///< executing (the safety manager may still hold it in a stop)
    Held,          ///< program stop
    Ended,         ///< ran to its end
    Failed,        ///< refused or aborted (message)
    ChangingTool,  ///< a tool change runs
  };
  State state = State::Idle;
  std::uint32_t id = 0;     ///< the command's id
  std::string name;         ///< module/procedure, or "tool change to X"
  std::string process;      ///< "", "AF", "FP", "QA": what the tool does along the path
  std::map<std::string, double> parameters;  ///< the process parameters
  double progress = 0.0;    ///< 0..1 of the path
  std::string message;
};
const char* programStateName(ProgramStatus::State state);

/// How a simulator runs, beyond its scenario: options of the program that runs it, never scenario
/// keys (a scenario file cannot turn the robot's safety off).
struct CellSimulatorOptions
{
  /// The controller's command watchdog is off: the robot follows its program as if a Run at full
  /// scaling were always commanded (speed commands still apply when they come). Only for
  /// component tests, benchmarks and evaluation tools that run without a safety manager.
  bool robot_without_safety = false;
  /// Joint states as a real cell has them: the robot driver's axes at 200 Hz and, as separate
  /// messages, the door PLC's door joints at door_joint_rate_hz (false: one message of both).
  bool split_joint_states = false;
  double door_joint_rate_hz = 10.0;
  /// Render each camera's static cell once (again when a door, a parked tool or the camera's
  /// pose changes) and only the moving parts' region (robot, mounted tool, people) against it;
  /// the noise model then reuses the static pixels. The frames are the same as with a whole
  /// render of every frame (false), up to surfaces at exactly equal depth.
  bool static_background = true;
};

class CellSimulator
{
public:
  /// Builds the world for `scenario` and checks every name it uses against the description and
  /// the sensors. Throws ScenarioError (naming the key) or the cell_model errors. The robot starts
  /// in a protective stop and stops again (a protective stop, with its delay) whenever no speed
  /// command came for `robot.command_timeout_s`; unless `options.robot_without_safety`.
  CellSimulator(const cell_model::CellModel& model, const SensorsConfig& sensors, const Scenario& scenario,
                const CellSimulatorOptions& options = CellSimulatorOptions());
  ~CellSimulator();

  /// Time of the next event, seconds since the scenario start.
  double nextEventTime() const;
  /// Processes every event due at nextEventTime().
  StepOutputs step();
  /// Steps to the end of the scenario (as fast as possible) and returns every step's outputs.
  std::vector<StepOutputs> stepsUntilEnd();
  double time() const { return static_cast<double>(now_ns_) * 1e-9; }
  bool finished() const { return finished_; }

  /// Speed command from the safety manager at the current time; it also feeds the command
  /// watchdog. Throws std::invalid_argument (and changes nothing) when invalidReason(request)
  /// names something.
  void commandSpeed(const SpeedRequest& request);
  /// Reset of a latched emergency stop; false when not accepted (still moving, not latched).
  bool resetEmergencyStop();
  /// The safety link is lost once the watchdog has stopped the robot (and whenever the owner says
  /// so: a new session of the safety manager on the black channel). From then on every Run is
  /// held as a protective stop, also after valid commands come again, until
  /// acknowledgeSafetyLink(): PROFIsafe's operator acknowledgement after a communication fault. A
  /// safety manager that stalls or restarts never moves the robot again by itself.
  void requireAcknowledgement();
  /// The safety manager's reset after the loss; false when none was needed.
  bool acknowledgeSafetyLink();
  bool acknowledgementNeeded() const { return ack_needed_; }
  /// A valid speed command came within robot.command_timeout_s (always true without safety).
  bool safetyLinkOk() const;
  /// Where a motion would start: the robot's axes and tool now, whether it moves or a tool change
  /// runs. Read it under the owner's lock, build with prepare*() outside it, start under it.
  struct MotionStart
  {
    std::vector<double> axes;
    std::string tool;
    bool moving = false;
    bool tool_change_running = false;
    std::uint64_t aborts = 0;  ///< abortProgram() calls so far: a motion built before an abort never starts
  };
  MotionStart motionStart() const;
  /// A program or a tool change built ahead: the inverse kinematics of every waypoint and sample
  /// (tens to hundreds of ms) done without touching the simulation, so that it can run on another
  /// thread while the simulation goes on; startPrepared() then only swaps it in.
  struct PreparedMotion
  {
    std::vector<std::shared_ptr<const RobotProgram>> pieces;  ///< run one after the other
    std::vector<std::optional<std::string>> mount_after;      ///< per piece: the tool mounted at its end ("" = released)
    MotionStart start;
    bool tool_change = false;
    std::string target_tool;
  };
  /// `waypoints` (in the mounted tool's TCP) from where the robot is. Throws ProgramError naming
  /// the waypoint (waypoint 0 is where the robot is) or std::invalid_argument.
  PreparedMotion prepareProgram(const MotionStart& start, std::vector<ProgramWaypoint> waypoints) const;
  /// Put the mounted tool back in its depot slot and fetch `tool` ("" = none) from its slot: the
  /// tool mount meets each slot from above. Throws as prepareProgram, or std::invalid_argument for
  /// an unknown tool.
  PreparedMotion prepareToolChange(const MotionStart& start, const std::string& tool) const;
  /// Starts a prepared motion; false and why when the robot moved or changed tool since its
  /// start was read, moves, or a tool change runs (nothing changed then). Every motion still obeys
  /// the speed commands.
  bool startPrepared(std::uint32_t id, const std::string& name, PreparedMotion motion, const std::string& process,
                     const std::map<std::string, double>& parameters, std::string* why);
  /// Prepare and start in one (single-threaded callers).
  bool loadProgram(std::uint32_t id, const std::string& name, std::vector<ProgramWaypoint> waypoints,
                   const std::string& process, const std::map<std::string, double>& parameters, std::string* why);
  bool changeTool(std::uint32_t id, const std::string& tool, std::string* why);
  /// The program stop (pause) and its release; not a safety function.
  void holdProgram(bool hold);
  /// Stops and drops the program (it ends where the robot stops).
  void abortProgram(std::uint32_t id, const std::string& why);
  const ProgramStatus& programStatus() const { return program_status_; }
  const std::string& mountedTool() const { return mounted_tool_; }
  /// The mounted tool's TCP (the tool mount without a tool) in the cell, now.
  Eigen::Isometry3d tcpInCell() const;
  /// Opens or closes a sliding door; hinged doors move only by hand (returns false).
  bool commandDoor(const std::string& door, bool open);
  /// Whether the cell has a door of that name (sliding or hinged).
  bool hasDoor(const std::string& door) const;
  void setEmergencyStopButton(bool pressed);
  /// Whether depth frames carry the ground-truth label and noise-free images (copies that cost
  /// time at every frame; on by default).
  void setGroundTruthImages(bool enabled) { ground_truth_images_ = enabled; }
  /// A camera whose frames nobody takes is not rendered (its schedule goes on; every camera has a
  /// noise stream of its own, so the others' frames do not change). Unknown names are ignored.
  void setCameraRendered(const std::string& camera, bool rendered);

  const Scenario& scenario() const { return scenario_; }
  const CellSimulatorOptions& options() const { return options_; }
  const SensorsConfig& sensors() const { return sensors_; }
  const RobotController& controller() const { return *controller_; }
  std::vector<std::string> activeFaults() const;
  const SimulatorProfile& profile() const { return profile_; }
  /// The calibrated pose of a camera's optical frame in the cell (what TF says).
  const Eigen::Isometry3d& calibratedCameraPose(const std::string& camera) const;
  /// The niceness of the simulator's render thread (see DepthRenderer::setThreadNice).
  bool setRenderThreadNice(int nice);

private:
  struct CameraRuntime;
  struct Door
  {
    std::string name;
    double position = 0.0, target = 0.0, open_position = 0.0, speed = 0.5;
    bool automatic = true;
  };
  struct PersonRuntime;

  void updateScene();
  void updateProgram();
  void mountTool(const std::string& tool);
  std::vector<ProgramWaypoint> slotVisit(const std::string& tool, double speed_mm_s) const;
  std::shared_ptr<const RobotProgram> buildProgram(const std::vector<double>& start_axes, std::vector<ProgramWaypoint> waypoints,
                                                   const std::string& tool) const;
  cell_model::LinkPoses linkPoses() const;
  JointStateSample jointSample() const;
  GroundTruthSample groundTruth(bool with_skeletons) const;
  DepthFrame renderCamera(CameraRuntime& camera);
  bool faultActive(FaultSpec::Type type, const std::string& target, const FaultSpec** which = nullptr) const;

  cell_model::CellModel model_;
  SensorsConfig sensors_;
  Scenario scenario_;
  CellSimulatorOptions options_;
  std::shared_ptr<const RobotProgram> program_;
  std::unique_ptr<RobotController> controller_;
  std::unique_ptr<CellWorld> world_;
  std::unique_ptr<depth_render::DepthRenderer> renderer_;
  std::vector<std::unique_ptr<CameraRuntime>> cameras_;
  std::vector<ScannerConfig> scanners_;
  std::map<std::string, Eigen::Isometry3d> scanner_poses_;
  std::vector<Door> doors_;
  std::vector<std::unique_ptr<PersonRuntime>> people_;
  std::vector<std::string> robot_links_;
  std::string mounted_tool_;
  std::vector<std::string> tools_;
  bool estop_pressed_ = false;
  FastRandom scan_random_;

  std::int64_t now_ns_ = 0;
  std::int64_t duration_ns_ = 0;
  std::int64_t next_joint_ns_ = 0, next_io_ns_ = 0, next_people_ns_ = 0, next_distance_ns_ = 0, next_door_joint_ns_ = 0;
  std::vector<std::int64_t> next_scan_ns_;
  std::int64_t last_command_ns_ = -1;
  bool watchdog_stopped_ = false;
  bool ack_needed_ = false;
  std::deque<JointStateSample> delayed_joint_states_;
  std::deque<std::int64_t> delayed_release_;  ///< when each delayed sample is published
  cell_model::LinkPoses poses_;               ///< every link at now_ns_
  double scene_time_ = 0.0;                   ///< the time updateScene() last ran for
  std::vector<PersonInstant> instants_;  ///< people at now_ns_
  std::vector<std::vector<human_model::PlacedPart>> placed_;  ///< their parts at now_ns_
  bool finished_ = false;
  bool ground_truth_images_ = true;
  mutable SimulatorProfile profile_;
  /// Every collision shape of the description, uploaded to the renderer once.
  struct RenderShape
  {
    std::string link;
    depth_render::MeshId mesh = 0;
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< in its link
    std::uint16_t label = kLabelCell;
    Eigen::AlignedBox3f bounds;  ///< of the mesh, in its own frame
  };
  std::vector<RenderShape> render_shapes_;
  std::size_t next_door_action_ = 0;
  ProgramStatus program_status_;
  /// The pieces of a tool change still to run, and what to mount at the end of the current one.
  std::deque<std::pair<std::shared_ptr<const RobotProgram>, std::optional<std::string>>> tool_change_;
  std::optional<std::string> mount_after_current_;
  std::uint64_t aborts_ = 0;  // abortProgram() calls
  bool held_ = false;         // holdProgram(true) in force: a motion started meanwhile starts held
};

}  // namespace cell_sim
