#include "cell_sim/cell_simulator.h"

#include "cell_model/yaml_fields.h"

#include <yaml-cpp/yaml.h>

#include "cell_model/conversions.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

namespace cell_sim
{
namespace
{

constexpr std::int64_t kSecond = 1000000000;

// CPU time of the calling thread: the simulator's parts are measured where they run.
// The renderer works on its own thread, so its share is measured in wall time around the call.
double wallThreadSafeNow()
{
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double threadCpuSeconds()
{
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
constexpr std::int64_t kJointPeriod = kSecond / 200;  // joint states and controller, 200 Hz
constexpr std::int64_t kIoPeriod = kSecond / 20;      // cell I/O, 20 Hz
constexpr std::int64_t kPeoplePeriod = kSecond / 30;  // skeleton ground truth, 30 Hz
// True human-robot distance, 100 Hz: every other joint state (the robot moves at most a few mm
// in between, and this is the costliest ground truth).
constexpr std::int64_t kDistanceTruthRateHz = 100;

std::int64_t toNs(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

std::size_t ScannerConfig::beams() const
{
  return static_cast<std::size_t>(std::llround((angle_max - angle_min) / angle_increment)) + 1;
}

SensorsConfig loadSensorsConfig(const std::string& path)
{
  SensorsConfig out;
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    throw std::runtime_error(path + ": " + e.what());
  }
  auto number = [&](const YAML::Node& n, const std::string& where, const char* key, double min, double max) {
    if (!n[key])
      throw std::runtime_error(path + ": " + where + "." + key + " is missing");
    const double v = n[key].as<double>();
    if (!(v >= min && v <= max))
      throw std::runtime_error(path + ": " + where + "." + key + " is out of range");
    return v;
  };
  // Strict: a misspelt key refuses, naming it (the URDF generator reads the poses, xyz and rpy).
  auto allowOnly = [&](const YAML::Node& n, const std::string& where, std::initializer_list<const char*> keys) {
    try
    {
      cell_model::yamlAllowOnly(n, where, keys);
    }
    catch (const std::invalid_argument& e)
    {
      throw std::runtime_error(path + ": " + e.what());
    }
  };
  allowOnly(root, "", { "cameras", "scanners" });
  for (const auto& entry : root["cameras"])
  {
    CameraConfig c;
    c.name = entry.first.as<std::string>();
    const YAML::Node n = entry.second;
    const std::string where = "cameras." + c.name;
    allowOnly(n, where, { "role", "width", "height", "fx", "fy", "cx", "cy", "rate_hz", "min_range_m", "max_range_m", "xyz", "rpy" });
    c.role = n["role"] ? n["role"].as<std::string>() : "inner";
    c.intrinsics.width = static_cast<int>(number(n, where, "width", 1, 8192));
    c.intrinsics.height = static_cast<int>(number(n, where, "height", 1, 8192));
    c.intrinsics.fx = number(n, where, "fx", 1, 1e5);
    c.intrinsics.fy = number(n, where, "fy", 1, 1e5);
    c.intrinsics.cx = number(n, where, "cx", -1e4, 1e4);
    c.intrinsics.cy = number(n, where, "cy", -1e4, 1e4);
    c.rate_hz = number(n, where, "rate_hz", 0.1, 1000);
    c.min_range_m = number(n, where, "min_range_m", 0, 100);
    c.max_range_m = number(n, where, "max_range_m", c.min_range_m, 100);
    out.cameras.push_back(c);
  }
  for (const auto& entry : root["scanners"])
  {
    ScannerConfig s;
    s.name = entry.first.as<std::string>();
    const YAML::Node n = entry.second;
    const std::string where = "scanners." + s.name;
    allowOnly(n, where, { "angle_min_rad", "angle_max_rad", "angle_increment_rad", "rate_hz", "range_min_m", "range_max_m", "xyz", "rpy" });
    s.angle_min = number(n, where, "angle_min_rad", -M_PI, M_PI);
    s.angle_max = number(n, where, "angle_max_rad", s.angle_min, M_PI);
    s.angle_increment = number(n, where, "angle_increment_rad", 1e-5, 1.0);
    s.rate_hz = number(n, where, "rate_hz", 0.1, 1000);
    s.range_min_m = number(n, where, "range_min_m", 0, 100);
    s.range_max_m = number(n, where, "range_max_m", s.range_min_m, 100);
    out.scanners.push_back(s);
  }
  if (out.cameras.empty() || out.scanners.empty())
    throw std::runtime_error(path + ": needs 'cameras' and 'scanners'");
  return out;
}

struct CellSimulator::CameraRuntime
{
  CameraConfig config;
  Eigen::Isometry3d calibrated_pose = Eigen::Isometry3d::Identity();
  std::unique_ptr<DepthNoiseModel> noise;
  std::int64_t offset_ns = 0;
  std::int64_t frame_index = 0;
  std::int64_t next_ns = 0;
  std::int64_t last_emit_ns = -1;
  bool rendered = true;  // false: nobody takes its frames
  std::optional<DepthFrame> last_frame;
  depth_render::RenderOutput render;
  cv::Mat noisy;
  /// The static cell as this camera sees it, and what it was rendered from.
  struct StaticLayer
  {
    bool valid = false;
    depth_render::RenderOutput image;
    Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();
    std::vector<std::size_t> shapes;          ///< render_shapes_ indices
    std::vector<Eigen::Matrix4d> shape_poses;  ///< their poses in the cell
  } static_layer;
  depth_render::RenderOutput moving;  ///< the moving parts' region

  void scheduleNext()
  {
    ++frame_index;
    next_ns = offset_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(frame_index) * 1e9 / config.rate_hz));
  }
};

struct CellSimulator::PersonRuntime
{
  PersonSpec spec;
  std::unique_ptr<human_model::Person> person;
  std::unique_ptr<PersonTimeline> timeline;
  std::size_t world_index = 0;
  std::vector<depth_render::MeshId> meshes;  ///< per shape
  std::vector<Eigen::AlignedBox3f> bounds;   ///< per shape, in its own frame
  std::optional<double> start_s;  ///< when the actions' clock started (start_when_open)
};

CellSimulator::CellSimulator(const cell_model::CellModel& model, const SensorsConfig& sensors, const Scenario& scenario,
                             const CellSimulatorOptions& options)
  : model_(model), sensors_(sensors), scenario_(scenario), options_(options), scan_random_(scenario.seed * 7919 + 17)
{
  const std::string origin = "scenario '" + scenario_.name + "'";
  auto fail = [&](const std::string& what) { throw ScenarioError(origin + ": " + what); };
  if (!(options_.door_joint_rate_hz > 0.0 && options_.door_joint_rate_hz <= 1000.0))
    fail("the door PLC's joint-state rate must be in (0, 1000] Hz");
  for (const auto& f : scenario_.faults)
    if (f.type == FaultSpec::Type::JointStatesStop && !f.target.empty() && !options_.split_joint_states)
      fail("faults: a joint_states_stop of the '" + f.target + "' publisher needs the joint states split (the simulator's ~split_joint_states)");

  // Tools, the robot and its program.
  for (const std::string tool : { "spindle", "fluidjet_lance", "qa_head" })
    if (model_.hasLink(tool))
      tools_.push_back(tool);
  mounted_tool_ = scenario_.robot.tool;
  if (!mounted_tool_.empty() && std::find(tools_.begin(), tools_.end(), mounted_tool_) == tools_.end())
    fail("robot.tool: the description has no tool '" + mounted_tool_ + "'");
  robot_links_ = model_.subtreeLinks("track_carriage");
  const cell_model::LinkPoses rest = model_.linkPoses({}, true);
  Eigen::Isometry3d mount_T_tcp = Eigen::Isometry3d::Identity();
  if (!mounted_tool_.empty())
    mount_T_tcp = cell_model::relativePose(rest, mounted_tool_, mounted_tool_ + "_tcp");
  try
  {
    program_ = std::make_shared<RobotProgram>(model_, "tool_mount", mount_T_tcp, scenario_.robot.program, scenario_.robot.loop);
  }
  catch (const ProgramError& e)
  {
    fail(std::string("robot.program: ") + e.what());
  }
  // A controller that waits for the safety manager starts in a protective stop: no command yet
  // is no permission to move.
  const SpeedRequest initial = options_.robot_without_safety ? SpeedRequest{}
                                                             : SpeedRequest{ SpeedRequest::Mode::ProtectiveStop, 1.0, 0.0 };
  controller_ = std::make_unique<RobotController>(program_, scenario_.robot.timing, initial);
  program_status_.state = ProgramStatus::State::Running;
  program_status_.name = "scenario program";

  // Doors.
  for (const auto& joint : model_.movableJointNames())
  {
    if (joint.find("door") == std::string::npos)
      continue;
    Door door;
    door.name = joint.substr(0, joint.size() - std::string("_joint").size());
    door.open_position = model_.joint(joint).upper;
    door.automatic = door.name.rfind("sliding", 0) == 0;
    door.speed = door.automatic ? 0.5 : 1.0;
    doors_.push_back(door);
  }
  auto findDoor = [&](const std::string& name) -> Door* {
    for (auto& d : doors_)
      if (d.name == name)
        return &d;
    return nullptr;
  };
  for (const auto& [name, position] : scenario_.doors)
  {
    Door* d = findDoor(name);
    if (!d)
      fail("cell.doors." + name + ": no such door");
    d->position = d->target = std::min(position, d->open_position);
  }
  for (const auto& name : scenario_.open_doors)
  {
    Door* d = findDoor(name);
    if (!d)
      fail("cell.doors." + name + ": no such door");
    d->position = d->target = d->open_position;
  }
  std::stable_sort(scenario_.door_actions.begin(), scenario_.door_actions.end(),
                   [](const DoorAction& a, const DoorAction& b) { return a.at_s < b.at_s; });
  for (const auto& action : scenario_.door_actions)
    if (!findDoor(action.door))
      fail("door_actions: no such door '" + action.door + "'");
  estop_pressed_ = scenario_.emergency_stop_pressed;

  // World and renderer.
  world_ = std::make_unique<CellWorld>(model_, robot_links_);
  world_->setMountedTool(mounted_tool_);
  int max_w = 1, max_h = 1;
  for (const auto& c : sensors_.cameras)
  {
    max_w = std::max(max_w, c.intrinsics.width);
    max_h = std::max(max_h, c.intrinsics.height);
  }
  depth_render::DepthRenderer::Options render_options;
  render_options.max_width = max_w;
  render_options.max_height = max_h;
  render_options.llvmpipe_threads = 0;  // render on the renderer's own thread: the simulator stays within one core
  renderer_ = std::make_unique<depth_render::DepthRenderer>(render_options);
  for (const auto& shape : model_.loadShapes(cell_model::GeometrySet::Collision))
  {
    const bool robot = std::find(robot_links_.begin(), robot_links_.end(), shape.link) != robot_links_.end() ||
                       shape.link == mounted_tool_;
    render_shapes_.push_back(
        { shape.link, renderer_->addMesh(shape.mesh), shape.origin, robot ? kLabelRobot : kLabelCell, shape.mesh.bounds() });
  }

  // Cameras.
  const std::vector<std::string> wanted_cameras = scenario_.sensors.cameras;
  std::size_t index = 0;
  for (const auto& c : sensors_.cameras)
  {
    if (!wanted_cameras.empty() && std::find(wanted_cameras.begin(), wanted_cameras.end(), c.name) == wanted_cameras.end())
      continue;
    auto runtime = std::make_unique<CameraRuntime>();
    runtime->config = c;
    const std::string frame = c.name + "_depth_optical_frame";
    if (!model_.hasLink(frame))
      fail("camera '" + c.name + "' has no frame '" + frame + "' in the description");
    runtime->calibrated_pose = rest.at(frame);
    DepthNoiseConfig noise = scenario_.sensors.depth_noise;
    noise.min_range_m = std::max(noise.min_range_m, c.min_range_m);
    noise.max_range_m = std::min(noise.max_range_m, c.max_range_m);
    runtime->noise = std::make_unique<DepthNoiseModel>(noise, c.intrinsics, scenario_.seed * 1000003 + index);
    // Cameras are not synchronised: spread their frames over the period.
    runtime->offset_ns = static_cast<std::int64_t>(index) * toNs(1.0 / c.rate_hz) / 4 + 1000000;
    runtime->next_ns = runtime->offset_ns;
    cameras_.push_back(std::move(runtime));
    ++index;
  }
  for (const auto& name : wanted_cameras)
    if (std::none_of(cameras_.begin(), cameras_.end(), [&](const auto& c) { return c->config.name == name; }))
      fail("sensors.cameras: no camera '" + name + "' in config/sensors.yaml");

  // Scanners.
  index = 0;
  for (const auto& s : sensors_.scanners)
  {
    const auto& wanted = scenario_.sensors.scanners;
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), s.name) == wanted.end())
      continue;
    if (!model_.hasLink(s.name + "_link"))
      fail("scanner '" + s.name + "' has no frame '" + s.name + "_link' in the description");
    scanner_poses_[s.name] = rest.at(s.name + "_link");
    ScannerConfig config = s;
    config.range_min_m = scenario_.sensors.scan_noise.range_min_m;
    config.range_max_m = std::min(s.range_max_m, scenario_.sensors.scan_noise.range_max_m);
    scanners_.push_back(config);
    next_scan_ns_.push_back(static_cast<std::int64_t>(index) * 11000000 + 2000000);
    ++index;
  }
  for (const auto& name : scenario_.sensors.scanners)
    if (!scanner_poses_.count(name))
      fail("sensors.scanners: no scanner '" + name + "' in config/sensors.yaml");

  // Fault targets.
  for (const auto& fault : scenario_.faults)
  {
    const bool camera = fault.type == FaultSpec::Type::CameraFreeze || fault.type == FaultSpec::Type::CameraSilent ||
                        fault.type == FaultSpec::Type::CameraBlinded || fault.type == FaultSpec::Type::CameraDrift;
    if (camera && std::none_of(sensors_.cameras.begin(), sensors_.cameras.end(), [&](const auto& c) { return c.name == fault.target; }))
      fail("faults: no camera '" + fault.target + "'");
    if (fault.type == FaultSpec::Type::ScannerSilent && !scanner_poses_.count(fault.target))
      fail("faults: no scanner '" + fault.target + "'");
  }

  // People.
  for (std::size_t i = 0; i < scenario_.people.size(); ++i)
  {
    const PersonSpec& spec = scenario_.people[i];
    auto p = std::make_unique<PersonRuntime>();
    p->spec = spec;
    const human_model::Anthropometry body = spec.stature_m ? human_model::Anthropometry::fromStature(*spec.stature_m)
                                                           : human_model::Anthropometry::fromPercentile(spec.sex, spec.percentile, spec.body_seed);
    if (!spec.start_when_open.empty() && !hasDoor(spec.start_when_open))
      fail("people." + spec.name + ".start_when_open: no such door '" + spec.start_when_open + "'");
    if (spec.start_when_open.empty())
      p->start_s = 0.0;
    p->person = std::make_unique<human_model::Person>(body);
    p->timeline = std::make_unique<PersonTimeline>(spec, *p->person);
    p->world_index = world_->addPerson(spec.name, p->person->shapes());
    for (const auto& shape : p->person->shapes())
    {
      p->meshes.push_back(renderer_->addMesh(shape.mesh));
      p->bounds.push_back(shape.mesh.bounds());
    }
    people_.push_back(std::move(p));
  }
  instants_.resize(people_.size());
  placed_.resize(people_.size());

  duration_ns_ = toNs(scenario_.duration_s);
  updateScene();
}

