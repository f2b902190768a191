// SafetyManager: the cell's Safety PLC and SafeMove logic (paper sections 2, 3.1, 4, 6.3), a thin
// layer over safety_manager::SafetyLogic.
//
// Subscribes: depth_safety/distance (cell_msgs/FusedDistance), scanner_zones/state
//             (cell_msgs/ScannerZones), cell/io, joint_states, safety/command
//             (cell_msgs/SafetyCommand, only from the nodes in ~command_publishers),
//             safety/set_phase (std_msgs/String, same publishers).
// Publishes:  safety/speed_command (cell_msgs/SpeedCommand) on every distance and scanner
//             update and at ~rate_hz from a steady timer; safety/state (cell_msgs/SafetyState);
//             safety/events (cell_msgs/SafetyEvent) and the same lines appended to
//             ~event_log_file; safety/phase (std_msgs/String, latched, for the scanner zones);
//             /diagnostics.
// Service:    safety/reset (std_srvs/Trigger): accepted only with the cell clear and every fault
//             gone; then the robot's own reset (robot/reset) is called, and a start is needed.
// Every input is subscribed at start (never lazily); a bad parameter refuses to start, naming it.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CellIO.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/SafetyCommand.h>
#include <cell_msgs/SafetyEvent.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/ScannerZones.h>
#include <cell_msgs/SpeedCommand.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>

#include <algorithm>
#include <fstream>
#include <mutex>

#include "safety_manager/safety_logic.h"

