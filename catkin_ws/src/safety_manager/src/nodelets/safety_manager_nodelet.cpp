// SafetyManager: the cell's Safety PLC and SafeMove logic (paper sections 2, 3.1, 4, 6.3), a thin
// layer over safety_manager::SafetyLogic.
//
// The safety decisions and the inputs they rest on travel on the black channel (safety_channel:
// consecutive numbers, sender identity, steady timestamps, HMAC-SHA256 with the cell's key, bound
// to the receiver's challenge); ROS 1 cannot tell who published a message, the key can.
// Receives (telegrams): depth_safety/distance_telegram (cell_msgs/FusedDistance, from
//             ~distance_senders), scanner_zones/state_telegram (cell_msgs/ScannerZones,
//             ~scanner_senders), safety/command_telegram (cell_msgs/SafetyCommand,
//             ~command_senders), safety/request_telegram (cell_msgs/SafetyRequest: reset, phase;
//             ~request_senders).
//             Plain: cell/io, joint_states (the sensors' own topics: validated, watched).
// Sends (telegrams): safety/speed_telegram (cell_msgs/SpeedCommand, to ~controller) on every
//             distance and scanner update and at ~rate_hz from a steady timer;
//             robot/request_telegram (cell_msgs/SafetyRequest RESET, to ~controller) after an
//             accepted reset; safety/phase_telegram (SET_PHASE, to ~phase_receiver) on a change
//             and every 0.5 s.
// Publishes (plain, for display, logs and tests; nothing obeys them): safety/speed_command,
//             safety/state, safety/events, safety/phase (latched), /diagnostics.
// Files:      ~state_file (the emergency-stop latch and a clean-shutdown mark, replaced atomically
//             on every change: a restart after an emergency stop needs a reset, and a restart
//             after a crash needs a start command); ~event_log_file (one line per event, written
//             by its own thread with an fsync per batch; a write error is a fault shown in
//             safety/state and /diagnostics).
// Every input is subscribed at start (never lazily); no exception leaves a callback; a bad or
// unknown parameter refuses to start, naming it.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CellIO.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/SafetyCommand.h>
#include <cell_msgs/SafetyEvent.h>
#include <cell_msgs/SafetyRequest.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/ScannerZones.h>
#include <cell_msgs/SpeedCommand.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <set>
#include <thread>

#include "safety_channel/ros_node.h"
#include "safety_channel/ros_channel.h"
#include "safety_channel/ros_params.h"
#include "safety_channel/ros_diagnostics.h"
#include "safety_manager/config.h"
#include "safety_manager/event_log.h"
#include "safety_manager/safety_logic.h"
#include "safety_manager/state_file.h"

namespace safety_manager
{

class SafetyManagerNodelet : public nodelet::Nodelet
{
public:
  ~SafetyManagerNodelet() override
  {
    own_.stop();  // no callback runs from here on
    {
      std::lock_guard<std::mutex> lock(persist_mutex_);
      persist_stop_ = true;
    }
    persist_wake_.notify_all();
    if (persister_.joinable())
      persister_.join();
    // An orderly end: the next start may honour motion_at_start (unless latched).
    if (state_file_ && logic_)
    {
      try
      {
        PersistedState s = logic_->persisted();
        s.clean_shutdown = true;
        state_file_->save(s);
      }
      catch (const std::exception& e)
      {
        ROS_ERROR("safety manager: %s", e.what());
      }
    }
  }

private:
  [[noreturn]] void fail(const std::string& why) { safety_channel::failStartup(getName(), why); }