CellSimulator::~CellSimulator() = default;

double CellSimulator::nextEventTime() const
{
  std::int64_t next = std::min({ next_joint_ns_, next_io_ns_, next_people_ns_, duration_ns_ });
  for (const auto& c : cameras_)
    next = std::min(next, c->next_ns);
  for (auto s : next_scan_ns_)
    next = std::min(next, s);
  return static_cast<double>(next) * 1e-9;
}

bool CellSimulator::faultActive(FaultSpec::Type type, const std::string& target, const FaultSpec** which) const
{
  const double t = time();
  for (const auto& f : scenario_.faults)
    if (f.type == type && f.target == target && f.activeAt(t))
    {
      if (which)
        *which = &f;
      return true;
    }
  return false;
}

std::vector<std::string> CellSimulator::activeFaults() const
{
  std::vector<std::string> out;
  for (const auto& f : scenario_.faults)
    if (f.activeAt(time()))
      out.push_back(f.describe());
  return out;
}

const Eigen::Isometry3d& CellSimulator::calibratedCameraPose(const std::string& camera) const
{
  for (const auto& c : cameras_)
    if (c->config.name == camera)
      return c->calibrated_pose;
  throw std::out_of_range("no camera '" + camera + "'");
}

void CellSimulator::commandSpeed(const SpeedRequest& request)
{
  SpeedRequest r = request;
  if (ack_needed_ && r.mode == SpeedRequest::Mode::Run && invalidReason(r).empty())
    r = SpeedRequest{ SpeedRequest::Mode::ProtectiveStop, 1.0, 0.0 };  // stops only, until acknowledged
  controller_->command(r, time());  // throws on an invalid request: then it feeds no watchdog
  last_command_ns_ = now_ns_;
  watchdog_stopped_ = false;
}

