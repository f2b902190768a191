// Simulator: the cell simulator nodelet. Runs a scenario on its own thread, publishes /clock and
// everything the real cell would (joint states, depth images, scans, cell I/O), the robot
// controller's status, ground truth and its own status; takes speed commands and resets only as
// telegrams of the black channel (safety/speed_telegram, robot/request_telegram: signed with the
// cell's key, from ~speed_senders), door commands and the emergency-stop button. Topics and
// parameters: README.md ("Simulator").
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CellIO.h>
#include <cell_msgs/DoorCommand.h>
#include <cell_msgs/HumanRobotDistance.h>
#include <cell_msgs/PersonArray.h>
#include <cell_msgs/QaMeasurement.h>
#include <cell_msgs/RobotProgramCommand.h>
#include <cell_msgs/RobotProgramStatus.h>
#include <cell_msgs/RobotStatus.h>
#include <cell_msgs/SafeIO.h>
#include <cell_msgs/SafetyRequest.h>
#include <cell_msgs/SimStatus.h>
#include <cell_msgs/SpeedCommand.h>
#include <geometry_msgs/TransformStamped.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Header.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <topic_tools/shape_shifter.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

#include "safety_channel/ros_channel.h"
#include "safety_channel/ros_node.h"
#include "safety_channel/ros_params.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "cell_sim/cell_simulator.h"
#include "cell_process/simulated_part.h"

namespace cell_sim
{
namespace
{

geometry_msgs::Point point(const Eigen::Vector3d& p)
{
  geometry_msgs::Point out;
  out.x = p.x();
  out.y = p.y();
  out.z = p.z();
  return out;
}

uint8_t robotState(ControllerState::Mode mode)
{
  switch (mode)
  {
    case ControllerState::Mode::ProtectiveStop:
      return cell_msgs::RobotStatus::STATE_PROTECTIVE_STOP;
    case ControllerState::Mode::EmergencyStop:
      return cell_msgs::RobotStatus::STATE_EMERGENCY_STOP;
    case ControllerState::Mode::ProgramEnd:
      return cell_msgs::RobotStatus::STATE_PROGRAM_END;
    default:
      return cell_msgs::RobotStatus::STATE_RUNNING;
  }
}

const char* robotStateName(ControllerState::Mode mode)
{
  switch (mode)
  {
    case ControllerState::Mode::ProtectiveStop:
      return "STZ";
    case ControllerState::Mode::EmergencyStop:
      return "SST";
    case ControllerState::Mode::ProgramEnd:
      return "END";
    default:
      return "RUN";
  }
}

// A name from the network, fit for a log line: non-printable characters escaped, cut at 64.
std::string printable(const std::string& text)
{
  std::string out;
  for (const char ch : text.substr(0, 64))
  {
    if (std::isprint(static_cast<unsigned char>(ch)))
      out += ch;
    else
    {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", static_cast<unsigned char>(ch));
      out += hex;
    }
  }
  return text.size() > 64 ? out + "..." : out;
}

}  // namespace

// A thread of its own at a given niceness that runs jobs in the order they are posted. The
// simulator's world work that is not the simulation step itself (building programs, the part's
// process models) runs on such threads, niced like the simulation so that it never starves it
// nor the pipeline.
class NicedWorker
{
public:
  ~NicedWorker() { stop(); }
  void start(int nice, std::function<void(const std::string&)> on_error)
  {
    on_error_ = std::move(on_error);
    thread_ = std::thread([this, nice] {
      if (nice > 0)
        setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice);
      for (;;)
      {
        std::function<void()> job;
        {
          std::unique_lock<std::mutex> lock(mutex_);
          wake_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
          if (jobs_.empty())
            return;  // stopping, nothing left
          job = std::move(jobs_.front());
          jobs_.pop_front();
        }
        try
        {
          job();
        }
        catch (const std::exception& e)
        {
          on_error_(e.what());
        }
        catch (...)
        {
          on_error_("unknown exception");
        }
      }
    });
  }
  void post(std::function<void()> job)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    wake_.notify_one();
  }
  void stop()
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable())
      thread_.join();
  }

private:
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  bool stop_ = false;
  std::function<void(const std::string&)> on_error_;
  std::thread thread_;
};

class Simulator : public nodelet::Nodelet
{
public:
  ~Simulator() override
  {
    link_thread_.stop();
    running_ = false;
    acks_changed_.notify_all();
    if (thread_.joinable())
      thread_.join();
    part_worker_.stop();
    builder_.stop();
  }

private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try
    {
      // A misspelt key refuses to start, naming it (the files are parsed strictly by their readers).
      safety_channel::refuseUnknownParameters(
          pnh, getName(),
          { "scenario_file", "sensors_file", "nice", "realtime", "lockstep", "lockstep_timeout_s", "exit_at_end",
            "robot_without_safety", "split_joint_states", "layout", "camera_stamp_offset_s", "door_joint_rate_hz", "clock_start_s", "status_period_s", "lockstep_ack_topics", "fault_file", "speed_senders",
            "telegram_max_age_s", "program_senders", "thresholds_file", "qa_model_file", "key_file", "static_background" });
    }
    catch (const std::invalid_argument& e)
    {
      fail(e.what());
    }
    std::string scenario_file, sensors_file, description;
    if (!pnh.getParam("scenario_file", scenario_file))
      fail("parameter ~scenario_file is required");
    if (!pnh.getParam("sensors_file", sensors_file))
      fail("parameter ~sensors_file is required");
    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    realtime_ = boolParam(pnh, "realtime", true);
    pnh.param("nice", nice_, 10);
    if (nice_ < 0 || nice_ > 19)
      fail("parameter ~nice must be in [0, 19]");
    lockstep_ = boolParam(pnh, "lockstep", false);
    pnh.param("lockstep_timeout_s", lockstep_timeout_s_, 10.0);  // how often a lockstep wait is reported
    exit_at_end_ = boolParam(pnh, "exit_at_end", true);
    // Not a scenario key: a scenario file cannot turn the robot's safety off, only the launch of
    // a component test can.
    robot_without_safety_ = boolParam(pnh, "robot_without_safety", false);
    // A real cell's layout: the robot driver and the door PLC publish joint states separately.
    split_joint_states_ = boolParam(pnh, "split_joint_states", false);
    // Render each camera's static cell once and the moving parts against it (the same frames);
    // false renders every frame whole, as a reference for the cost.
    static_background_ = boolParam(pnh, "static_background", true);
    // A real cell's stock drivers' layout (launch/hardware.launch takes it): kinect2_bridge's
    // topics and frames with a stamp offset, sick_safetyscanners' topic and frame, the robot
    // driver's and the door PLC's joint states on topics of their own, the PLC's cell I/O.
    std::string layout = "native";
    pnh.param("layout", layout, layout);
    if (layout != "native" && layout != "drivers")
      fail("parameter ~layout must be 'native' or 'drivers', not '" + layout + "'");
    drivers_layout_ = layout == "drivers";
    if (drivers_layout_)
      split_joint_states_ = true;
    pnh.param("camera_stamp_offset_s", camera_stamp_offset_s_, 0.0);
    if (!(camera_stamp_offset_s_ >= 0.0 && camera_stamp_offset_s_ <= 1.0))
      fail("parameter ~camera_stamp_offset_s must be in [0, 1]");
    if (camera_stamp_offset_s_ > 0.0 && !drivers_layout_)
      fail("parameter ~camera_stamp_offset_s needs ~layout drivers (the stack's own layout stamps at exposure)");
    pnh.param("door_joint_rate_hz", door_joint_rate_hz_, 10.0);
    pnh.param("clock_start_s", clock_start_s_, 1000.0);
    pnh.param("status_period_s", status_period_s_, 1.0);
    std::vector<std::string> ack_topics;
    pnh.param("lockstep_ack_topics", ack_topics, ack_topics);
    if (!(lockstep_timeout_s_ > 0.0))
      fail("parameter ~lockstep_timeout_s must be > 0");
    if (!(clock_start_s_ >= 1.0))
      fail("parameter ~clock_start_s must be >= 1 (time 0 means 'latest' to TF)");
    if (!(status_period_s_ > 0.0))
      fail("parameter ~status_period_s must be > 0");