  void onInit() override
  {
    // All of the safety manager's callbacks run on a thread of its own (started last, below).
    ros::NodeHandle nh = own_.handle(getNodeHandle());
    ros::NodeHandle pnh = own_.handle(getPrivateNodeHandle());
    SafetyManagerConfig m;
    std::string event_log_file, state_file;
    try
    {
      // Every key strictly: a misspelt one refuses to start, naming it.
      cell_model::ConfigReader r = safety_channel::privateConfig(pnh, getName());
      m = readSafetyManagerConfig(r);
      // Where things are kept, not how the cell decides: not part of the hash.
      pnh.param<std::string>("event_log_file", event_log_file, "");
      pnh.param<std::string>("state_file", state_file, "");
      r.check(!event_log_file.empty(),
              "parameter ~event_log_file is required (the safety events must be kept: cell.launch puts it in the cell's data folder)");
      r.check(!state_file.empty(), "parameter ~state_file is required (the emergency-stop latch must survive a restart)");
      safety_channel::finishConfig(r);
      config_hash_ = r.hash();
    }
    catch (const std::invalid_argument& e)
    {
      fail(e.what());
    }
    const SafetyConfig& c = m.rules;
    const std::string& phase = m.initial_phase;
    const std::string& controller = m.controller;
    const std::string& phase_receiver = m.phase_receiver;
    const double rate = m.rate_hz;
    const std::vector<std::string>& distance_senders = m.distance_senders;
    const std::vector<std::string>& scanner_senders = m.scanner_senders;
    const std::vector<std::string>& command_senders = m.command_senders;
    const std::vector<std::string>& request_senders = m.request_senders;
    safety_channel::Key key;
    try
    {
      key = safety_channel::loadKeyFromParam(pnh);
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }

    state_file_ = std::make_unique<StateFile>(state_file);
    std::optional<PersistedState> previous;
    try
    {
      previous = state_file_->load();
      logic_ = std::make_unique<SafetyLogic>(c, previous);
    }
    catch (const std::invalid_argument& e)
    {
      fail(std::string("parameter ~") + e.what());
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }
    try
    {
      state_file_->save(logic_->persisted());  // running: a crash from now on is an unclean end
    }
    catch (const std::exception& e)
    {
      fail("parameter ~state_file: " + std::string(e.what()));
    }
    persisted_ = logic_->persisted();
    persister_ = std::thread([this] { persistLoop(); });
    event_log_ = std::make_unique<EventLog>(event_log_file);
    if (!event_log_->status().ok)
      fail("parameter ~event_log_file: " + event_log_->status().error);

    speed_pub_ = nh.advertise<cell_msgs::SpeedCommand>("safety/speed_command", 20);
    state_pub_ = nh.advertise<cell_msgs::SafetyState>("safety/state", 20);
    events_pub_ = nh.advertise<cell_msgs::SafetyEvent>("safety/events", 100);
    phase_pub_ = nh.advertise<std_msgs::String>("safety/phase", 1, true);
    speed_tx_.start(nh, "safety/speed_telegram", getName(), key, controller);
    robot_tx_.start(nh, "robot/request_telegram", getName(), key, controller);
    phase_tx_.start(nh, "safety/phase_telegram", getName(), key, phase_receiver);
    logic_->setPhase(parsePhase(phase), ros::SteadyTime::now().toSec());
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());  // statuses under this nodelet's name, not the manager's
    output_diag_ = std::make_unique<safety_channel::OutputDiagnostic>(*updater_, "safety/state", rate * 0.5, 1e5, 0.5);
    updater_->setHardwareID("safety manager");
    updater_->add("safety manager", this, &SafetyManagerNodelet::diagnose);
    updater_->add("safety manager channels", this, &SafetyManagerNodelet::diagnoseChannels);