bool CellSimulator::resetEmergencyStop() { return controller_->reset(time()); }

void CellSimulator::requireAcknowledgement()
{
  if (options_.robot_without_safety)
    return;
  ack_needed_ = true;
  controller_->command({ SpeedRequest::Mode::ProtectiveStop, 1.0, 0.0 }, time());
}

bool CellSimulator::acknowledgeSafetyLink()
{
  const bool was = ack_needed_;
  ack_needed_ = false;
  return was;
}

bool CellSimulator::safetyLinkOk() const
{
  return options_.robot_without_safety ||
         (last_command_ns_ >= 0 && now_ns_ - last_command_ns_ <= toNs(scenario_.robot.command_timeout_s));
}

bool CellSimulator::commandDoor(const std::string& door, bool open)
{
  for (auto& d : doors_)
    if (d.name == door)
    {
      if (!d.automatic)
        return false;
      d.target = open ? d.open_position : 0.0;
      return true;
    }
  return false;
}

bool CellSimulator::hasDoor(const std::string& door) const
{
  return std::any_of(doors_.begin(), doors_.end(), [&](const Door& d) { return d.name == door; });
}

void CellSimulator::setEmergencyStopButton(bool pressed) { estop_pressed_ = pressed; }

void CellSimulator::setCameraRendered(const std::string& camera, bool rendered)
{
  for (auto& c : cameras_)
    if (c->config.name == camera)
      c->rendered = rendered;
}