namespace safety_manager
{

class SafetyManagerNodelet : public nodelet::Nodelet
{
private:
  [[noreturn]] void fail(const std::string& why)
  {
    NODELET_FATAL("%s: %s", getName().c_str(), why.c_str());
    throw std::runtime_error(why);
  }

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    SafetyConfig c;
    pnh.param("d_min_m", c.d_min_m, c.d_min_m);
    pnh.param("d_max_m", c.d_max_m, c.d_max_m);
    pnh.param("hysteresis_m", c.hysteresis_m, c.hysteresis_m);
    pnh.param("resume_dwell_s", c.resume_dwell_s, c.resume_dwell_s);
    pnh.param("continuous_scaling", c.continuous_scaling, c.continuous_scaling);
    pnh.param("v_slow_mm_s", c.v_slow_mm_s, c.v_slow_mm_s);
    pnh.param("collaborative_cap_mm_s", c.collaborative_cap_mm_s, c.collaborative_cap_mm_s);
    pnh.param("motion_at_start", c.motion_at_start, c.motion_at_start);
    pnh.param("start_settle_s", c.start_settle_s, c.start_settle_s);
    pnh.param("fault_clear_s", c.fault_clear_s, c.fault_clear_s);
    pnh.param("inputs/distance/max_age_s", c.distance.max_age_s, c.distance.max_age_s);
    pnh.param("inputs/scanners/max_age_s", c.scanners.max_age_s, c.scanners.max_age_s);
    pnh.param("inputs/cell_io/max_age_s", c.cell_io.max_age_s, c.cell_io.max_age_s);
    pnh.param("inputs/joint_states/max_age_s", c.joint_states.max_age_s, c.joint_states.max_age_s);
    std::string phase;
    pnh.param<std::string>("initial_phase", phase, "");
    pnh.param("command_publishers", command_publishers_, command_publishers_);
    pnh.param<std::string>("event_log_file", event_log_file_, "");
    double rate = 100.0;
    pnh.param("rate_hz", rate, rate);
    if (!(rate >= 10.0 && rate <= 1000.0))
      fail("parameter ~rate_hz must be in [10, 1000] (the robot stops without commands every 0.5 s)");
    if (!phase.empty() && parsePhase(phase) == Phase::Unknown)
      fail("parameter ~initial_phase: '" + phase + "' is not one of SO, QA, AF, FP, MF");
    try
    {
      logic_ = std::make_unique<SafetyLogic>(c);
    }
    catch (const std::invalid_argument& e)
    {
      fail(std::string("parameter ~") + e.what());
    }
    if (!event_log_file_.empty())
    {
      log_.open(event_log_file_, std::ios::app);
      if (!log_)
        fail("parameter ~event_log_file: cannot write '" + event_log_file_ + "'");
    }
    speed_pub_ = nh.advertise<cell_msgs::SpeedCommand>("safety/speed_command", 20);
    state_pub_ = nh.advertise<cell_msgs::SafetyState>("safety/state", 20);
    events_pub_ = nh.advertise<cell_msgs::SafetyEvent>("safety/events", 100);
    phase_pub_ = nh.advertise<std_msgs::String>("safety/phase", 1, true);
    logic_->setPhase(parsePhase(phase), ros::SteadyTime::now().toSec());
    publishPhase();
    robot_reset_ = nh.serviceClient<std_srvs::Trigger>("robot/reset");
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
    updater_->setHardwareID("safety manager");
    updater_->add("safety manager", this, &SafetyManagerNodelet::diagnose);
    timer_ = nh.createWallTimer(ros::WallDuration(1.0 / rate), [this](const ros::WallTimerEvent&) {
      std::lock_guard<std::mutex> lock(mutex_);
      decide();
    });
    diagnostics_timer_ = nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_->force_update(); });
    // Subscriptions last, under the lock: their callbacks start on the manager's workers at once
    // and must find everything above in place.
    std::lock_guard<std::mutex> lock(mutex_);
    distance_sub_ = nh.subscribe("depth_safety/distance", 20, &SafetyManagerNodelet::onDistance, this,
                                 ros::TransportHints().tcpNoDelay());
    scanners_sub_ = nh.subscribe("scanner_zones/state", 20, &SafetyManagerNodelet::onScanners, this,
                                 ros::TransportHints().tcpNoDelay());
    io_sub_ = nh.subscribe("cell/io", 10, &SafetyManagerNodelet::onCellIO, this);
    joints_sub_ = nh.subscribe("joint_states", 50, &SafetyManagerNodelet::onJointState, this);
    command_sub_ = nh.subscribe("safety/command", 20, &SafetyManagerNodelet::onCommand, this);
    set_phase_sub_ = nh.subscribe("safety/set_phase", 5, &SafetyManagerNodelet::onSetPhase, this);
    reset_srv_ = nh.advertiseService("safety/reset", &SafetyManagerNodelet::onReset, this);
    NODELET_INFO("safety manager: d_min %.3f m, d_max %.3f m, %s, %zu command publishers", c.d_min_m, c.d_max_m,
                 c.continuous_scaling ? "eq. 10 scaling" : "constant v_slow", command_publishers_.size());
  }

  void onDistance(const cell_msgs::FusedDistanceConstPtr& m)
  {
    DistanceInput d;
    d.stamp_s = m->header.stamp.toSec();
    d.valid = m->valid;
    d.distance_m = m->distance_m;
    d.alpha = m->alpha;
    d.discontinuity = m->discontinuity;
    d.reasons = m->reasons;
    if (!m->discontinuity_reason.empty())
      d.reasons.push_back(m->discontinuity_reason);
    std::lock_guard<std::mutex> lock(mutex_);
    logic_->onDistance(d, ros::SteadyTime::now().toSec());
    decide();  // at once: the latency from the distance to the command is the frame's, not the timer's
  }

  void onScanners(const cell_msgs::ScannerZonesConstPtr& m)
  {
    ScannerInput s;
    s.ok = m->ok;
    s.persons_in_cabin = m->persons_in_cabin;
    s.protective_intruded = m->protective_intruded;
    s.reasons = m->reasons;
    std::lock_guard<std::mutex> lock(mutex_);
    logic_->onScanners(s, ros::SteadyTime::now().toSec());
    decide();
  }

  void onCellIO(const cell_msgs::CellIOConstPtr& m)
  {
    CellInput c;
    c.all_doors_closed = !m->door_closed.empty() && std::all_of(m->door_closed.begin(), m->door_closed.end(), [](bool b) { return b; });
    c.spindle_running = m->spindle_running;
    c.emergency_stop_pressed = m->emergency_stop_pressed;
    std::lock_guard<std::mutex> lock(mutex_);
    logic_->onCell(c, ros::SteadyTime::now().toSec());
  }

  void onJointState(const sensor_msgs::JointStateConstPtr& m)
  {
    bool finite = m->name.size() == m->position.size();
    for (const double p : m->position)
      finite = finite && std::isfinite(p);
    std::lock_guard<std::mutex> lock(mutex_);
    if (finite)
      logic_->onJointStates(ros::SteadyTime::now().toSec());  // a malformed one does not keep the watchdog alive
    else
      NODELET_ERROR_THROTTLE(1.0, "safety manager: malformed joint state ignored");
  }

  // Caller holds mutex_.
  bool fromAllowed(const std::string& publisher, const char* what)
  {
    if (std::find(command_publishers_.begin(), command_publishers_.end(), publisher) != command_publishers_.end())
      return true;
    NODELET_WARN_THROTTLE(1.0, "safety manager: %s from '%s' rejected: not in ~command_publishers", what, publisher.c_str());
    record({ ros::SteadyTime::now().toSec(), "", "", std::string(what) + " from '" + publisher + "' rejected: not a configured publisher" });
    return false;
  }

  void onCommand(const ros::MessageEvent<const cell_msgs::SafetyCommand>& event)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!fromAllowed(event.getPublisherName(), "command"))
      return;
    const cell_msgs::SafetyCommand& m = *event.getMessage();
    if (m.command > cell_msgs::SafetyCommand::REQUEST_ENTER)
    {
      record({ ros::SteadyTime::now().toSec(), "", "", "command " + std::to_string(m.command) + " unknown: ignored" });
      return;
    }
    std::string why;
    if (!logic_->onCommand(static_cast<Command>(m.command), ros::SteadyTime::now().toSec(), &why))
      NODELET_WARN("safety manager: command '%s' refused: %s", commandName(static_cast<Command>(m.command)), why.c_str());
    decide();
  }

  void onSetPhase(const ros::MessageEvent<const std_msgs::String>& event)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!fromAllowed(event.getPublisherName(), "phase"))
      return;
    const Phase phase = parsePhase(event.getMessage()->data);
    if (phase == Phase::Unknown)
    {
      record({ ros::SteadyTime::now().toSec(), "", "", "phase '" + event.getMessage()->data + "' unknown: ignored" });
      return;
    }
    logic_->setPhase(phase, ros::SteadyTime::now().toSec());
    publishPhase();
    decide();
  }

  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      std::string why;
      res.success = logic_->requestReset(ros::SteadyTime::now().toSec(), &why);
      res.message = res.success ? "reset: permission restored; a start command is needed to move" : "reset refused: " + why;
      decide();
    }
    if (res.success && robot_reset_.exists())
    {
      std_srvs::Trigger robot;
      robot_reset_.call(robot);  // the controller's own latch (SafeMove's Safe Stand Still)
    }
    return true;
  }

  void publishPhase()
  {
    std_msgs::StringPtr m(new std_msgs::String);
    m->data = logic_->phase() == Phase::Unknown ? "" : phaseName(logic_->phase());
    phase_pub_.publish(m);
  }

  void record(const Event& e)
  {
    cell_msgs::SafetyEventPtr m(new cell_msgs::SafetyEvent);
    m->header.stamp = ros::Time::now();
    m->from = e.from;
    m->to = e.to;
    m->cause = e.cause;
    if (log_)
      log_ << m->header.stamp << " " << (e.from.empty() ? "-" : e.from) << " -> " << (e.to.empty() ? "-" : e.to) << ": " << e.cause
           << std::endl;
    if (!e.to.empty())
      NODELET_INFO("safety: %s -> %s (%s)", e.from.empty() ? "-" : e.from.c_str(), e.to.c_str(), e.cause.c_str());
    events_pub_.publish(m);
  }

  // Caller holds mutex_.
  void decide()
  {
    const Decision d = logic_->evaluate(ros::SteadyTime::now().toSec());
    last_ = d;
    for (const Event& e : logic_->takeEvents())
      record(e);
    const ros::Time stamp = ros::Time::now();
    cell_msgs::SpeedCommandPtr cmd(new cell_msgs::SpeedCommand);
    cmd->header.stamp = stamp;
    cmd->mode = d.mode == Decision::Mode::Run              ? cell_msgs::SpeedCommand::MODE_RUN
                : d.mode == Decision::Mode::ProtectiveStop ? cell_msgs::SpeedCommand::MODE_PROTECTIVE_STOP
                                                           : cell_msgs::SpeedCommand::MODE_EMERGENCY_STOP;
    cmd->scaling = d.scaling;
    cmd->speed_limit_active = d.limit_active;
    cmd->speed_limit_mm_s = d.limit_mm_s;
    cmd->reason = d.state + ": " + d.rule;
    cell_msgs::SafetyStatePtr state(new cell_msgs::SafetyState);
    state->header.stamp = stamp;
    state->state = d.state;
    state->mode = cmd->mode;
    state->rule = d.rule;
    state->reasons = d.reasons;
    state->scaling = d.scaling;
    state->speed_limit_active = d.limit_active;
    state->speed_limit_mm_s = d.limit_mm_s;
    state->spindle_allowed = d.spindle_allowed;
    state->reset_needed = d.reset_needed;
    state->phase = phaseName(logic_->phase());
    state->communication_active = logic_->communicationActive();
    state->enter_requested = logic_->enterRequested();
    speed_pub_.publish(cmd);  // last touch of each: they belong to the subscribers now
    state_pub_.publish(state);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string summary = last_.state + ": " + last_.rule;
    const bool stopped = last_.mode != Decision::Mode::Run;
    status.summary(last_.mode == Decision::Mode::EmergencyStop ? diagnostic_msgs::DiagnosticStatus::ERROR
                   : stopped                                 ? diagnostic_msgs::DiagnosticStatus::WARN
                                                             : diagnostic_msgs::DiagnosticStatus::OK,
                   summary);
    status.add("phase", phaseName(logic_->phase()));
    status.add("speed limit (mm/s)", last_.limit_active ? last_.limit_mm_s : 0.0);
    status.add("spindle allowed", last_.spindle_allowed);
    for (std::size_t i = 0; i < last_.reasons.size(); ++i)
      status.add("reason " + std::to_string(i + 1), last_.reasons[i]);
  }

  std::unique_ptr<SafetyLogic> logic_;
  std::vector<std::string> command_publishers_;
  std::string event_log_file_;
  std::ofstream log_;
  ros::Publisher speed_pub_, state_pub_, events_pub_, phase_pub_;
  ros::Subscriber distance_sub_, scanners_sub_, io_sub_, joints_sub_, command_sub_, set_phase_sub_;
  ros::ServiceServer reset_srv_;
  ros::ServiceClient robot_reset_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer timer_, diagnostics_timer_;
  std::mutex mutex_;
  Decision last_;
};

}  // namespace safety_manager

PLUGINLIB_EXPORT_CLASS(safety_manager::SafetyManagerNodelet, nodelet::Nodelet)