    try
    {
      const auto model = cell_model::CellModel::fromString(description);
      Scenario scenario = loadScenario(scenario_file);
      std::string fault_file;
      if (pnh.getParam("fault_file", fault_file) && !fault_file.empty())
      {
        // The same scenario with any fault (config/faults/): the fault tests, and users trying one.
        for (auto& fault : loadFaults(fault_file))
        {
          NODELET_INFO("fault from %s: %s at %.3f s", fault_file.c_str(), fault.describe().c_str(), fault.at_s);
          scenario.faults.push_back(fault);
        }
      }
      CellSimulatorOptions options;
      options.robot_without_safety = robot_without_safety_;
      options.split_joint_states = split_joint_states_;
      options.static_background = static_background_;
      options.door_joint_rate_hz = door_joint_rate_hz_;
      sim_ = std::make_unique<CellSimulator>(model, loadSensorsConfig(sensors_file), std::move(scenario), options);
    }
    catch (const std::exception& e)
    {
      fail(std::string("cannot start the simulator: ") + e.what());
    }
    if (robot_without_safety_)
      NODELET_WARN("~robot_without_safety is true: THE ROBOT RUNS WITHOUT A SAFETY MANAGER: component tests only "
                   "(it moves with no speed command, and nothing stops it when commands stop)");
    bool use_sim_time = false;
    ros::param::get("/use_sim_time", use_sim_time);
    if (!use_sim_time)
      NODELET_WARN("/use_sim_time is not set: other nodes will not follow the simulator's /clock");

    // Publishers (never lazy: these are the cell's sensors).
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    joint_pub_ = nh.advertise<sensor_msgs::JointState>(drivers_layout_ ? "robot_driver/joint_states" : "joint_states", 50);
    if (drivers_layout_)
      door_joint_pub_ = nh.advertise<sensor_msgs::JointState>("plc/joint_states", 50);
    status_pub_ = nh.advertise<cell_msgs::RobotStatus>(drivers_layout_ ? "robot_driver/status" : "robot/status", 50);
    safe_io_pub_ = nh.advertise<cell_msgs::SafeIO>(drivers_layout_ ? "plc/safe_io" : "cell/safe_io", 50);
    program_status_pub_ = nh.advertise<cell_msgs::RobotProgramStatus>("robot/program_status", 20, true);
    io_pub_ = nh.advertise<cell_msgs::CellIO>(drivers_layout_ ? "plc/cell_io" : "cell/io", 10);
    distance_truth_pub_ = nh.advertise<cell_msgs::HumanRobotDistance>("ground_truth/distance", 50);
    people_truth_pub_ = nh.advertise<cell_msgs::PersonArray>("ground_truth/people", 10);
    people_markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("ground_truth/people_markers", 2);
    sim_status_pub_ = nh.advertise<cell_msgs::SimStatus>("sim/status", 10, true);
    finished_pub_ = nh.advertise<std_msgs::Bool>("sim/finished", 1, true);
    for (const auto& c : sim_->sensors().cameras)
    {
      CameraPubs pubs;
      pubs.image = nh.advertise<sensor_msgs::Image>(c.name + (drivers_layout_ ? "/sd/image_depth_rect" : "/depth/image_raw"), 5);
      pubs.info = nh.advertise<sensor_msgs::CameraInfo>(c.name + (drivers_layout_ ? "/sd/camera_info" : "/depth/camera_info"), 5);
      pubs.labels = nh.advertise<sensor_msgs::Image>("ground_truth/" + c.name + "/labels", 2);
      pubs.ideal = nh.advertise<sensor_msgs::Image>("ground_truth/" + c.name + "/depth", 2);
      camera_pubs_[c.name] = pubs;
      camera_configs_[c.name] = c;
    }
    for (const auto& s : sim_->sensors().scanners)
    {
      scan_pubs_[s.name] = nh.advertise<sensor_msgs::LaserScan>(s.name + (drivers_layout_ ? "/sick_safetyscanners/scan" : "/scan"), 10);
      scanner_configs_[s.name] = s;
    }
    {
      std_msgs::Bool not_yet;
      finished_pub_.publish(not_yet);
    }
    publishToolFrames();
    startPart(pnh);

    // The robot obeys only the black channel: a speed command or a reset counts only as a
    // telegram sealed with the cell's key by one of ~speed_senders, in sequence, fresh, answering
    // this controller's challenge. Whatever else arrives is rejected and counted (sim/status).
    startSafetyLink(nh, pnh);
    door_sub_ = nh.subscribe("cell/door_command", 10, &Simulator::onDoorCommand, this);
    estop_sub_ = nh.subscribe("cell/emergency_stop_button", 10, &Simulator::onEmergencyButton, this);
    // Lockstep acknowledgements: any message type whose first field is a std_msgs/Header (the
    // stamp of the data the consumer has finished). The speed command itself can be the
    // acknowledgement: it is then taken in the same callback that applies the accepted telegram,
    // so a step never starts before the command that answers the previous one is in force.
    speed_topic_ = nh.resolveName("safety/speed_command");
    for (const auto& topic : ack_topics)
    {
      const std::string resolved = nh.resolveName(topic);
      acks_[resolved] = -1.0;
      if (resolved == speed_topic_)
        continue;
      ack_subs_.push_back(nh.subscribe<topic_tools::ShapeShifter>(
          resolved, 10, [this, resolved](const topic_tools::ShapeShifter::ConstPtr& m) {
            try
            {
              std_msgs::Header header;
              if (!headerOf(*m, header))
              {
                NODELET_ERROR_THROTTLE(5.0, "lockstep: '%s' carries no header stamp", resolved.c_str());
                return;
              }
              acknowledge(resolved, header.stamp.toSec());
            }
            catch (const std::exception& e)
            {
              NODELET_ERROR_THROTTLE(1.0, "lockstep: acknowledgement on '%s' failed: %s", resolved.c_str(), e.what());
            }
            catch (...)
            {
              NODELET_ERROR_THROTTLE(1.0, "lockstep: acknowledgement on '%s' failed", resolved.c_str());
            }
          }));
    }