bool CellSimulator::setRenderThreadNice(int nice) { return renderer_->setThreadNice(nice); }

const char* programStateName(ProgramStatus::State state)
{
  switch (state)
  {
    case ProgramStatus::State::Idle:
      return "idle";
    case ProgramStatus::State::Running:
      return "running";
    case ProgramStatus::State::Held:
      return "held";
    case ProgramStatus::State::Ended:
      return "ended";
    case ProgramStatus::State::Failed:
      return "failed";
    case ProgramStatus::State::ChangingTool:
      return "changing tool";
  }
  return "?";
}

Eigen::Isometry3d CellSimulator::tcpInCell() const
{
  const cell_model::LinkPoses poses = linkPoses();
  return poses.at(mounted_tool_.empty() ? std::string("tool_mount") : mounted_tool_ + "_tcp");
}

CellSimulator::MotionStart CellSimulator::motionStart() const
{
  MotionStart m;
  m.axes = controller_->state().path.axes;
  m.tool = mounted_tool_;
  m.moving = controller_->state().tcp_speed_mm_s > 0.0;
  m.tool_change_running = program_status_.state == ProgramStatus::State::ChangingTool;
  m.aborts = aborts_;
  return m;
}

std::shared_ptr<const RobotProgram> CellSimulator::buildProgram(const std::vector<double>& start_axes,
                                                                std::vector<ProgramWaypoint> waypoints, const std::string& tool) const
{
  if (waypoints.empty())
    throw ProgramError("no waypoints");
  Eigen::Isometry3d mount_T_tcp = Eigen::Isometry3d::Identity();
  if (!tool.empty())
    mount_T_tcp = cell_model::relativePose(model_.linkPoses({}, true), tool, tool + "_tcp");
  // The program starts where the robot is (waypoint 0).
  ProgramWaypoint here;
  here.motion = ProgramWaypoint::Motion::Joint;
  here.axes = start_axes;
  waypoints.insert(waypoints.begin(), here);
  try
  {
    return std::make_shared<RobotProgram>(model_, "tool_mount", mount_T_tcp, std::move(waypoints), false);
  }
  catch (const ProgramError& e)
  {
    throw ProgramError(std::string(e.what()) + " (waypoint 0 is where the robot is)");
  }
}

CellSimulator::PreparedMotion CellSimulator::prepareProgram(const MotionStart& start, std::vector<ProgramWaypoint> waypoints) const
{
  PreparedMotion m;
  m.start = start;
  m.pieces.push_back(buildProgram(start.axes, std::move(waypoints), start.tool));
  m.mount_after.push_back(std::nullopt);
  return m;
}

std::vector<ProgramWaypoint> CellSimulator::slotVisit(const std::string& tool, double speed_mm_s) const
{
  // The tool mount meets the slot's frame (mount face up, the tool hanging down) from 0.10 m
  // above (at 100 mm/s, the quick changer's approach), with the carriage at the track's depot end.
  const cell_model::LinkPoses rest = model_.linkPoses({}, true);
  const Eigen::Isometry3d slot = rest.at("depot_slot_" + tool);
  const double track_m = model_.joint("track_joint").lower + 0.1;
  ProgramWaypoint above;
  above.motion = ProgramWaypoint::Motion::Joint;
  above.tcp_in_cell = slot;
  above.tcp_in_cell.translation().z() += 0.10;
  above.track_m = track_m;
  above.tcp_speed_mm_s = speed_mm_s;
  ProgramWaypoint at = above;
  at.motion = ProgramWaypoint::Motion::Linear;
  at.tcp_in_cell = slot;
  at.tcp_speed_mm_s = 100.0;
  return { above, at };
}

CellSimulator::PreparedMotion CellSimulator::prepareToolChange(const MotionStart& start, const std::string& tool) const
{
  if (!tool.empty() && std::find(tools_.begin(), tools_.end(), tool) == tools_.end())
    throw std::invalid_argument("no such tool '" + tool + "' in the depot");
  PreparedMotion m;
  m.start = start;
  m.tool_change = true;
  m.target_tool = tool;
  const double fast = 1000.0;  // mm/s between the slots (the safety manager caps it: 250 mm/s while the speed limitation is on)
  std::vector<double> axes = start.axes;
  // Each piece starts where the previous one ends; the mount frame is the "TCP" throughout.
  auto add = [&](std::vector<ProgramWaypoint> waypoints, std::optional<std::string> mount_after) {
    m.pieces.push_back(buildProgram(axes, std::move(waypoints), ""));
    m.mount_after.push_back(std::move(mount_after));
    axes = m.pieces.back()->waypointAxes().back();
  };
  auto up = [&](const std::string& t) {
    ProgramWaypoint w = slotVisit(t, fast).front();
    w.motion = ProgramWaypoint::Motion::Linear;
    w.tcp_speed_mm_s = 100.0;
    return std::vector<ProgramWaypoint>{ w };
  };
  if (!start.tool.empty() && start.tool != tool)
  {
    add(slotVisit(start.tool, fast), std::string());  // down into its slot, released there
    add(up(start.tool), std::nullopt);
  }
  if (!tool.empty() && start.tool != tool)
  {
    add(slotVisit(tool, fast), tool);  // down onto it, mounted there
    add(up(tool), std::nullopt);
  }
  return m;
}