    std::lock_guard<std::mutex> lock(mutex_);
    publishPhase();
    if (previous && previous->emergency_latched)
      record({ ros::SteadyTime::now().toSec(), "", "", "started latched (emergency stop before the restart: " + previous->latch_cause + "): a reset is needed" });
    else if (previous && !previous->clean_shutdown)
      record({ ros::SteadyTime::now().toSec(), "", "", "the previous run did not end cleanly: a start command is needed to move" });
    timer_ = nh.createSteadyTimer(ros::WallDuration(1.0 / rate), [this](const ros::SteadyTimerEvent&) {
      guarded("timer", [this] {
        std::lock_guard<std::mutex> lock(mutex_);
        decide();
      });
    });
    slow_timer_ = nh.createSteadyTimer(ros::WallDuration(0.5), [this](const ros::SteadyTimerEvent&) {
      guarded("slow timer", [this] {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          sendPhase();  // the scanners' receiver may have started after the last change
          reportRejections();
        }
        updater_->force_update();
      });
    });
    // Subscriptions last, under the lock: their callbacks must find everything above in place.
    auto rejected = [this](const char* input) {
      return [this, input](safety_channel::Verdict v, const std::string& why) {
        std::lock_guard<std::mutex> lock(mutex_);
        // A late telegram while the cell is still starting (its nodelets loading, the CPU full) is
        // the start-up, not a fault nor an attack: counted, but no event. Anything else (a bad
        // check value, a repeat, an unknown sender) is an event whenever it comes.
        if (v == safety_channel::Verdict::Stale && (last_.state.empty() || last_.state == "STARTING"))
        {
          ++stale_while_starting_;
          return;
        }
        Rejections& r = rejections_[input];
        ++r.count;
        r.last = why;
        NODELET_WARN_THROTTLE(1.0, "safety manager: %s telegram rejected: %s", input, why.c_str());
      };
    };
    safety_channel::ReceiverConfig rc;
    rc.senders = distance_senders;
    rc.max_age_s = c.distance.max_age_s;
    distance_rx_.start(nh, "depth_safety/distance_telegram", getName(), key, rc,
                       [this](const cell_msgs::FusedDistanceConstPtr& m, const std::string&) { guarded("distance", [&] { onDistance(*m); }); },
                       rejected("distance"));
    rc.senders = scanner_senders;
    rc.max_age_s = c.scanners.max_age_s;
    scanners_rx_.start(nh, "scanner_zones/state_telegram", getName(), key, rc,
                       [this](const cell_msgs::ScannerZonesConstPtr& m, const std::string&) { guarded("scanners", [&] { onScanners(*m); }); },
                       rejected("scanners"));
    rc.senders = command_senders;
    rc.max_age_s = 0.5;  // commands come with gestures, not at a rate; the sequence still orders them
    command_rx_.start(nh, "safety/command_telegram", getName(), key, rc,
                      [this](const cell_msgs::SafetyCommandConstPtr& m, const std::string& s) { guarded("command", [&] { onCommand(*m, s); }); },
                      rejected("command"));
    rc.senders = request_senders;
    request_rx_.start(nh, "safety/request_telegram", getName(), key, rc,
                      [this](const cell_msgs::SafetyRequestConstPtr& m, const std::string& s) { guarded("request", [&] { onRequest(*m, s); }); },
                      rejected("request"));
    io_sub_ = nh.subscribe("cell/io", 10, &SafetyManagerNodelet::onCellIO, this);
    joints_sub_ = nh.subscribe("joint_states", 50, &SafetyManagerNodelet::onJointState, this);
    NODELET_INFO("safety manager: d_min %.3f m, d_max %.3f m, %s; telegrams to %s; events in %s; state in %s", c.d_min_m, c.d_max_m,
                 c.continuous_scaling ? "eq. 10 scaling" : "constant v_slow", controller.c_str(), event_log_file.c_str(),
                 state_file.c_str());
    own_.start();
  }

  // No exception leaves a callback: a failure is an error message (throttled) and, since the
  // input it came with was not used, its watchdog decides.
  template <class F>
  void guarded(const char* what, F&& f)
  {
    try
    {
      f();
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "safety manager: %s failed: %s", what, e.what());
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "safety manager: %s failed", what);
    }
  }

  void onDistance(const cell_msgs::FusedDistance& m)
  {
    DistanceInput d;
    d.stamp_s = m.header.stamp.toSec();
    d.valid = m.valid;
    d.distance_m = m.distance_m;
    d.rho_m = m.rho_m;
    d.d_min_m = m.protective_distance_in_use ? m.protective_distance_m : 0.0;  // S_p with separation/use_for_d_min
    d.discontinuity = m.discontinuity;
    d.reasons = m.reasons;
    if (!m.discontinuity_reason.empty())
      d.reasons.push_back(m.discontinuity_reason);
    // A distance that says valid must be one: NaN or negative is not, nor is a rho or an S_p that
    // is not a positive length.
    if (d.valid && !(m.distance_m >= 0.0 && m.rho_m > 0.0 && !std::isnan(m.rho_m) && m.protective_distance_m >= 0.0 &&
                     std::isfinite(m.protective_distance_m)))
    {
      d.valid = false;
      d.reasons.push_back("malformed fused distance (distance " + std::to_string(m.distance_m) + " m, rho " + std::to_string(m.rho_m) +
                          " m, S_p " + std::to_string(m.protective_distance_m) + " m)");
      NODELET_ERROR_THROTTLE(1.0, "safety manager: %s", d.reasons.back().c_str());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    distance_config_hash_ = m.config_hash;
    logic_->onDistance(d, ros::SteadyTime::now().toSec(), ros::Time::now().toSec());
    decide();  // at once: the latency from the distance to the command is the frame's, not the timer's
  }

  void onScanners(const cell_msgs::ScannerZones& m)
  {
    ScannerInput s;
    s.ok = m.ok;
    s.persons_in_cabin = m.persons_in_cabin;
    s.protective_intruded = m.protective_intruded;
    s.reasons = m.reasons;
    std::lock_guard<std::mutex> lock(mutex_);
    scanner_config_hash_ = m.config_hash;
    logic_->onScanners(s, ros::SteadyTime::now().toSec());
    decide();
  }

  void onCellIO(const cell_msgs::CellIOConstPtr& m)
  {
    guarded("cell I/O", [&] {
      // Every door's switch must be there: a message without them says nothing about the doors.
      if (m->door_closed.empty() || m->door_closed.size() != m->door_names.size())
      {
        NODELET_ERROR_THROTTLE(1.0, "safety manager: malformed cell I/O ignored (%zu door switches for %zu doors)", m->door_closed.size(),
                               m->door_names.size());
        return;
      }
      CellInput c;
      c.all_doors_closed = std::all_of(m->door_closed.begin(), m->door_closed.end(), [](bool b) { return b; });
      c.spindle_running = m->spindle_running;
      c.emergency_stop_pressed = m->emergency_stop_pressed;
      std::lock_guard<std::mutex> lock(mutex_);
      logic_->onCell(c, ros::SteadyTime::now().toSec());
    });
  }

  void onJointState(const sensor_msgs::JointStateConstPtr& m)
  {
    guarded("joint state", [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      const std::string problem = logic_->onJointStates(m->name, m->position, ros::SteadyTime::now().toSec());
      if (!problem.empty())  // it does not keep the watchdog alive
        NODELET_ERROR_THROTTLE(1.0, "safety manager: joint state not used: %s", problem.c_str());
    });
  }

  void onCommand(const cell_msgs::SafetyCommand& m, const std::string& sender)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (m.command > cell_msgs::SafetyCommand::REQUEST_ENTER)
    {
      record({ ros::SteadyTime::now().toSec(), "", "", "command " + std::to_string(m.command) + " from " + sender + " unknown: ignored" });
      return;
    }
    std::string why;
    if (!logic_->onCommand(static_cast<Command>(m.command), ros::SteadyTime::now().toSec(), &why))
      NODELET_WARN("safety manager: command '%s' refused: %s", commandName(static_cast<Command>(m.command)), why.c_str());
    decide();
  }

  void onRequest(const cell_msgs::SafetyRequest& m, const std::string& sender)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = ros::SteadyTime::now().toSec();
    const std::string who = "request " + std::to_string(m.id) + " from " + sender + (m.source.empty() ? "" : " (" + m.source + ")");
    if (m.request == cell_msgs::SafetyRequest::RESET)
    {
      std::string why;
      const bool ok = logic_->requestReset(now, &why);
      record({ now, "", "", who + ": reset " + (ok ? "accepted: permission restored; a start command is needed to move" : "refused: " + why) });
      decide();
      if (ok)
      {
        // The controller's own latch (SafeMove's Safe Stand Still), on the same channel.
        cell_msgs::SafetyRequest r;
        r.header.stamp = ros::Time::now();
        r.request = cell_msgs::SafetyRequest::RESET;
        r.id = ++robot_requests_;
        r.source = who;
        if (!robot_tx_.publish(r))
          record({ now, "", "", "robot reset not sent: " + robot_tx_.status() });
      }
    }
    else if (m.request == cell_msgs::SafetyRequest::SET_PHASE)
    {
      const Phase phase = parsePhase(m.phase);
      if (phase == Phase::Unknown)
      {
        record({ now, "", "", who + ": phase '" + m.phase + "' unknown: refused" });
        return;
      }
      std::string why;
      const bool ok = logic_->requestPhase(phase, now, &why);
      record({ now, "", "", who + ": phase " + m.phase + (ok ? "" : " refused: " + why) });
      publishPhase();
      decide();
    }
    else if (m.request == cell_msgs::SafetyRequest::STOP)
    {
      logic_->requestStop(now, who);
      record({ now, "", "", who + ": stop" });
      decide();
    }
    else if (m.request == cell_msgs::SafetyRequest::START)
    {
      std::string why;
      const bool ok = logic_->requestStart(now, &why);
      record({ now, "", "", who + ": start " + (ok ? "accepted" : "refused: " + why) });
      decide();
    }
    else if (m.request == cell_msgs::SafetyRequest::ENTER)
    {
      std::string why;
      const bool ok = logic_->requestEnter(now, &why);
      record({ now, "", "", who + ": enter " + (ok ? "accepted: speed limit on" : "refused: " + why) });
      decide();
    }
    else
      record({ now, "", "", who + ": request " + std::to_string(m.request) + " unknown: refused" });
  }

  // Caller holds mutex_.
  void publishPhase()
  {
    std_msgs::StringPtr m(new std_msgs::String);
    m->data = logic_->phase() == Phase::Unknown ? "" : phaseName(logic_->phase());
    phase_pub_.publish(m);
    sendPhase();
  }

  // Caller holds mutex_.
  void sendPhase()
  {
    cell_msgs::SafetyRequest r;
    r.header.stamp = ros::Time::now();
    r.request = cell_msgs::SafetyRequest::SET_PHASE;
    r.phase = logic_->phase() == Phase::Unknown ? "" : phaseName(logic_->phase());
    r.source = "safety manager";
    phase_tx_.publish(r);  // not ready yet: the next period sends it
  }

  // Caller holds mutex_. One event per second per input under attack, not one per telegram.
  void reportRejections()
  {
    for (auto& [input, r] : rejections_)
      if (r.count > r.reported)
      {
        record({ ros::SteadyTime::now().toSec(), "", "", std::to_string(r.count - r.reported) + " " + input + " telegrams rejected, last: " + r.last });
        r.reported = r.count;
      }
  }

  // Caller holds mutex_. The event goes to the writer thread's queue: no disk under this lock.
  void record(const Event& e)
  {
    cell_msgs::SafetyEventPtr m(new cell_msgs::SafetyEvent);
    m->header.stamp = ros::Time::now();
    m->from = e.from;
    m->to = e.to;
    m->cause = e.cause;
    std::ostringstream line;
    line << m->header.stamp << " " << (e.from.empty() ? "-" : e.from) << " -> " << (e.to.empty() ? "-" : e.to) << ": " << e.cause;
    event_log_->append(line.str());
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
    const PersistedState p = logic_->persisted();
    if (p.emergency_latched != persisted_.emergency_latched || p.latch_cause != persisted_.latch_cause)
    {
      persisted_ = p;
      {
        std::lock_guard<std::mutex> plock(persist_mutex_);
        to_persist_ = p;
      }
      persist_wake_.notify_all();
    }
    const EventLog::Status log = event_log_->status();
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
    state->event_log_ok = log.ok;
    state->event_log_error = log.error;
    state->state_file_ok = persist_error_.empty();
    state->state_file_error = persist_error_;
    state->d_min_m = logic_->dMinInForce();
    state->d_max_m = logic_->dMaxInForce();
    state->config_hash = config_hash_;
    state->distance_config_hash = distance_config_hash_;
    state->scanner_config_hash = scanner_config_hash_;
    if (!log.ok)
      NODELET_ERROR_THROTTLE(5.0, "safety manager: event log: %s", log.error.c_str());
    speed_tx_.publish(*cmd);  // the robot obeys this one
    speed_pub_.publish(cmd);  // last touch of each: they belong to the subscribers now
    output_diag_->tick(state->header.stamp);
    state_pub_.publish(state);
  }

  // The state file is saved on its own thread: an fsync must not hold the safety mutex.
  void persistLoop()
  {
    std::unique_lock<std::mutex> lock(persist_mutex_);
    while (!persist_stop_)
    {
      persist_wake_.wait(lock, [this] { return persist_stop_ || to_persist_.has_value(); });
      if (!to_persist_)
        continue;
      const PersistedState s = *to_persist_;
      to_persist_.reset();
      lock.unlock();
      std::string error;
      try
      {
        state_file_->save(s);
      }
      catch (const std::exception& e)
      {
        error = e.what();
        ROS_ERROR("safety manager: state file: %s", e.what());
      }
      {
        std::lock_guard<std::mutex> l(mutex_);
        persist_error_ = error;
      }
      lock.lock();
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const EventLog::Status log = event_log_->status();
    std::string summary = last_.state + ": " + last_.rule;
    const bool stopped = last_.mode != Decision::Mode::Run;
    unsigned char level = last_.mode == Decision::Mode::EmergencyStop ? diagnostic_msgs::DiagnosticStatus::ERROR
                          : stopped                                 ? diagnostic_msgs::DiagnosticStatus::WARN
                                                                    : diagnostic_msgs::DiagnosticStatus::OK;
    if (!log.ok || !persist_error_.empty())
    {
      level = diagnostic_msgs::DiagnosticStatus::ERROR;
      summary += !log.ok ? "; event log: " + log.error : "; state file: " + persist_error_;
    }
    status.summary(level, summary);
    status.add("phase", phaseName(logic_->phase()));
    status.add("speed limit (mm/s)", last_.limit_active ? last_.limit_mm_s : 0.0);
    status.add("spindle allowed", last_.spindle_allowed);
    status.add("event log", log.ok ? "ok" : log.error);
    status.add("events written", log.written);
    status.add("events dropped", log.dropped);
    status.add("state file", persist_error_.empty() ? state_file_->path() : persist_error_);
    status.add("configuration hash", config_hash_);
    status.add("depth configuration hash", distance_config_hash_);
    status.add("scanner configuration hash", scanner_config_hash_);
    for (std::size_t i = 0; i < last_.reasons.size(); ++i)
      status.add("reason " + std::to_string(i + 1), last_.reasons[i]);
  }

  template <class Rx>
  void addReceiver(diagnostic_updater::DiagnosticStatusWrapper& status, const char* name, const Rx& rx, bool* any_rejected)
  {
    const auto c = rx.counts();
    status.add(std::string(name) + " telegrams accepted", c.accepted);
    status.add(std::string(name) + " telegrams rejected", c.rejected);
    if (c.rejected > 0)
    {
      *any_rejected = true;
      status.add(std::string(name) + " last rejection", c.last_rejection);
    }
  }

  void diagnoseChannels(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    bool rejected = false;
    addReceiver(status, "distance", distance_rx_, &rejected);
    addReceiver(status, "scanners", scanners_rx_, &rejected);
    addReceiver(status, "command", command_rx_, &rejected);
    addReceiver(status, "request", request_rx_, &rejected);
    status.add("speed telegrams", speed_tx_.status());
    status.add("robot requests", robot_tx_.status());
    status.add("phase telegrams", phase_tx_.status());
    const bool connected = speed_tx_.ready();
    status.summary(!connected  ? diagnostic_msgs::DiagnosticStatus::ERROR
                   : rejected ? diagnostic_msgs::DiagnosticStatus::WARN
                              : diagnostic_msgs::DiagnosticStatus::OK,
                   !connected ? "no challenge from the controller: the robot gets no valid speed telegram"
                   : rejected ? "telegrams rejected (forged, replayed, late or corrupted): see the counts"
                              : "black channel ok");
  }

  struct Rejections
  {
    std::uint64_t count = 0, reported = 0;
    std::string last;
  };

  safety_channel::OwnCallbackThread own_;  // first: it outlives the subscribers and timers below
  std::unique_ptr<SafetyLogic> logic_;
  std::unique_ptr<StateFile> state_file_;
  std::unique_ptr<EventLog> event_log_;
  ros::Publisher speed_pub_, state_pub_, events_pub_, phase_pub_;
  std::string config_hash_;                                     // this nodelet's effective configuration
  std::string distance_config_hash_, scanner_config_hash_;      // the inputs' (as they last said; under mutex_)
  safety_channel::TelegramPublisher<cell_msgs::SpeedCommand> speed_tx_;
  safety_channel::TelegramPublisher<cell_msgs::SafetyRequest> robot_tx_, phase_tx_;
  safety_channel::TelegramSubscriber<cell_msgs::FusedDistance> distance_rx_;
  safety_channel::TelegramSubscriber<cell_msgs::ScannerZones> scanners_rx_;
  safety_channel::TelegramSubscriber<cell_msgs::SafetyCommand> command_rx_;
  safety_channel::TelegramSubscriber<cell_msgs::SafetyRequest> request_rx_;
  ros::Subscriber io_sub_, joints_sub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<safety_channel::OutputDiagnostic> output_diag_;
  ros::SteadyTimer timer_, slow_timer_;
  std::mutex mutex_;
  Decision last_;
  std::map<std::string, Rejections> rejections_;
  std::uint64_t stale_while_starting_ = 0;
  std::uint32_t robot_requests_ = 0;
  PersistedState persisted_;
  std::string persist_error_;
  // The persister thread's hand-over.
  std::mutex persist_mutex_;
  std::condition_variable persist_wake_;
  std::optional<PersistedState> to_persist_;
  bool persist_stop_ = false;
  std::thread persister_;
};

}  // namespace safety_manager

PLUGINLIB_EXPORT_CLASS(safety_manager::SafetyManagerNodelet, nodelet::Nodelet)