    NODELET_INFO("simulator: scenario '%s' (%.1f s), %zu cameras, %zu scanners, %zu people, %s%s",
                 sim_->scenario().name.c_str(), sim_->scenario().duration_s, camera_pubs_.size(), scan_pubs_.size(),
                 sim_->scenario().people.size(), lockstep_ ? "lockstep" : (realtime_ ? "real time" : "as fast as possible"),
                 robot_without_safety_ ? ", robot WITHOUT SAFETY MANAGER" : ", robot waiting for speed commands");
    running_ = true;
    thread_ = std::thread(&Simulator::run, this);
    link_thread_.start();
  }

  [[noreturn]] void fail(const std::string& why) { safety_channel::failStartup(getName(), why); }

  // A bool parameter: absent gives `fallback`, anything but true or false refuses to start
  // (pnh.param would take "yes" or 1 silently as the default).
  bool boolParam(ros::NodeHandle& pnh, const std::string& name, bool fallback)
  {
    if (!pnh.hasParam(name))
      return fallback;
    bool value = fallback;
    if (!pnh.getParam(name, value))
      fail("parameter ~" + name + " must be true or false");
    return value;
  }

  ros::Time stamp(double t) const { return ros::Time(clock_start_s_ + t); }
  double simTime(const ros::Time& t) const { return t.toSec() - clock_start_s_; }

  void publishToolFrames()
  {
    std::vector<geometry_msgs::TransformStamped> frames;
    std::string mounted;
    {
      std::lock_guard<std::mutex> lock(sim_mutex_);
      mounted = sim_->mountedTool();
    }
    for (const std::string tool : { "spindle", "fluidjet_lance", "qa_head" })
    {
      geometry_msgs::TransformStamped t;
      t.header.stamp = stamp(0.0);
      t.header.frame_id = tool == mounted ? "tool_mount" : "depot_slot_" + tool;
      t.child_frame_id = tool;
      t.transform.rotation.w = 1.0;
      frames.push_back(t);
    }
    static_broadcaster_.sendTransform(frames);
  }

  void startSafetyLink(ros::NodeHandle& nh, ros::NodeHandle& pnh)
  {
    std::vector<std::string> senders{ "/safety_manager" };
    pnh.param("speed_senders", senders, senders);
    double max_age_s = 0.15;
    pnh.param("telegram_max_age_s", max_age_s, max_age_s);
    safety_channel::Key key;
    safety_channel::ReceiverConfig rc;
    rc.senders = senders;
    rc.max_age_s = max_age_s;
    try
    {
      key = safety_channel::loadKeyFromParam(pnh);
      rc.channel = "/unused";  // set by the subscriber from its topic
      rc.validate();
    }
    catch (const std::exception& e)
    {
      fail(std::string("the safety link: ") + e.what());
    }
    auto rejected = [this](safety_channel::Verdict v, const std::string& why) {
      std::lock_guard<std::mutex> lock(link_mutex_);
      ++verdicts_[safety_channel::verdictName(v)];
      NODELET_WARN_THROTTLE(1.0, "robot controller: telegram rejected: %s", why.c_str());
    };
    // The robot's side of the link on a thread of its own: a speed telegram never waits behind
    // the manager's image callbacks (started with the simulation thread).
    ros::NodeHandle link_nh = link_thread_.handle(nh);
    speed_rx_.start(
        link_nh, "safety/speed_telegram", getName(), key, rc,
        [this](const cell_msgs::SpeedCommandConstPtr& m, const std::string& sender) { onSpeedTelegram(*m, sender); }, rejected);
    request_rx_.start(
        link_nh, "robot/request_telegram", getName(), key, rc,
        [this](const cell_msgs::SafetyRequestConstPtr& m, const std::string& sender) { onRequestTelegram(*m, sender); }, rejected);
    speed_source_ = "telegrams on " + speed_rx_.topic();
    // The program interface (what RWS is to an ABB controller): programs and tool changes come
    // only as telegrams of ~program_senders (the session executor), never from anyone on the
    // network. They never move the robot beyond what the speed telegrams allow.
    builder_.start(std::min(19, nice_ + 5), [this](const std::string& what) {
      NODELET_ERROR_THROTTLE(1.0, "robot controller: building a program: %s", what.c_str());
    });
    std::vector<std::string> program_senders{ "/session_executor" };
    pnh.param("program_senders", program_senders, program_senders);
    safety_channel::ReceiverConfig prc;
    prc.senders = program_senders;
    prc.max_age_s = 1.0;  // commands, not a stream: the sequence still orders them
    // On the manager's workers, not the link's thread: building a program takes up to a few
    // hundred ms, which the speed telegrams must not wait behind.
    program_rx_.start(
        nh, "robot/program_telegram", getName(), key, prc,
        [this](const cell_msgs::RobotProgramCommandConstPtr& m, const std::string& sender) { onProgramTelegram(*m, sender); },
        rejected);
  }

  // The part on the table (the scenario's `part`): polished by the AF and FP programs the robot
  // runs, measured by the QA head at the end of a QA program (qa/measurement).
  void startPart(ros::NodeHandle& pnh)
  {
    qa_pub_ = getNodeHandle().advertise<cell_msgs::QaMeasurement>("qa/measurement", 10);
    const PartPlacementSpec& spec = sim_->scenario().part;
    if (spec.name.empty())
      return;
    std::string thresholds_file, qa_model_file;
    if (!pnh.getParam("thresholds_file", thresholds_file) || !pnh.getParam("qa_model_file", qa_model_file))
      fail("the scenario has a part: parameters ~thresholds_file and ~qa_model_file are required");
    try
    {
      const cell_process::Thresholds thresholds = cell_process::loadThresholds(thresholds_file);
      cell_process::PartPlacement placement;
      placement.origin_in_cell = spec.origin;
      placement.yaw_rad = spec.yaw_rad;
      part_.emplace(thresholds.part(spec.name), cell_process::loadQaModelConfig(qa_model_file), placement, spec.seed);
      part_name_ = spec.name;
    }
    catch (const std::exception& e)
    {
      fail(std::string("the scenario's part: ") + e.what());
    }
    NODELET_INFO("simulator: part '%s' on the table at (%.3f, %.3f, %.3f)", spec.name.c_str(), spec.origin.x(), spec.origin.y(),
                 spec.origin.z());
    part_worker_.start(nice_, [this](const std::string& what) { NODELET_ERROR_THROTTLE(1.0, "simulator: the part: %s", what.c_str()); });
  }

  // Every controller step: the part follows the program. The process models and the QA head's
  // synthesis take up to a few hundred ms: they run in order on the part's own thread, never in
  // the simulation's (its sensors would stall).
  void updatePart(double t)
  {
    if (!part_)
      return;
    ProgramStatus p;
    Eigen::Vector3d tcp;
    {
      std::lock_guard<std::mutex> lock(sim_mutex_);
      p = sim_->programStatus();
      tcp = sim_->tcpInCell().translation();
    }
    const bool running = p.state == ProgramStatus::State::Running || p.state == ProgramStatus::State::Held;
    if (running && (p.id != part_program_ || !part_program_open_))
    {
      part_program_ = p.id;
      part_program_open_ = true;
      partJob([this, p] { part_->beginProgram(p.process, p.parameters); });
    }
    if (running && part_program_open_)
      partJob([this, tcp] { part_->sample(tcp); });
    if (!running && part_program_open_ && p.id == part_program_)
    {
      part_program_open_ = false;
      partJob([this, p, t] { endPartProgram(p, t); });
    }
  }

  void partJob(std::function<void()> job) { part_worker_.post(std::move(job)); }

  void endPartProgram(const ProgramStatus& p, double t)
  {
    const auto outcome = part_->endProgram();
    if (outcome)
      NODELET_INFO("simulator: %s along %s: %d cells of the part worked, %.3f um removed at most", p.process.c_str(), p.name.c_str(),
                   outcome->cells_covered, outcome->max_removal_um);
    if (p.process != "QA" || p.state != ProgramStatus::State::Ended)
      return;
    const auto rows = p.parameters.find("grid_rows"), cols = p.parameters.find("grid_cols");
    const auto& g = part_->surface().geometry();
    const cell_process::QaMeasurement m = part_->measure(rows == p.parameters.end() ? g.grid_rows : static_cast<int>(rows->second),
                                                         cols == p.parameters.end() ? g.grid_cols : static_cast<int>(cols->second));
    cell_msgs::QaMeasurementPtr msg(new cell_msgs::QaMeasurement);
    msg->header.stamp = stamp(t);
    msg->header.frame_id = "part";
    msg->program_id = p.id;
    msg->part = part_name_;
    msg->rows = m.rows;
    msg->cols = m.cols;
    msg->patch_size_m = m.patch_size_m;
    for (const auto& patch : m.patches)
    {
      msg->x_m.push_back(patch.x_m);
      msg->y_m.push_back(patch.y_m);
      msg->sa_um.push_back(patch.sa_um);
    }
    qa_pub_.publish(msg);
  }

  static ProgramWaypoint waypointFromMsg(const cell_msgs::ProgramWaypoint& m, std::size_t index)
  {
    ProgramWaypoint w;
    const std::string what = "waypoint " + std::to_string(index + 1) + ": ";
    if (m.motion == cell_msgs::ProgramWaypoint::JOINT)
      w.motion = ProgramWaypoint::Motion::Joint;
    else if (m.motion == cell_msgs::ProgramWaypoint::LINEAR)
      w.motion = ProgramWaypoint::Motion::Linear;
    else
      throw std::invalid_argument(what + "unknown motion " + std::to_string(m.motion));
    if (!m.axes.empty())
    {
      if (m.axes.size() != robotAxisNames().size())
        throw std::invalid_argument(what + "needs " + std::to_string(robotAxisNames().size()) + " axes, got " + std::to_string(m.axes.size()));
      for (double a : m.axes)
        if (!std::isfinite(a))
          throw std::invalid_argument(what + "an axis is not finite");
      w.axes = m.axes;
    }
    const auto& p = m.tcp_in_cell.position;
    const auto& q = m.tcp_in_cell.orientation;
    for (double v : { p.x, p.y, p.z, q.x, q.y, q.z, q.w, m.track_m, m.tcp_speed_mm_s, m.zone_m })
      if (!std::isfinite(v))
        throw std::invalid_argument(what + "a value is not finite");
    Eigen::Quaterniond rot(q.w, q.x, q.y, q.z);
    if (m.axes.empty() && std::abs(rot.norm() - 1.0) > 1e-3)
      throw std::invalid_argument(what + "the orientation is not a unit quaternion");
    w.tcp_in_cell = Eigen::Translation3d(p.x, p.y, p.z) * rot.normalized();
    w.track_m = m.track_m;
    if (!(m.tcp_speed_mm_s > 0.0 && m.tcp_speed_mm_s <= 7000.0))
      throw std::invalid_argument(what + "tcp_speed_mm_s must be in (0, 7000]");
    w.tcp_speed_mm_s = m.tcp_speed_mm_s;
    if (!(m.zone_m >= 0.0 && m.zone_m <= 1.0))
      throw std::invalid_argument(what + "zone_m must be in [0, 1] m");
    w.zone_m = m.zone_m;  // a loaded program's zones: fine is a stop, corners blended
    return w;
  }

  void onProgramTelegram(const cell_msgs::RobotProgramCommand& m, const std::string& sender)
  {
    std::string refused;
    try
    {
      {
        std::lock_guard<std::mutex> lock(link_mutex_);
        ++verdicts_["accepted"];
      }
      // A program or a tool change is built (inverse kinematics, tens to hundreds of ms) on the
      // builder's thread, niced below the simulation, from where the robot stands, then swapped
      // in: neither the simulation, its sensors nor the link wait for it.
      auto prepareAndStart = [&](std::function<CellSimulator::PreparedMotion(const CellSimulator::MotionStart&)> prepare,
                                 const std::string& name, const std::string& process,
                                 const std::map<std::string, double>& parameters) {
        CellSimulator::MotionStart start;
        {
          std::lock_guard<std::mutex> lock(sim_mutex_);
          start = sim_->motionStart();
        }
        if (start.moving)
          refused = "the robot is moving";
        else if (start.tool_change_running)
          refused = "a tool change runs";
        else
          builder_.post([this, prepare, start, id = m.id, name, process, parameters] {
            std::string why;
            try
            {
              CellSimulator::PreparedMotion motion = prepare(start);
              std::lock_guard<std::mutex> lock(sim_mutex_);
              sim_->startPrepared(id, name, std::move(motion), process, parameters, &why);
            }
            catch (const std::exception& e)
            {
              why = e.what();
            }
            if (!why.empty())
              publishRefusal(id, name, why);
            program_status_due_ = true;
          });
      };
      switch (m.command)
      {
        case cell_msgs::RobotProgramCommand::LOAD:
        {
          if (m.parameter_names.size() != m.parameter_values.size())
            throw std::invalid_argument("parameter_names and parameter_values differ in length");
          std::map<std::string, double> parameters;
          for (std::size_t i = 0; i < m.parameter_names.size(); ++i)
            parameters[m.parameter_names[i]] = m.parameter_values[i];
          std::vector<ProgramWaypoint> waypoints;
          for (std::size_t i = 0; i < m.waypoints.size(); ++i)
            waypoints.push_back(waypointFromMsg(m.waypoints[i], i));
          if (m.loop)
            throw std::invalid_argument("a loaded program runs once (loop is for scenarios)");
          prepareAndStart([this, waypoints](const CellSimulator::MotionStart& start) { return sim_->prepareProgram(start, waypoints); },
                          m.name, m.process, parameters);
          break;
        }
        case cell_msgs::RobotProgramCommand::HOLD:
        {
          std::lock_guard<std::mutex> lock(sim_mutex_);
          sim_->holdProgram(true);
          break;
        }
        case cell_msgs::RobotProgramCommand::RESUME:
        {
          std::lock_guard<std::mutex> lock(sim_mutex_);
          sim_->holdProgram(false);
          break;
        }
        case cell_msgs::RobotProgramCommand::ABORT:
        {
          std::lock_guard<std::mutex> lock(sim_mutex_);
          sim_->abortProgram(m.id, "by " + m.source);
          break;
        }
        case cell_msgs::RobotProgramCommand::CHANGE_TOOL:
          prepareAndStart([this, tool = m.name](const CellSimulator::MotionStart& start) { return sim_->prepareToolChange(start, tool); },
                          m.name.empty() ? "tool change: put the tool back" : "tool change to " + m.name, "", {});
          break;
        default:
          refused = "unknown command " + std::to_string(m.command);
      }
    }
    catch (const std::exception& e)
    {
      refused = e.what();
    }
    catch (...)
    {
      refused = "unknown exception";
    }
    if (!refused.empty())
    {
      publishRefusal(m.id, m.name, refused);
      return;
    }
    NODELET_INFO("robot controller: program command %u (%s) from %s: %s", m.id, m.name.c_str(), sender.c_str(),
                 m.command == cell_msgs::RobotProgramCommand::LOAD ? "program being built" : "done");
    program_status_due_ = true;
  }

  void publishRefusal(std::uint32_t id, const std::string& name, const std::string& why)
  {
    NODELET_WARN_THROTTLE(1.0, "robot controller: program command %u refused: %s", id, why.c_str());
    cell_msgs::RobotProgramStatusPtr status(new cell_msgs::RobotProgramStatus);
    status->header.stamp = ros::Time::now();
    status->state = cell_msgs::RobotProgramStatus::FAILED;
    status->id = id;
    status->name = name;
    status->message = "refused: " + why;
    {
      std::lock_guard<std::mutex> lock(sim_mutex_);
      status->tool = sim_->mountedTool();
    }
    program_status_pub_.publish(status);
  }

  // robot/program_status at 20 Hz, on every change, and right after a command; tool frames on
  // /tf_static again when the mounted tool changed.
  void publishProgramStatus(double t)
  {
    ProgramStatus p;
    std::string tool;
    {
      std::lock_guard<std::mutex> lock(sim_mutex_);
      p = sim_->programStatus();
      tool = sim_->mountedTool();
    }
    if (tool != published_tool_)
    {
      published_tool_ = tool;
      publishToolFrames();
    }
    const bool changed = p.state != last_program_.state || p.id != last_program_.id || p.message != last_program_.message;
    if (!changed && !program_status_due_ && t - last_program_status_s_ < 0.05)
      return;
    program_status_due_ = false;
    last_program_status_s_ = t;
    last_program_ = p;
    cell_msgs::RobotProgramStatusPtr status(new cell_msgs::RobotProgramStatus);
    status->header.stamp = stamp(t);
    using S = ProgramStatus::State;
    switch (p.state)
    {
      case S::Idle:
        status->state = cell_msgs::RobotProgramStatus::IDLE;
        break;
      case S::Running:
        status->state = cell_msgs::RobotProgramStatus::RUNNING;
        break;
      case S::Held:
        status->state = cell_msgs::RobotProgramStatus::HELD;
        break;
      case S::Ended:
        status->state = cell_msgs::RobotProgramStatus::ENDED;
        break;
      case S::Failed:
        status->state = cell_msgs::RobotProgramStatus::FAILED;
        break;
      case S::ChangingTool:
        status->state = cell_msgs::RobotProgramStatus::CHANGING_TOOL;
        break;
    }
    status->id = p.id;
    status->name = p.name;
    status->progress = p.progress;
    status->message = p.message;
    status->tool = tool;
    program_status_pub_.publish(status);
  }

  void onSpeedTelegram(const cell_msgs::SpeedCommand& msg, const std::string& sender)
  {
    try
    {
      {
        // A restarted safety manager (a new session) is accepted only after the old one has been
        // silent for the session timeout, by when the watchdog has stopped the robot and asks
        // for the acknowledgement: it never moves the robot by itself.
        std::lock_guard<std::mutex> lock(link_mutex_);
        ++verdicts_["accepted"];
      }
      applySpeedCommand(msg, sender);
      if (acks_.count(speed_topic_))
        acknowledge(speed_topic_, msg.header.stamp.toSec());
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "speed telegram from %s: %s", sender.c_str(), e.what());
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "speed telegram from %s: unknown exception", sender.c_str());
    }
  }

  // The safety manager's reset (sent after an operator's reset it accepted): releases the lost
  // link's acknowledgement and a latched Safe Stand Still.
  void onRequestTelegram(const cell_msgs::SafetyRequest& msg, const std::string& sender)
  {
    try
    {
      {
        std::lock_guard<std::mutex> lock(link_mutex_);
        ++verdicts_["accepted"];
      }
      if (msg.request != cell_msgs::SafetyRequest::RESET)
      {
        NODELET_WARN_THROTTLE(1.0, "robot controller: request %u from %s is not a reset: ignored", msg.request, sender.c_str());
        return;
      }
      bool acknowledged = false;
      {
        std::lock_guard<std::mutex> lock(sim_mutex_);
        acknowledged = sim_->acknowledgeSafetyLink();
      }
      std::string message;
      const bool reset = applyRobotReset(&message);
      NODELET_INFO("robot controller: reset %u from %s (%s): %s%s", msg.id, sender.c_str(), msg.source.c_str(),
                   acknowledged ? "safety link acknowledged; " : "", message.c_str());
      (void)reset;
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "reset telegram from %s: %s", sender.c_str(), e.what());
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "reset telegram from %s: unknown exception", sender.c_str());
    }
  }

  // The whole path of a speed command message to the robot, whatever brought it (`source` names
  // that in the log): a malformed one counts as a protective stop (an emergency stop stays one),
  // never as "go", and nothing in it can throw out of here into the manager.
  void applySpeedCommand(const cell_msgs::SpeedCommand& msg, const std::string& source)
  {
    std::string invalid;
    const SpeedRequest r = requestFromCommand(msg.mode, msg.scaling, msg.speed_limit_active, msg.speed_limit_mm_s, &invalid);
    if (!invalid.empty())
      NODELET_ERROR_THROTTLE(1.0, "malformed speed command from %s (%s): %s", source.c_str(), invalid.c_str(),
                             r.mode == SpeedRequest::Mode::EmergencyStop ? "emergency stop" : "protective stop");
    try
    {
      std::lock_guard<std::mutex> lock(sim_mutex_);
      sim_->commandSpeed(r);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "speed command from %s not applied: %s", source.c_str(), e.what());
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "speed command from %s not applied: unknown exception", source.c_str());
    }
  }

  void acknowledge(const std::string& topic, double stamp)
  {
    std::lock_guard<std::mutex> lock(ack_mutex_);
    acks_[topic] = std::max(acks_[topic], stamp);
    acks_changed_.notify_all();
  }

  // The header of a message of any type that starts with one (seq, stamp, frame_id).
  static bool headerOf(const topic_tools::ShapeShifter& m, std_msgs::Header& header)
  {
    std::vector<uint8_t> buffer(m.size());
    ros::serialization::OStream out(buffer.data(), static_cast<uint32_t>(buffer.size()));
    m.write(out);
    if (buffer.size() < 16)
      return false;
    try
    {
      ros::serialization::IStream in(buffer.data(), static_cast<uint32_t>(buffer.size()));
      ros::serialization::deserialize(in, header);
    }
    catch (const ros::Exception&)
    {
      return false;
    }
    return true;
  }

  // The reset of a latched emergency stop, whatever asked for it; `message` (may be null) says
  // what happened. Never throws.
  bool applyRobotReset(std::string* message)
  {
    bool done = false;
    std::string text;
    try
    {
      std::lock_guard<std::mutex> lock(sim_mutex_);
      done = sim_->resetEmergencyStop();
      text = done ? "emergency stop reset: motors on, waiting for a run command"
                  : "not reset: no latched emergency stop, or the robot is still moving";
    }
    catch (const std::exception& e)
    {
      done = false;
      text = std::string("not reset: ") + e.what();
      NODELET_ERROR_THROTTLE(1.0, "robot reset failed: %s", e.what());
    }
    catch (...)
    {
      done = false;
      text = "not reset: unknown exception";
      NODELET_ERROR_THROTTLE(1.0, "robot reset failed: unknown exception");
    }
    if (message)
      *message = text;
    return done;
  }

  void onDoorCommand(const cell_msgs::DoorCommandConstPtr& msg)
  {
    try
    {
      if (msg->open > 1)
      {
        NODELET_WARN_THROTTLE(1.0, "door command refused: 'open' must be 0 or 1, got %u", static_cast<unsigned>(msg->open));
        return;
      }
      std::lock_guard<std::mutex> lock(sim_mutex_);
      if (!sim_->hasDoor(msg->door))
        NODELET_WARN_THROTTLE(1.0, "door command refused: no door '%s'", printable(msg->door).c_str());
      else if (!sim_->commandDoor(msg->door, msg->open != 0))
        NODELET_WARN_THROTTLE(1.0, "door command refused: '%s' is not an automatic door", msg->door.c_str());
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "door command failed: %s", e.what());
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "door command failed: unknown exception");
    }
  }

  void onEmergencyButton(const std_msgs::BoolConstPtr& msg)
  {
    try
    {
      if (msg->data > 1)
      {
        NODELET_WARN_THROTTLE(1.0, "emergency-stop button message refused: data must be 0 or 1, got %u",
                              static_cast<unsigned>(msg->data));
        return;
      }
      std::lock_guard<std::mutex> lock(sim_mutex_);
      sim_->setEmergencyStopButton(msg->data != 0);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "emergency-stop button message failed: %s", e.what());
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "emergency-stop button message failed: unknown exception");
    }
  }

  // The simulation thread: nothing may leave it (an exception out of a std::thread ends the
  // whole manager, and with it the pipeline under test).
  void run()
  {
    try
    {
      simulate();
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "simulator: the simulation stopped: %s", e.what());
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "simulator: the simulation stopped: unknown exception");
    }
  }

  void simulate()
  {
    using Clock = std::chrono::steady_clock;
    // Behind real time by more than this, the simulated clock slips instead of catching up. A
    // wider bound was tried: 40 ms raised ./cell run's real-time factor from 0.75 to 0.91, but
    // the bursts it sent after a stall put a camera's frames 0.1 s behind the joint states under
    // the tests' load (fig. 18 ended in an emergency stop for a camera-side fault).
    constexpr auto kMaxLag = std::chrono::milliseconds(5);
    // The simulator stands in for the world, which costs a real cell's computer nothing: it gives
    // way to the pipeline it feeds (same process, so per thread: this one and its render thread).
    if (nice_ > 0)
    {
      const bool ok = setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice_) == 0;
      std::lock_guard<std::mutex> lock(sim_mutex_);
      if (!ok || !sim_->setRenderThreadNice(nice_))
        NODELET_WARN("simulator: could not lower its threads' priority to nice %d", nice_);
    }
    if (lockstep_)
      waitForAckPublishers();
    auto wall_start = Clock::now();  // moved on when the simulation falls behind (no catching up)
    const auto run_start = wall_start;
    auto last_status = wall_start;
    double last_status_sim = 0.0;
    double rtf = 0.0;
    while (running_ && ros::ok())
    {
      StepOutputs out;
      double t = 0.0;
      {
        std::lock_guard<std::mutex> lock(sim_mutex_);
        t = sim_->nextEventTime();
      }
      if (realtime_ && !lockstep_)
      {
        // Real time when the CPU keeps up; when it does not, every frame is still produced and
        // simulated time runs slower (the real-time factor says by how much). Time lost is not
        // made up: catching up would send the sensors' data in bursts faster than real time,
        // which overflows the subscribers' queues (lost scans and frames) and is nothing a real
        // cell does.
        const auto due = wall_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t));
        const auto now = Clock::now();
        if (due > now)
          std::this_thread::sleep_until(due);
        else if (now - due > kMaxLag)
          wall_start += (now - due) - kMaxLag;
      }
      rosgraph_msgs::ClockPtr clock(new rosgraph_msgs::Clock);
      clock->clock = stamp(t);
      clock_pub_.publish(clock);
      {
        std::lock_guard<std::mutex> lock(sim_mutex_);
        // Ground-truth images cost two copies a frame: make them only for a listener.
        bool wanted = false;
        for (const auto& c : camera_pubs_)
        {
          const bool truth = c.second.labels.getNumSubscribers() > 0 || c.second.ideal.getNumSubscribers() > 0;
          wanted = wanted || truth;
          // A real camera costs the cell's computer nothing; a simulated one costs a render and
          // its noise, which only a listener is worth.
          sim_->setCameraRendered(c.first, truth || c.second.image.getNumSubscribers() > 0 ||
                                               c.second.info.getNumSubscribers() > 0);
        }
        sim_->setGroundTruthImages(wanted);
        out = sim_->step();
      }
      publish(out);
      if (out.robot_status)
        updatePart(out.time_s);
      publishProgramStatus(out.time_s);

      const auto now = Clock::now();
      const double wall = std::chrono::duration<double>(now - last_status).count();
      if (wall >= status_period_s_ || out.finished)
      {
        rtf = wall > 0.0 ? (out.time_s - last_status_sim) / wall : rtf;
        last_status = now;
        last_status_sim = out.time_s;
        publishStatus(out, rtf);
      }
      if (lockstep_ && (!out.depth_frames.empty() || !out.scans.empty()))
        waitForAcks(out.time_s);
      if (out.finished)
      {
        const double total = std::chrono::duration<double>(Clock::now() - run_start).count();
        {
          std::lock_guard<std::mutex> lock(sim_mutex_);
          const SimulatorProfile& p = sim_->profile();
          NODELET_INFO("simulator: scenario '%s' finished at t = %.2f s after %.2f s wall (real-time factor %.2f); "
                       "%zu depth frames rendered (render %.2f ms, noise %.2f ms each), %zu scans",
                       sim_->scenario().name.c_str(), out.time_s, total, total > 0 ? out.time_s / total : 0.0, p.renders,
                       p.renders ? 1e3 * p.render_s / p.renders : 0.0, p.renders ? 1e3 * p.noise_s / p.renders : 0.0, p.scans);
        }
        std_msgs::BoolPtr done(new std_msgs::Bool);
        done->data = true;
        finished_pub_.publish(done);
        if (exit_at_end_)
        {
          ros::WallDuration(0.5).sleep();  // let the last messages and the latched flag go out
          ros::requestShutdown();
        }
        break;
      }
    }
  }

  // Lockstep: wait until every acknowledgement topic has reached `t`. No timeout ends the wait
  // (that would make the run depend on the load); a throttled warning says what is missing.
  void waitForAcks(double t)
  {
    if (acks_.empty())
      return;
    std::unique_lock<std::mutex> lock(ack_mutex_);
    const double wanted = stamp(t).toSec() - 1e-9;
    auto done = [&] {
      if (!running_ || !ros::ok())
        return true;
      for (const auto& a : acks_)
        if (a.second < wanted)
          return false;
      return true;
    };
    while (!acks_changed_.wait_for(lock, std::chrono::duration<double>(lockstep_timeout_s_), done))
      for (const auto& a : acks_)
        if (a.second < wanted)
          NODELET_WARN("lockstep: waiting %.0f s for '%s' to acknowledge t = %.3f", lockstep_timeout_s_, a.first.c_str(), t);
  }

  // Lockstep: before the first step, wait until every acknowledgement topic has a publisher and
  // the sensors' subscriptions have settled, so that its node sees the very first frames.
  void waitForAckPublishers()
  {
    if (acks_.empty())
      return;
    ros::NodeHandle& nh = getNodeHandle();
    std::vector<ros::Subscriber> probes;  // the speed command answers on its telegram channel
    for (const auto& a : acks_)
      probes.push_back(nh.subscribe<topic_tools::ShapeShifter>(
          a.first == speed_topic_ ? speed_rx_.topic() : a.first, 1, boost::function<void(const topic_tools::ShapeShifter::ConstPtr&)>([](const topic_tools::ShapeShifter::ConstPtr&) {})));
    ros::WallTime next_warning = ros::WallTime::now() + ros::WallDuration(lockstep_timeout_s_);
    while (running_ && ros::ok())
    {
      bool all = true;
      for (const auto& p : probes)
        all = all && p.getNumPublishers() > 0;
      if (all)
        break;
      if (ros::WallTime::now() > next_warning)
      {
        NODELET_WARN("lockstep: waiting for publishers of the acknowledgement topics");
        next_warning = ros::WallTime::now() + ros::WallDuration(lockstep_timeout_s_);
      }
      ros::WallDuration(0.05).sleep();
    }
    // Their subscriptions to the sensors connect over TCP, which may take more than a moment on
    // a loaded machine: a first frame sent before would be lost, and the lockstep would wait for
    // its answer forever. Wait until the sensors' subscriber counts have been steady for 1 s.
    auto sensor_subscribers = [this] {
      std::size_t n = joint_pub_.getNumSubscribers() + door_joint_pub_.getNumSubscribers();
      for (const auto& c : camera_pubs_)
        n += c.second.image.getNumSubscribers() + c.second.info.getNumSubscribers();
      for (const auto& s : scan_pubs_)
        n += s.second.getNumSubscribers();
      return n;
    };
    std::size_t last = sensor_subscribers();
    ros::WallTime steady_since = ros::WallTime::now();
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(lockstep_timeout_s_);
    while (running_ && ros::ok() && ros::WallTime::now() - steady_since < ros::WallDuration(1.0) && ros::WallTime::now() < give_up)
    {
      ros::WallDuration(0.05).sleep();
      const std::size_t n = sensor_subscribers();
      if (n != last)
      {
        last = n;
        steady_since = ros::WallTime::now();
      }
    }
  }

  void publish(const StepOutputs& out)
  {
    for (const auto& js : out.joint_states)
    {
      sensor_msgs::JointStatePtr msg(new sensor_msgs::JointState);
      msg->header.stamp = stamp(js.stamp_s);
      msg->name = js.names;
      msg->position = js.positions;
      // The door PLC's message (the split joint states: the doors only) on its own topic.
      const bool doors = drivers_layout_ && !js.names.empty() && js.names.front() != robotAxisNames().front();
      (doors ? door_joint_pub_ : joint_pub_).publish(msg);
    }
    if (out.robot_status)
    {
      const JointStateSample& js = *out.robot_status;
      cell_msgs::RobotStatusPtr status(new cell_msgs::RobotStatus);
      status->header.stamp = stamp(js.stamp_s);
      const ControllerState& c = js.controller;
      status->state = robotState(c.mode);
      status->tcp_speed_mm_s = c.tcp_speed_mm_s;
      status->target_speed_mm_s = c.target_speed_mm_s;
      status->programmed_speed_mm_s = c.programmed_speed_mm_s;
      {
        std::lock_guard<std::mutex> lock(sim_mutex_);
        status->scaling = sim_->controller().effectiveRequest().scaling;
        status->speed_limit_mm_s = sim_->controller().effectiveRequest().speed_limit_mm_s;
      }
      status->motors_on = c.motors_on;
      status->brakes_engaged = c.brakes_engaged;
      status->tool = js.tool;
      status->segment = static_cast<uint32_t>(c.path.segment);
      status->path_position_m = c.path.distance_m;
      {
        std::lock_guard<std::mutex> lock(sim_mutex_);
        status->safety_link_ok = sim_->safetyLinkOk();
        status->acknowledgement_needed = sim_->acknowledgementNeeded();
      }
      // The safety PLC's safe I/O image: what SafeMove is doing (the controller's mode is the
      // emulation's SafeMove state, the effective request its safe speed limit).
      cell_msgs::SafeIOPtr safe_io(new cell_msgs::SafeIO);
      safe_io->header.stamp = status->header.stamp;
      safe_io->protective_stop = status->state == cell_msgs::RobotStatus::STATE_PROTECTIVE_STOP;
      safe_io->emergency_stop = status->state == cell_msgs::RobotStatus::STATE_EMERGENCY_STOP;
      safe_io->speed_limit_active = status->speed_limit_mm_s > 0.0;
      safe_io->speed_limit_mm_s = status->speed_limit_mm_s;
      safe_io->reset_needed = safe_io->emergency_stop || status->acknowledgement_needed;
      status_pub_.publish(status);
      safe_io_pub_.publish(safe_io);
      last_robot_ = c;
    }
    for (const auto& frame : out.depth_frames)
      publishDepth(frame);
    for (const auto& scan : out.scans)
      publishScan(scan);
    if (out.cell_io)
    {
      cell_msgs::CellIOPtr io(new cell_msgs::CellIO);
      const auto& s = *out.cell_io;
      io->header.stamp = stamp(s.stamp_s);
      io->door_names = s.door_names;
      io->door_positions = s.door_positions;
      io->door_closed.assign(s.door_closed.begin(), s.door_closed.end());
      io->tool_names = s.tool_names;
      io->tool_parked.assign(s.tool_parked.begin(), s.tool_parked.end());
      io->mounted_tool = s.mounted_tool;
      io->spindle_running = s.spindle_running;
      io->emergency_stop_pressed = s.emergency_stop_pressed;
      io_pub_.publish(io);
      last_io_ = s;
    }
    if (out.distance_truth)
      publishDistanceTruth(*out.distance_truth);
    if (out.people_truth)
      publishPeopleTruth(*out.people_truth);
  }

  void publishDepth(const DepthFrame& frame)
  {
    const auto& pubs = camera_pubs_.at(frame.camera);
    const auto& config = camera_configs_.at(frame.camera);
    // A driver that stamps on reception stamps later than the exposure (without the delay itself:
    // the frame is sent at once); kinect2_bridge names the frame <base>_ir_optical_frame.
    const ros::Time t = stamp(frame.stamp_s + camera_stamp_offset_s_);
    const std::string optical = frame.camera + (drivers_layout_ ? "_ir_optical_frame" : "_depth_optical_frame");

    sensor_msgs::ImagePtr image(new sensor_msgs::Image);
    fillImage(*image, frame.image, frame.image.type() == CV_16UC1 ? "16UC1" : "32FC1", t, optical);
    sensor_msgs::CameraInfoPtr info(new sensor_msgs::CameraInfo);
    info->header = image->header;
    info->width = static_cast<uint32_t>(config.intrinsics.width);
    info->height = static_cast<uint32_t>(config.intrinsics.height);
    info->distortion_model = "plumb_bob";
    // kinect2_bridge's sd/camera_info serves the raw and the rectified image alike: it carries
    // the IR lens' distortion (a Kinect V2's typical D); the rectified image follows P.
    if (drivers_layout_)
      info->D = { 0.0905, -0.2669, 0.0, 0.0, 0.0955 };
    else
      info->D.assign(5, 0.0);
    info->K = { config.intrinsics.fx, 0, config.intrinsics.cx, 0, config.intrinsics.fy, config.intrinsics.cy, 0, 0, 1 };
    info->R = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    info->P = { config.intrinsics.fx, 0, config.intrinsics.cx, 0, 0, config.intrinsics.fy, config.intrinsics.cy, 0, 0, 0, 1, 0 };
    pubs.info.publish(info);
    pubs.image.publish(image);
    // Ground-truth images are for evaluation only: made when someone listens.
    if (pubs.labels.getNumSubscribers() > 0 && !frame.labels.empty())
    {
      sensor_msgs::ImagePtr labels(new sensor_msgs::Image);
      fillImage(*labels, frame.labels, "16UC1", t, optical);
      pubs.labels.publish(labels);
    }
    if (pubs.ideal.getNumSubscribers() > 0 && !frame.ideal_m.empty())
    {
      sensor_msgs::ImagePtr ideal(new sensor_msgs::Image);
      fillImage(*ideal, frame.ideal_m, "32FC1", t, optical);
      pubs.ideal.publish(ideal);
    }
  }

  static void fillImage(sensor_msgs::Image& msg, const cv::Mat& m, const char* encoding, const ros::Time& t,
                        const std::string& frame)
  {
    msg.header.stamp = t;
    msg.header.frame_id = frame;
    msg.height = static_cast<uint32_t>(m.rows);
    msg.width = static_cast<uint32_t>(m.cols);
    msg.encoding = encoding;
    msg.is_bigendian = 0;
    msg.step = static_cast<uint32_t>(m.cols * m.elemSize());
    msg.data.resize(static_cast<std::size_t>(msg.step) * msg.height);
    for (int r = 0; r < m.rows; ++r)
      std::memcpy(&msg.data[static_cast<std::size_t>(r) * msg.step], m.ptr(r), msg.step);
  }

  void publishScan(const ScanFrame& scan)
  {
    const auto& config = scanner_configs_.at(scan.scanner);
    sensor_msgs::LaserScanPtr msg(new sensor_msgs::LaserScan);
    msg->header.stamp = stamp(scan.stamp_s);
    msg->header.frame_id = scan.scanner + (drivers_layout_ ? "_scan" : "_link");
    msg->angle_min = static_cast<float>(config.angle_min);
    msg->angle_max = static_cast<float>(config.angle_min + config.angle_increment * (scan.ranges.size() - 1));
    msg->angle_increment = static_cast<float>(config.angle_increment);
    msg->scan_time = static_cast<float>(1.0 / config.rate_hz);
    msg->time_increment = 0.0f;  // the simulated sweep is instantaneous
    msg->range_min = static_cast<float>(config.range_min_m);
    msg->range_max = static_cast<float>(config.range_max_m);
    msg->ranges = scan.ranges;
    scan_pubs_.at(scan.scanner).publish(msg);
  }

  void publishDistanceTruth(const GroundTruthSample& g)
  {
    cell_msgs::HumanRobotDistancePtr msg(new cell_msgs::HumanRobotDistance);
    msg->header.stamp = stamp(g.stamp_s);
    msg->header.frame_id = "cell";
    msg->min_distance_m = g.min_distance_m;
    msg->closest_person = g.closest_person;
    for (const auto& p : g.people)
    {
      cell_msgs::PersonDistance d;
      d.person = p.name;
      d.distance_m = p.distance.distance_m;
      d.robot_point = point(p.distance.robot_point);
      d.person_point = point(p.distance.person_point);
      d.robot_link = p.distance.robot_link;
      d.person_part = p.distance.person_part;
      msg->people.push_back(d);
    }
    distance_truth_pub_.publish(msg);
    last_truth_ = g;
  }

  void publishPeopleTruth(const GroundTruthSample& g)
  {
    cell_msgs::PersonArrayPtr msg(new cell_msgs::PersonArray);
    msg->header.stamp = stamp(g.stamp_s);
    msg->header.frame_id = "cell";
    for (const auto& p : g.people)
    {
      cell_msgs::PersonState s;
      s.name = p.name;
      s.position = point(Eigen::Vector3d(p.instant.body.position_xy.x(), p.instant.body.position_xy.y(), 0.0));
      s.heading_rad = p.instant.body.heading_rad;
      s.inside_cabin = p.inside_cabin;
      s.activity = p.instant.activity;
      if (p.instant.present)
        for (std::size_t j = 0; j < p.skeleton.size(); ++j)
        {
          s.joint_names.push_back(human_model::jointName(static_cast<human_model::Joint>(j)));
          s.joints.push_back(point(p.skeleton[j]));
          s.joint_confidences.push_back(1.0);
        }
      s.left_hand = p.instant.body.left_hand == human_model::HandState::Open ? cell_msgs::PersonState::HAND_OPEN
                                                                              : cell_msgs::PersonState::HAND_CLOSED;
      s.right_hand = p.instant.body.right_hand == human_model::HandState::Open ? cell_msgs::PersonState::HAND_OPEN
                                                                                : cell_msgs::PersonState::HAND_CLOSED;
      s.left_hand_confidence = s.right_hand_confidence = 1.0;
      s.left_hand_raised = p.instant.body.raise_left;
      s.right_hand_raised = p.instant.body.raise_right;
      msg->people.push_back(s);
    }
    people_truth_pub_.publish(msg);
    if (people_markers_pub_.getNumSubscribers() > 0)
      publishPeopleMarkers(g, msg->header);
  }

  // Skeletons for rviz: bones as lines, joints as spheres; red inside the cabin, green outside.
  void publishPeopleMarkers(const GroundTruthSample& g, const std_msgs::Header& header)
  {
    using J = human_model::Joint;
    static const std::pair<J, J> bones[] = {
      { J::Head, J::Neck },          { J::Neck, J::ShoulderLeft },     { J::Neck, J::ShoulderRight },
      { J::ShoulderLeft, J::ElbowLeft }, { J::ShoulderRight, J::ElbowRight }, { J::ElbowLeft, J::WristLeft },
      { J::ElbowRight, J::WristRight }, { J::WristLeft, J::HandLeft },  { J::WristRight, J::HandRight },
      { J::Neck, J::SpineMid },      { J::SpineMid, J::Pelvis },       { J::Pelvis, J::HipLeft },
      { J::Pelvis, J::HipRight },    { J::HipLeft, J::KneeLeft },      { J::HipRight, J::KneeRight },
      { J::KneeLeft, J::AnkleLeft }, { J::KneeRight, J::AnkleRight },  { J::AnkleLeft, J::FootLeft },
      { J::AnkleRight, J::FootRight },
    };
    visualization_msgs::MarkerArrayPtr markers(new visualization_msgs::MarkerArray);
    for (std::size_t i = 0; i < g.people.size(); ++i)
    {
      const auto& p = g.people[i];
      visualization_msgs::Marker lines, joints;
      lines.header = joints.header = header;
      lines.ns = "skeleton";
      joints.ns = "joints";
      lines.id = joints.id = static_cast<int>(i);
      lines.type = visualization_msgs::Marker::LINE_LIST;
      joints.type = visualization_msgs::Marker::SPHERE_LIST;
      lines.action = joints.action = p.instant.present ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
      lines.pose.orientation.w = joints.pose.orientation.w = 1.0;
      lines.scale.x = 0.03;
      joints.scale.x = joints.scale.y = joints.scale.z = 0.06;
      lines.color.a = joints.color.a = 1.0;
      lines.color.r = joints.color.r = p.inside_cabin ? 1.0f : 0.2f;
      lines.color.g = joints.color.g = p.inside_cabin ? 0.2f : 0.9f;
      lines.color.b = joints.color.b = 0.2f;
      lines.lifetime = joints.lifetime = ros::Duration(0.5);
      if (p.instant.present)
      {
        for (const auto& bone : bones)
        {
          lines.points.push_back(point(p.skeleton[static_cast<std::size_t>(bone.first)]));
          lines.points.push_back(point(p.skeleton[static_cast<std::size_t>(bone.second)]));
        }
        for (const auto& j : p.skeleton)
          joints.points.push_back(point(j));
      }
      markers->markers.push_back(lines);
      markers->markers.push_back(joints);
    }
    people_markers_pub_.publish(markers);
  }

  void publishStatus(const StepOutputs& out, double rtf)
  {
    std::vector<std::string> faults;
    {
      std::lock_guard<std::mutex> lock(sim_mutex_);
      faults = sim_->activeFaults();
    }
    cell_msgs::SimStatusPtr status(new cell_msgs::SimStatus);
    status->header.stamp = stamp(out.time_s);
    status->scenario = sim_->scenario().name;
    status->sim_time_s = out.time_s;
    status->duration_s = sim_->scenario().duration_s;
    status->real_time_factor = rtf;
    status->lockstep = lockstep_;
    status->finished = out.finished;
    status->active_faults = faults;
    {
      std::lock_guard<std::mutex> lock(link_mutex_);
      for (const auto& [verdict, n] : verdicts_)
      {
        status->telegram_verdicts.push_back(verdict);
        status->telegram_counts.push_back(n);
      }
    }
    {
      std::lock_guard<std::mutex> lock(sim_mutex_);
      status->safety_link_ok = sim_->safetyLinkOk();
      status->acknowledgement_needed = sim_->acknowledgementNeeded();
    }
    sim_status_pub_.publish(status);

    // The one-line status for a person watching the run.
    std::string doors;
    for (std::size_t i = 0; i < last_io_.door_names.size(); ++i)
      doors += std::string(doors.empty() ? "" : " ") + last_io_.door_names[i] + "=" + (last_io_.door_closed[i] ? "closed" : "open");
    int inside = 0;
    for (const auto& p : last_truth_.people)
      inside += p.inside_cabin ? 1 : 0;
    std::string faults_text;
    for (const auto& f : faults)
      faults_text += (faults_text.empty() ? "" : ",") + f;
    char line[768];
    std::snprintf(line, sizeof(line),
                  "[sim %6.1f/%.0f s rtf %.2f] robot %s %5.1f mm/s%s | %s | people inside %d, true d_min %s%s | faults %s",
                  out.time_s, sim_->scenario().duration_s, rtf, robotStateName(last_robot_.mode), last_robot_.tcp_speed_mm_s,
                  last_robot_.motors_on ? "" : " (motors off)", doors.c_str(), inside,
                  std::isfinite(last_truth_.min_distance_m) ? (std::to_string(last_truth_.min_distance_m).substr(0, 5) + " m").c_str() : "-",
                  last_truth_.closest_person.empty() ? "" : (" (" + last_truth_.closest_person + ")").c_str(),
                  faults_text.empty() ? "none" : faults_text.c_str());
    NODELET_INFO("%s", line);
  }

  struct CameraPubs
  {
    ros::Publisher image, info, labels, ideal;
  };

  std::unique_ptr<CellSimulator> sim_;
  std::mutex sim_mutex_;
  std::thread thread_;
  int nice_ = 10;
  std::atomic<bool> running_{ false };
  bool realtime_ = true, lockstep_ = false, exit_at_end_ = true, robot_without_safety_ = false, split_joint_states_ = false;
  bool static_background_ = true;
  double door_joint_rate_hz_ = 10.0;
  double lockstep_timeout_s_ = 10.0, clock_start_s_ = 1000.0, status_period_s_ = 1.0;

  ros::Publisher door_joint_pub_;
  bool drivers_layout_ = false;
  double camera_stamp_offset_s_ = 0.0;
  ros::Publisher clock_pub_, joint_pub_, status_pub_, io_pub_, distance_truth_pub_, people_truth_pub_, people_markers_pub_,
      sim_status_pub_, finished_pub_, safe_io_pub_;
  std::map<std::string, CameraPubs> camera_pubs_;
  std::map<std::string, CameraConfig> camera_configs_;
  std::map<std::string, ros::Publisher> scan_pubs_;
  std::map<std::string, ScannerConfig> scanner_configs_;
  ros::Subscriber door_sub_, estop_sub_;
  safety_channel::OwnCallbackThread link_thread_;  // before the receivers it serves: it outlives them
  safety_channel::TelegramSubscriber<cell_msgs::SpeedCommand> speed_rx_;
  safety_channel::TelegramSubscriber<cell_msgs::SafetyRequest> request_rx_;
  safety_channel::TelegramSubscriber<cell_msgs::RobotProgramCommand> program_rx_;
  ros::Publisher program_status_pub_, qa_pub_;
  std::optional<cell_process::SimulatedPart> part_;
  std::string part_name_;
  std::uint32_t part_program_ = 0;
  bool part_program_open_ = false;
  NicedWorker part_worker_, builder_;
  ProgramStatus last_program_;
  double last_program_status_s_ = -1.0;
  std::atomic<bool> program_status_due_{ true };
  std::string published_tool_;
  std::mutex link_mutex_;
  std::map<std::string, std::uint64_t> verdicts_;  ///< telegrams per verdict, both channels
  std::vector<ros::Subscriber> ack_subs_;
  std::map<std::string, double> acks_;  ///< resolved topic -> newest acknowledged stamp (s)
  std::string speed_topic_;
  std::string speed_source_;  ///< names the topic in the log
  std::mutex ack_mutex_;
  std::condition_variable acks_changed_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;

  // Last values, for the status line (touched by the simulation thread only).
  ControllerState last_robot_;
  CellIOSample last_io_;
  GroundTruthSample last_truth_;
};

}  // namespace cell_sim

PLUGINLIB_EXPORT_CLASS(cell_sim::Simulator, nodelet::Nodelet)