bool CellSimulator::startPrepared(std::uint32_t id, const std::string& name, PreparedMotion motion, const std::string& process,
                                  const std::map<std::string, double>& parameters, std::string* why)
{
  std::string reason;
  const MotionStart now = motionStart();
  if (now.aborts != motion.start.aborts)
    reason = "aborted while it was being built";  // the stop came after the command: it never starts
  else if (now.tool_change_running)
    reason = "a tool change runs";
  else if (now.moving)
    reason = "the robot is moving";
  else if (now.tool != motion.start.tool || now.axes != motion.start.axes)
    reason = "the robot moved since the program was built";
  else if (process != "" && process != "AF" && process != "FP" && process != "QA")
    reason = "unknown process '" + process + "' (AF, FP, QA or none)";
  if (reason.empty() && !motion.pieces.empty() && !controller_->loadProgram(motion.pieces.front()))
    reason = "the robot is moving";
  if (!reason.empty())
  {
    if (why)
      *why = reason;
    return false;  // a refused start leaves the running program and its status as they are
  }
  program_status_ = ProgramStatus();
  program_status_.id = id;
  program_status_.name = name;
  if (motion.pieces.empty())  // a tool change to the tool already on the flange
  {
    program_status_.state = ProgramStatus::State::Ended;
    program_status_.progress = 1.0;
    program_status_.message = motion.target_tool.empty() ? "no tool mounted" : motion.target_tool + " already mounted";
    return true;
  }
  program_ = motion.pieces.front();
  tool_change_.clear();
  for (std::size_t i = 1; i < motion.pieces.size(); ++i)
    tool_change_.emplace_back(motion.pieces[i], motion.mount_after[i]);
  mount_after_current_ = motion.mount_after.front();
  program_status_.state = motion.tool_change ? ProgramStatus::State::ChangingTool : ProgramStatus::State::Running;
  program_status_.process = motion.tool_change ? "" : process;
  program_status_.parameters = parameters;
  if (held_)
    holdProgram(true);  // the program stop came while it was being built: it starts held
  return true;
}

bool CellSimulator::loadProgram(std::uint32_t id, const std::string& name, std::vector<ProgramWaypoint> waypoints,
                                const std::string& process, const std::map<std::string, double>& parameters, std::string* why)
{
  try
  {
    return startPrepared(id, name, prepareProgram(motionStart(), std::move(waypoints)), process, parameters, why);
  }
  catch (const std::exception& e)
  {
    if (why)
      *why = e.what();
    return false;
  }
}

bool CellSimulator::changeTool(std::uint32_t id, const std::string& tool, std::string* why)
{
  const MotionStart start = motionStart();
  const std::string name = tool.empty() ? "tool change: put " + start.tool + " back" : "tool change to " + tool;
  try
  {
    return startPrepared(id, name, prepareToolChange(start, tool), "", {}, why);
  }
  catch (const std::exception& e)
  {
    if (why)
      *why = e.what();
    return false;
  }
}

void CellSimulator::holdProgram(bool hold)
{
  held_ = hold;
  controller_->setHold(hold);
  if (hold && program_status_.state == ProgramStatus::State::Running)
    program_status_.state = ProgramStatus::State::Held;
  else if (!hold && program_status_.state == ProgramStatus::State::Held)
    program_status_.state = ProgramStatus::State::Running;
}

void CellSimulator::abortProgram(std::uint32_t id, const std::string& why)
{
  controller_->setHold(true);
  held_ = false;  // the next program runs (after its own command)
  ++aborts_;
  tool_change_.clear();
  mount_after_current_.reset();
  program_status_.state = ProgramStatus::State::Failed;
  program_status_.id = id;
  program_status_.message = "aborted: " + why;
  program_status_.process.clear();
}

void CellSimulator::mountTool(const std::string& tool)
{
  mounted_tool_ = tool;
  world_->setMountedTool(tool);
  for (auto& shape : render_shapes_)
  {
    const bool robot = std::find(robot_links_.begin(), robot_links_.end(), shape.link) != robot_links_.end() ||
                       shape.link == mounted_tool_;
    shape.label = robot ? kLabelRobot : kLabelCell;
  }
}

void CellSimulator::updateProgram()
{
  const ControllerState& c = controller_->state();
  double total = 0.0;
  for (std::size_t i = 0; i < program_->segmentCount(); ++i)
    total += program_->segmentLength(i);
  const bool ended = c.mode == ControllerState::Mode::ProgramEnd;
  if (program_status_.state == ProgramStatus::State::Running || program_status_.state == ProgramStatus::State::Held)
  {
    program_status_.progress = ended ? 1.0 : (total > 0.0 ? std::clamp(c.path.distance_m / total, 0.0, 1.0) : 0.0);
    if (ended)
      program_status_.state = ProgramStatus::State::Ended;
    else
      program_status_.state = controller_->held() ? ProgramStatus::State::Held : ProgramStatus::State::Running;
  }
  else if (program_status_.state == ProgramStatus::State::ChangingTool && ended)
  {
    if (mount_after_current_)
      mountTool(*mount_after_current_);
    mount_after_current_.reset();
    if (tool_change_.empty())
    {
      program_status_.state = ProgramStatus::State::Ended;
      program_status_.progress = 1.0;
      program_status_.message = mounted_tool_.empty() ? "no tool mounted" : mounted_tool_ + " mounted";
      return;
    }
    auto next = tool_change_.front();
    tool_change_.pop_front();
    // Built when the change was asked for, from where this piece ended: only swapped in here.
    if (!controller_->loadProgram(next.first))
    {
      tool_change_.clear();
      program_status_.state = ProgramStatus::State::Failed;
      program_status_.message = "tool change: the robot is moving";
      return;
    }
    program_ = next.first;
    mount_after_current_ = next.second;
  }
}

cell_model::LinkPoses CellSimulator::linkPoses() const
{
  cell_model::JointPositions q;
  const auto& axes = controller_->state().path.axes;
  for (std::size_t i = 0; i < robotAxisNames().size(); ++i)
    q[robotAxisNames()[i]] = axes[i];
  for (const auto& d : doors_)
    q[d.name + "_joint"] = d.position;
  cell_model::LinkPoses poses = model_.linkPoses(q);
  if (!mounted_tool_.empty())
  {
    // The tool hangs on the flange: its frame is the tool mount, and its TCP follows.
    const Eigen::Isometry3d tool_T_tcp = cell_model::relativePose(poses, mounted_tool_, mounted_tool_ + "_tcp");
    poses[mounted_tool_] = poses.at("tool_mount");
    poses[mounted_tool_ + "_tcp"] = poses.at("tool_mount") * tool_T_tcp;
  }
  return poses;
}

void CellSimulator::updateScene()
{
  const double t = time();
  const double dt = t - scene_time_;
  // Watchdog of the controller emulation on the speed commands: no command for
  // command_timeout_s is a protective stop, requested at the instant the timeout ran out (events
  // come up to 5 ms apart; the controller is still at the previous one, not past that instant).
  // It starts in a protective stop, so before the first command there is nothing to stop.
  const std::int64_t timeout_ns = toNs(scenario_.robot.command_timeout_s);
  if (!options_.robot_without_safety && !watchdog_stopped_ && last_command_ns_ >= 0 &&
      now_ns_ - last_command_ns_ > timeout_ns)
  {
    const double deadline = static_cast<double>(last_command_ns_ + timeout_ns) * 1e-9;
    controller_->command({ SpeedRequest::Mode::ProtectiveStop, 1.0, 0.0 }, std::max(deadline, controller_->state().time_s));
    watchdog_stopped_ = true;
    ack_needed_ = true;  // the link was lost: moving again needs the safety manager's reset
  }
  controller_->step(t);
  updateProgram();
  // Scenario door actions, then door motion.
  for (; next_door_action_ < scenario_.door_actions.size() && scenario_.door_actions[next_door_action_].at_s <= t;
       ++next_door_action_)
  {
    const DoorAction& action = scenario_.door_actions[next_door_action_];
    for (auto& d : doors_)
      if (d.name == action.door)
        d.target = action.open ? d.open_position : 0.0;
  }
  for (auto& d : doors_)
  {
    const double step = d.speed * std::max(0.0, dt);
    d.position += std::clamp(d.target - d.position, -step, step);
  }
  poses_ = linkPoses();
  world_->setLinkPoses(poses_);
  for (std::size_t i = 0; i < people_.size(); ++i)
  {
    PersonRuntime& person = *people_[i];
    if (!person.start_s)
      for (const auto& d : doors_)
        if (d.name == person.spec.start_when_open && d.position >= d.open_position - 1e-6)
          person.start_s = t;
    instants_[i] = person.timeline->at(person.start_s ? t - *person.start_s : 0.0);
    placed_[i] = instants_[i].present ? people_[i]->person->place(instants_[i].body) : std::vector<human_model::PlacedPart>{};
    world_->setPersonParts(people_[i]->world_index, placed_[i]);
  }
  scene_time_ = t;
}

JointStateSample CellSimulator::jointSample() const
{
  JointStateSample s;
  s.stamp_s = time();
  s.names = robotAxisNames();
  s.positions = controller_->state().path.axes;
  for (const auto& d : doors_)
  {
    s.names.push_back(d.name + "_joint");
    s.positions.push_back(d.position);
  }
  s.controller = controller_->state();
  s.tool = mounted_tool_;
  return s;
}

GroundTruthSample CellSimulator::groundTruth(bool with_skeletons) const
{
  GroundTruthSample g;
  g.stamp_s = time();
  g.min_distance_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < people_.size(); ++i)
  {
    PersonTruth p;
    p.name = people_[i]->spec.name;
    p.instant = instants_[i];
    p.inside_cabin = p.instant.present && insideCabin(p.instant.body.position_xy);
    if (p.instant.present)
    {
      p.distance = world_->personRobotDistance(people_[i]->world_index);
      if (with_skeletons)
        p.skeleton = people_[i]->person->skeleton(p.instant.body);
    }
    else
      p.distance.distance_m = std::numeric_limits<double>::infinity();
    if (p.distance.distance_m < g.min_distance_m)
    {
      g.min_distance_m = p.distance.distance_m;
      g.closest_person = p.name;
    }
    g.people.push_back(std::move(p));
  }
  return g;
}

DepthFrame CellSimulator::renderCamera(CameraRuntime& camera)
{
  Eigen::Isometry3d pose = camera.calibrated_pose;
  const FaultSpec* drift = nullptr;
  if (faultActive(FaultSpec::Type::CameraDrift, camera.config.name, &drift))
    pose = pose * cell_model::fromXyzRpy(drift->xyz, drift->rpy);
  depth_render::PinholeCamera pinhole;
  const auto& in = camera.config.intrinsics;
  pinhole.width = in.width;
  pinhole.height = in.height;
  pinhole.fx = in.fx;
  pinhole.fy = in.fy;
  pinhole.cx = in.cx;
  pinhole.cy = in.cy;
  pinhole.near_m = 0.2;
  pinhole.far_m = 8.0;

  // The static cell (fixtures, walls, doors, parked tools) and the moving parts (the robot, its
  // tool, people), each with the bounds of its mesh.
  std::vector<depth_render::Instance> static_instances, moving_instances;
  std::vector<Eigen::AlignedBox3f> moving_bounds;
  std::vector<std::size_t> static_shapes;
  std::vector<Eigen::Matrix4d> static_poses;
  static_instances.reserve(render_shapes_.size());
  moving_instances.reserve(render_shapes_.size() + 64);
  for (std::size_t k = 0; k < render_shapes_.size(); ++k)
  {
    const RenderShape& shape = render_shapes_[k];
    const depth_render::Instance instance{ shape.mesh, poses_.at(shape.link) * shape.origin, shape.label };
    if (shape.label == kLabelCell)
    {
      static_instances.push_back(instance);
      static_shapes.push_back(k);
      static_poses.push_back(instance.world_T_mesh.matrix());
    }
    else
    {
      moving_instances.push_back(instance);
      moving_bounds.push_back(shape.bounds);
    }
  }
  for (std::size_t i = 0; i < people_.size(); ++i)
  {
    if (!instants_[i].present)
      continue;
    for (const auto& part : placed_[i])  // placed once per scene update, shared with the world
    {
      moving_instances.push_back({ people_[i]->meshes[part.shape], part.world_T_part,
                                   static_cast<std::uint16_t>(kLabelFirstPerson + i) });
      moving_bounds.push_back(people_[i]->bounds[part.shape]);
    }
  }

  const double t0 = wallThreadSafeNow();
  cv::Rect changed;  // where the frame differs from the static cell
  if (!options_.static_background)
  {
    std::vector<depth_render::Instance> all = static_instances;
    all.insert(all.end(), moving_instances.begin(), moving_instances.end());
    renderer_->render(pinhole, pose, all, camera.render);
    changed = cv::Rect(0, 0, in.width, in.height);
  }
  else
  {
    auto& layer = camera.static_layer;
    if (!layer.valid || layer.camera_pose.matrix() != pose.matrix() || layer.shapes != static_shapes ||
        layer.shape_poses != static_poses)
    {
      renderer_->render(pinhole, pose, static_instances, layer.image);
      camera.noise->setBackground(layer.image.depth);
      layer.valid = true;
      layer.camera_pose = pose;
      layer.shapes = std::move(static_shapes);
      layer.shape_poses = std::move(static_poses);
      ++profile_.static_renders;
    }
    const Eigen::Isometry3d optical_T_world = pose.inverse();
    cv::Rect region;
    for (std::size_t k = 0; k < moving_instances.size(); ++k)
      region |= depth_render::projectedBounds(pinhole, optical_T_world * moving_instances[k].world_T_mesh, moving_bounds[k]);
    // The labels only for the ground truth: the noise needs the depth alone.
    const bool labels = ground_truth_images_;
    layer.image.depth.copyTo(camera.render.depth);
    if (labels)
      layer.image.labels.copyTo(camera.render.labels);
    else
      camera.render.labels.release();
    if (!region.empty())
    {
      renderer_->renderRegion(pinhole, pose, moving_instances, region, camera.moving, labels);
      profile_.moving_pixels += region.area();
      // The nearer surface wins; on a tie the static one (a whole render draws in its own order).
      int u_lo = in.width, u_hi = -1, v_lo = in.height, v_hi = -1;
      for (int r = 0; r < region.height; ++r)
      {
        const float* md = camera.moving.depth.ptr<float>(r);
        const std::uint16_t* ml = labels ? camera.moving.labels.ptr<std::uint16_t>(r) : nullptr;
        float* d = camera.render.depth.ptr<float>(region.y + r) + region.x;
        std::uint16_t* l = labels ? camera.render.labels.ptr<std::uint16_t>(region.y + r) + region.x : nullptr;
        for (int c = 0; c < region.width; ++c)
        {
          if (!(md[c] > 0.0f) || (d[c] > 0.0f && !(md[c] < d[c])))
            continue;
          d[c] = md[c];
          if (l)
            l[c] = ml[c];
          u_lo = std::min(u_lo, c);
          u_hi = std::max(u_hi, c);
          v_lo = std::min(v_lo, r);
          v_hi = std::max(v_hi, r);
        }
      }
      if (u_hi >= 0)
        changed = cv::Rect(region.x + u_lo, region.y + v_lo, u_hi - u_lo + 1, v_hi - v_lo + 1);
    }
  }
  const double t1 = wallThreadSafeNow();
  if (options_.static_background)
    camera.noise->apply(camera.render.depth, camera.noisy, changed);
  else
    camera.noise->apply(camera.render.depth, camera.noisy);
  profile_.render_s += t1 - t0;
  profile_.noise_s += wallThreadSafeNow() - t1;
  ++profile_.renders;
  const FaultSpec* blinded = nullptr;
  if (faultActive(FaultSpec::Type::CameraBlinded, camera.config.name, &blinded))
    camera.noise->blind(camera.noisy, blinded->fraction);
  DepthFrame frame;
  frame.camera = camera.config.name;
  frame.stamp_s = time();
  if (scenario_.sensors.depth_float)
    toMetresNaN32(camera.noisy, frame.image);
  else
    toMillimetres16(camera.noisy, frame.image);
  if (ground_truth_images_)
  {
    frame.labels = camera.render.labels.clone();
    frame.ideal_m = camera.render.depth.clone();
  }
  frame.true_pose = pose;
  return frame;
}

StepOutputs CellSimulator::step()
{
  StepOutputs out;
  if (finished_)
  {
    out.finished = true;
    out.time_s = time();
    return out;
  }
  now_ns_ = toNs(nextEventTime());
  out.time_s = time();
  const double scene_t0 = threadCpuSeconds();
  updateScene();
  profile_.scene_s += threadCpuSeconds() - scene_t0;
  ++profile_.scene_updates;

  if (now_ns_ >= next_joint_ns_)
  {
    next_joint_ns_ += kJointPeriod;
    const FaultSpec* delay = nullptr;
    out.robot_status = jointSample();
    auto emit = [&](JointStateSample sample) {
      if (faultActive(FaultSpec::Type::JointStatesDelay, "", &delay))
      {
        delayed_release_.push_back(now_ns_ + toNs(delay->delay_s));
        delayed_joint_states_.push_back(std::move(sample));
      }
      else if (delayed_joint_states_.empty())
        out.joint_states.push_back(std::move(sample));
      else  // keep the order: what is still delayed goes first
      {
        delayed_release_.push_back(now_ns_);
        delayed_joint_states_.push_back(std::move(sample));
      }
    };
    const bool all_stopped = faultActive(FaultSpec::Type::JointStatesStop, "");
    if (!options_.split_joint_states)
    {
      if (!all_stopped)
        emit(*out.robot_status);
    }
    else
    {
      // The robot driver: its axes, every period. The door PLC: the doors, at its own rate.
      const std::size_t axes = robotAxisNames().size();
      JointStateSample robot = *out.robot_status;
      robot.names.resize(axes);
      robot.positions.resize(axes);
      if (!all_stopped && !faultActive(FaultSpec::Type::JointStatesStop, "robot"))
        emit(robot);
      if (now_ns_ >= next_door_joint_ns_)
      {
        next_door_joint_ns_ += static_cast<std::int64_t>(std::llround(1e9 / options_.door_joint_rate_hz));
        JointStateSample doors = *out.robot_status;
        doors.names.erase(doors.names.begin(), doors.names.begin() + static_cast<std::ptrdiff_t>(axes));
        doors.positions.erase(doors.positions.begin(), doors.positions.begin() + static_cast<std::ptrdiff_t>(axes));
        if (!all_stopped && !faultActive(FaultSpec::Type::JointStatesStop, "doors"))
          emit(doors);
      }
    }
    while (!delayed_joint_states_.empty() && delayed_release_.front() <= now_ns_)
    {
      out.joint_states.push_back(std::move(delayed_joint_states_.front()));
      delayed_joint_states_.pop_front();
      delayed_release_.pop_front();
    }
    if (now_ns_ >= next_distance_ns_)
    {
      next_distance_ns_ += kSecond / kDistanceTruthRateHz;
      const double gt_t0 = threadCpuSeconds();
      out.distance_truth = groundTruth(false);
      profile_.distance_s += threadCpuSeconds() - gt_t0;
      ++profile_.distances;
    }
  }

  for (auto& camera : cameras_)
  {
    if (now_ns_ < camera->next_ns)
      continue;
    camera->scheduleNext();
    const std::string& name = camera->config.name;
    if (!camera->rendered || faultActive(FaultSpec::Type::CameraSilent, name))
      continue;
    const FaultSpec* freeze = nullptr;
    if (faultActive(FaultSpec::Type::CameraFreeze, name, &freeze))
    {
      if (freeze->rate_hz <= 0.0 && camera->last_frame)
      {
        DepthFrame repeat = *camera->last_frame;  // the same data with a new stamp
        repeat.stamp_s = time();
        out.depth_frames.push_back(std::move(repeat));
        continue;
      }
      if (freeze->rate_hz > 0.0 && camera->last_emit_ns >= 0 &&
          now_ns_ - camera->last_emit_ns < toNs(1.0 / freeze->rate_hz) - kJointPeriod / 2)
        continue;  // the frame rate has dropped
    }
    DepthFrame frame = renderCamera(*camera);
    camera->last_emit_ns = now_ns_;
    camera->last_frame = frame;
    out.depth_frames.push_back(std::move(frame));
  }

  for (std::size_t i = 0; i < scanners_.size(); ++i)
  {
    if (now_ns_ < next_scan_ns_[i])
      continue;
    const ScannerConfig& s = scanners_[i];
    next_scan_ns_[i] += toNs(1.0 / s.rate_hz);
    if (faultActive(FaultSpec::Type::ScannerSilent, s.name))
      continue;
    ScanFrame scan;
    scan.scanner = s.name;
    scan.stamp_s = time();
    const double scan_t0 = threadCpuSeconds();
    scan.ranges = world_->castScan(scanner_poses_.at(s.name), s.angle_min, s.angle_increment, s.beams(), s.range_max_m,
                                   s.name + "_link");
    ScanNoiseConfig noise = scenario_.sensors.scan_noise;
    noise.range_min_m = s.range_min_m;
    noise.range_max_m = s.range_max_m;
    applyScanModel(noise, scan_random_, scan.ranges);
    profile_.scan_s += threadCpuSeconds() - scan_t0;
    ++profile_.scans;
    out.scans.push_back(std::move(scan));
  }

  if (now_ns_ >= next_io_ns_)
  {
    next_io_ns_ += kIoPeriod;
    CellIOSample io;
    io.stamp_s = time();
    for (const auto& d : doors_)
    {
      io.door_names.push_back(d.name);
      io.door_positions.push_back(d.position);
      io.door_closed.push_back(d.position <= 0.005);
    }
    io.tool_names = tools_;
    for (const auto& tool : tools_)
      io.tool_parked.push_back(tool != mounted_tool_);
    io.mounted_tool = mounted_tool_;
    io.emergency_stop_pressed = estop_pressed_;
    // The spindle turns when the scenario says so, and along an AF program while it moves.
    const bool af_running = program_status_.process == "AF" && program_status_.state == ProgramStatus::State::Running;
    io.spindle_running = (scenario_.spindle_running || af_running) && mounted_tool_ == "spindle";
    out.cell_io = io;
  }

  if (now_ns_ >= next_people_ns_)
  {
    next_people_ns_ += kPeoplePeriod;
    out.people_truth = groundTruth(true);
  }

  if (now_ns_ >= duration_ns_)
  {
    finished_ = true;
    out.finished = true;
  }
  return out;
}

std::vector<StepOutputs> CellSimulator::stepsUntilEnd()
{
  std::vector<StepOutputs> all;
  while (!finished_)
    all.push_back(step());
  return all;
}

}  // namespace cell_sim
