// session_executor: the polishing session on the cell (paper sections 3.1 and 7), a node of its
// own (a database or a slow disk never stalls the safety chain's manager). It drives a
// cell_process::Session with what it sees and carries out the session's requests:
//   SetPhase                -> safety/request_telegram SET_PHASE (the safety manager grants or
//                              refuses: its answer comes on safety/events)
//   CloseDoors / OpenDoors  -> cell/door_command for the sliding doors (hinged ones move by hand)
//   ChangeTool, RunProcedure, Measure, Pause/Resume/StopMotion
//                           -> robot/program_telegram (the robot's program interface, black channel)
//   AwaitOperator           -> process/messages
// and keeps every step run, its parameters, the QA results, the session's messages and safety
// events in the database. It only requests: every motion is still the safety manager's decision.
//
// Subscribes: cell/io, safety/state, safety/phase, safety/events, scanner_zones/state,
//             robot/program_status, qa/measurement.
// Publishes:  process/session (cell_msgs/SessionState, latched), process/messages,
//             cell/door_command, robot/program_telegram, safety/request_telegram.
// Service:    process/command (cell_msgs/SessionCommand).
#include <ros/ros.h>

#include <cell_msgs/CellIO.h>
#include <cell_msgs/DoorCommand.h>
#include <cell_msgs/ProcessMessage.h>
#include <cell_msgs/QaMeasurement.h>
#include <cell_msgs/RobotProgramCommand.h>
#include <cell_msgs/RobotProgramStatus.h>
#include <cell_msgs/SafetyEvent.h>
#include <cell_msgs/SafetyRequest.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/ScannerZones.h>
#include <cell_msgs/SessionCommand.h>
#include <cell_msgs/SessionState.h>
#include <std_msgs/String.h>

#include <cstdio>
#include <deque>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "cell_process/database.h"
#include "cell_process/qa_model.h"
#include "cell_process/rapid.h"
#include "cell_process/session.h"
#include "cell_process/strategy.h"
#include "cell_process/strategy_package.h"
#include "cell_process/toolpath.h"
#include "safety_channel/ros_channel.h"
#include "safety_channel/ros_node.h"

namespace cell_process
{
namespace
{

std::string readFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot read '" + path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// "awaiting confirmation" -> "awaiting_confirmation": the states as tokens on the topic
// (cell_msgs/SessionState; the session state AwaitingConfirm is "awaiting_confirm" there).
std::string token(std::string s)
{
  for (char& c : s)
    c = c == ' ' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string lower(std::string s)
{
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

class SessionExecutor
{
public:
  SessionExecutor() : pnh_("~")
  {
    const std::set<std::string> known = { "catalogue_file", "thresholds_file", "database_url", "key_file", "cell_id",
                                           "strategy", "autostart", "entry_doors", "rate_hz", "door_timeout_s",
                                           "phase_timeout_s", "safety_manager", "robot_controller", "user", "warehouse",
                                           "input_max_age_s" };
    std::vector<std::string> keys;
    pnh_.getParamNames(keys);
    const std::string prefix = pnh_.getNamespace() + "/";
    for (const auto& k : keys)
      if (k.rfind(prefix, 0) == 0)
      {
        const std::string name = k.substr(prefix.size());
        if (known.count(name.substr(0, name.find('/'))) == 0)
          fail("unknown parameter ~" + name);
      }
    std::string catalogue_file, thresholds_file;
    if (!pnh_.getParam("catalogue_file", catalogue_file))
      fail("parameter ~catalogue_file is required");
    if (!pnh_.getParam("thresholds_file", thresholds_file))
      fail("parameter ~thresholds_file is required");
    if (!pnh_.getParam("database_url", url_))
      fail("parameter ~database_url is required (sqlite:///path or postgresql://...)");
    pnh_.param<std::string>("cell_id", cell_id_, "cell_1");
    pnh_.param<std::string>("user", user_, "operator");
    // The door the operator comes in by (the left sliding door, as in the default scenario: with
    // both open, the left inner camera looks out through the right one and sees too little).
    pnh_.param("entry_doors", entry_doors_, std::vector<std::string>{ "sliding_door_left" });
    // The tooling warehouse's holders (AF abrasives) present: the PLC's presence sensors on a real
    // cell; here config/process/warehouse.yaml. A holder missing blocks the steps that need it.
    std::vector<std::string> warehouse;
    pnh_.param("warehouse", warehouse, warehouse);
    view_.warehouse.insert(warehouse.begin(), warehouse.end());
    view_.persons_in_cabin = 1;  // until the scanners say otherwise, the cabin is not known to be empty
    pnh_.param("door_timeout_s", door_timeout_s_, 20.0);
    pnh_.param("phase_timeout_s", phase_timeout_s_, 5.0);
    // An input silent this long (steady time) reads as its safe assumption (freshView).
    pnh_.param("input_max_age_s", input_max_age_s_, 1.0);
    if (!(input_max_age_s_ > 0.0 && input_max_age_s_ <= 10.0))
      fail("parameter ~input_max_age_s must be in (0, 10]");
    double rate = 10.0;
    pnh_.param("rate_hz", rate, rate);
    if (!(rate > 0.0 && rate <= 100.0))
      fail("parameter ~rate_hz must be in (0, 100]");
    std::string safety_manager = "/safety_manager", robot_controller = "/simulator";
    pnh_.param("safety_manager", safety_manager, safety_manager);
    pnh_.param("robot_controller", robot_controller, robot_controller);
    try
    {
      catalogue_ = Catalogue::load(catalogue_file);
      thresholds_ = loadThresholds(thresholds_file);
      for (const auto& h : view_.warehouse)
        if (!catalogue_.holder(h))
          throw std::runtime_error("parameter ~warehouse: holder '" + h + "' is not in the catalogue " + catalogue_file);
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }
    try
    {
      // The cell's data folder may not exist yet (a fresh machine, a test's run folder).
      if (url_.rfind("sqlite://", 0) == 0)
      {
        std::string path = url_.substr(std::string("sqlite://").size());
        path = path.substr(0, path.find('?'));
        const std::filesystem::path parent = std::filesystem::path(path).parent_path();
        if (!parent.empty())
          std::filesystem::create_directories(parent);
      }
      db_ = Database::open(url_);
    }
    catch (const std::exception& e)
    {
      fail(std::string("parameter ~database_url: ") + e.what());
    }
    safety_channel::Key key;
    try
    {
      key = safety_channel::loadKeyFromParam(pnh_);
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }

    state_pub_ = nh_.advertise<cell_msgs::SessionState>("process/session", 5, true);
    message_pub_ = nh_.advertise<cell_msgs::ProcessMessage>("process/messages", 100);
    door_pub_ = nh_.advertise<cell_msgs::DoorCommand>("cell/door_command", 10);
    program_tx_.start(nh_, "robot/program_telegram", ros::this_node::getName(), key, robot_controller);
    safety_tx_.start(nh_, "safety/request_telegram", ros::this_node::getName(), key, safety_manager);
    io_sub_ = nh_.subscribe("cell/io", 10, &SessionExecutor::onCellIO, this);
    safety_sub_ = nh_.subscribe("safety/state", 10, &SessionExecutor::onSafetyState, this);
    phase_sub_ = nh_.subscribe("safety/phase", 10, &SessionExecutor::onPhase, this);
    events_sub_ = nh_.subscribe("safety/events", 100, &SessionExecutor::onSafetyEvent, this);
    scanners_sub_ = nh_.subscribe("scanner_zones/state", 10, &SessionExecutor::onScanners, this);
    program_sub_ = nh_.subscribe("robot/program_status", 50, &SessionExecutor::onProgramStatus, this);
    qa_sub_ = nh_.subscribe("qa/measurement", 10, &SessionExecutor::onQa, this);
    command_srv_ = nh_.advertiseService("process/command", &SessionExecutor::onCommand, this);
    timer_ = nh_.createSteadyTimer(ros::WallDuration(1.0 / rate), [this](const ros::SteadyTimerEvent&) { guarded([&] { tick(); }); });

    const auto unfinished = guardedDb([&] { return db_->unfinishedSessions(cell_id_); });
    if (unfinished && !unfinished->empty())
      for (const auto& s : *unfinished)
        message(cell_msgs::ProcessMessage::WARNING, "session " + std::to_string(s.id) +
                                                        " did not finish (the cell stopped during it): load its strategy with "
                                                        "session_id to resume it, or close it");
    ROS_INFO("session executor: database %s (schema %d), cell '%s'", db_->url().c_str(), db_->schemaVersion(), cell_id_.c_str());

    std::string strategy;
    if (pnh_.getParam("strategy", strategy) && !strategy.empty())
    {
      std::string why;
      if (!load(strategy, Modality::Cascade, {}, 0, &why))
        fail("parameter ~strategy: " + why);
      bool autostart = false;
      pnh_.param("autostart", autostart, autostart);
      autostart_ = autostart;
    }
    publishState();
  }

private:
  [[noreturn]] void fail(const std::string& why) { safety_channel::failStartup("session executor", why); }

  template <class F>
  static void guarded(F&& f)
  {
    safety_channel::guarded("session executor", "callback", std::forward<F>(f));
  }

  // A database call: on failure the session stops safely (the robot in a protective stop, the
  // safety manager asked to stop) and the error is shown; nothing is dropped silently.
  template <class F>
  auto guardedDb(F&& f) -> std::optional<decltype(f())>
  {
    try
    {
      db_ok_ = true;
      return f();
    }
    catch (const std::exception& e)
    {
      databaseFailed(e.what());
      return std::nullopt;
    }
  }
  template <class F>
  bool guardedDbVoid(F&& f)
  {
    try
    {
      f();
      db_ok_ = true;
      return true;
    }
    catch (const std::exception& e)
    {
      databaseFailed(e.what());
      return false;
    }
  }

  static double wallNow() { return ros::WallTime::now().toSec(); }

  // Writes that only add or update records (messages, the audit trail, QA results, a step run's
  // end, the session's state). One that fails, and every later one while the database is down,
  // waits in `backlog_`, in order, and is written once the database works again (tried every
  // kBacklogRetryS from the tick): nothing is dropped, and a database that hangs on a lock does
  // not hold the executor for every record. Returns whether it was written now.
  bool write(const std::string& what, std::function<void()> f)
  {
    if (!backlog_.empty())
    {
      keep(what, std::move(f));
      return false;
    }
    if (guardedDbVoid(f))
      return true;
    keep(what, std::move(f));
    return false;
  }

  void keep(const std::string& what, std::function<void()> f)
  {
    if (backlog_.size() >= kMaxBacklog)
    {
      ++backlog_lost_;
      ROS_ERROR_THROTTLE(5.0, "session executor: %zu records wait for the database; %s could not be kept (%llu so far)",
                         backlog_.size(), what.c_str(), static_cast<unsigned long long>(backlog_lost_));
      return;
    }
    backlog_.emplace_back(what, std::move(f));
  }

  void flushBacklog()
  {
    if (backlog_.empty() || steadyNow() < next_backlog_try_s_)
      return;
    next_backlog_try_s_ = steadyNow() + kBacklogRetryS;
    std::size_t written = 0;
    while (!backlog_.empty())
    {
      try
      {
        backlog_.front().second();
      }
      catch (const std::exception& e)
      {
        ROS_WARN_THROTTLE(10.0, "session executor: %zu records still wait for the database (%s): %s", backlog_.size(),
                          backlog_.front().first.c_str(), e.what());
        return;
      }
      backlog_.pop_front();
      ++written;
    }
    db_ok_ = true;
    message(cell_msgs::ProcessMessage::INFO,
            "the database works again: " + std::to_string(written) + " records kept meanwhile are written" +
                (backlog_lost_ ? "; " + std::to_string(backlog_lost_) + " could not be kept" : ""));
  }

  void databaseFailed(const std::string& what)
  {
    db_ok_ = false;
    db_error_ = what;
    ROS_ERROR_THROTTLE(1.0, "session executor: the database failed: %s", what.c_str());
    message(cell_msgs::ProcessMessage::ERROR, "the database failed: " + what + "; the session is stopped");
    if (session_)
    {
      const SessionState s = session_->status().state;
      if (s != SessionState::Finished && s != SessionState::Aborted && s != SessionState::Stopped)
      {
        session_->stopOnError(now(), "the database failed: " + what);
        requestSafetyStop();
      }
    }
  }

  double now() const { return ros::Time::now().toSec(); }
  static double steadyNow() { return ros::SteadyTime::now().toSec(); }

  // ---------------------------------------------------------------------------------------------
  // What the cell shows.

  void onCellIO(const cell_msgs::CellIOConstPtr& m)
  {
    if (m->door_names.size() != m->door_closed.size() || m->tool_names.size() != m->tool_parked.size())
    {
      ROS_WARN_THROTTLE(2.0, "session executor: malformed cell/io ignored");
      return;
    }
    bool all_closed = !m->door_closed.empty();
    bool entry_open = true;
    open_doors_.clear();
    for (std::size_t i = 0; i < m->door_names.size(); ++i)
    {
      all_closed = all_closed && m->door_closed[i];
      if (!m->door_closed[i])
        open_doors_.push_back(m->door_names[i]);
      if (std::find(entry_doors_.begin(), entry_doors_.end(), m->door_names[i]) != entry_doors_.end())
        entry_open = entry_open && m->door_positions[i] > 0.0 && !m->door_closed[i] && m->door_positions.size() == m->door_names.size();
    }
    view_.all_doors_closed = all_closed;
    view_.entry_doors_open = entry_open;
    view_.depot.clear();
    for (std::size_t i = 0; i < m->tool_names.size(); ++i)
      if (m->tool_parked[i])
        view_.depot.insert(m->tool_names[i]);
    view_.tool_on_flange = m->mounted_tool;
    arrivals_.cell_io_s = steadyNow();
    have_io_ = true;
  }

  void onSafetyState(const cell_msgs::SafetyStateConstPtr& m)
  {
    view_.safety_state = m->state;
    arrivals_.safety_state_s = steadyNow();
  }
  void onPhase(const std_msgs::StringConstPtr& m) { view_.safety_phase = m->data; }
  // Scanners that cannot be trusted never mean an empty cell: at least one person is assumed
  // (no confirm, no automatic step until they are trusted again).
  void onScanners(const cell_msgs::ScannerZonesConstPtr& m)
  {
    view_.persons_in_cabin = m->ok ? static_cast<int>(m->persons_in_cabin) : std::max(1, static_cast<int>(m->persons_in_cabin));
    arrivals_.scanners_s = steadyNow();
  }

  void onSafetyEvent(const cell_msgs::SafetyEventConstPtr& m)
  {
    // The answer to a phase request of ours: "request N from /session_executor (...): phase AF[ refused: why]".
    for (auto it = phase_requests_.begin(); it != phase_requests_.end();)
    {
      const std::string mine = "request " + std::to_string(it->first) + " from " + ros::this_node::getName();
      if (m->cause.rfind(mine, 0) == 0)
      {
        const auto refused = m->cause.find(" refused: ");
        if (refused != std::string::npos)
          complete(it->second, false, "the safety manager refused phase " + requests_[it->second].phaseName() + ": " +
                                          m->cause.substr(refused + 10));
        else
          complete(it->second, true, m->cause);
        it = phase_requests_.erase(it);
      }
      else
        ++it;
    }
    // Every safety event of a running session goes into its record.
    if (session_id_ != 0)
    {
      const std::uint8_t severity = m->to == "EMERGENCY_STOP" ? cell_msgs::ProcessMessage::ERROR
                                    : m->to == "PROTECTIVE_STOP" ? cell_msgs::ProcessMessage::WARNING
                                                                 : cell_msgs::ProcessMessage::INFO;
      const std::string text = (m->from.empty() && m->to.empty()) || m->from == "-" ? m->cause : m->from + " -> " + m->to + ": " + m->cause;
      store(severity, "safety_manager", text);
    }
  }

  void onProgramStatus(const cell_msgs::RobotProgramStatusConstPtr& m)
  {
    auto it = program_requests_.find(m->id);
    if (it == program_requests_.end())
      return;
    const std::uint64_t request = it->second;
    auto r = requests_.find(request);
    if (r == requests_.end())
    {
      program_requests_.erase(it);
      return;
    }
    if (m->state == cell_msgs::RobotProgramStatus::RUNNING || m->state == cell_msgs::RobotProgramStatus::CHANGING_TOOL ||
        m->state == cell_msgs::RobotProgramStatus::HELD)
    {
      r->second.seen_running = true;
      if (session_)
        session_->reportProgress(request, m->progress);
    }
    else if (m->state == cell_msgs::RobotProgramStatus::ENDED)
    {
      program_requests_.erase(it);
      if (r->second.request.kind == Request::Kind::Measure)
      {
        r->second.waiting_for_measurement = true;  // complete when qa/measurement of this program comes
        measurement_for_program_[m->id] = request;
      }
      else
        complete(request, true, m->message.empty() ? "done" : m->message);
    }
    else if (m->state == cell_msgs::RobotProgramStatus::FAILED)
    {
      program_requests_.erase(it);
      // A program is loaded only with the robot standing still: one refused while the robot still
      // decelerates (e.g. right after an intervention's stop) is sent again shortly.
      if (m->message.find("the robot is moving") != std::string::npos && r->second.retries < 40)
      {
        ++r->second.retries;
        retry_at_[request] = now() + 0.25;
        return;
      }
      complete(request, false, "the robot controller: " + m->message);
    }
  }

  void onQa(const cell_msgs::QaMeasurementConstPtr& m)
  {
    auto it = measurement_for_program_.find(m->program_id);
    if (it == measurement_for_program_.end())
      return;
    const std::uint64_t request = it->second;
    measurement_for_program_.erase(it);
    auto r = requests_.find(request);
    if (r == requests_.end())
      return;
    const std::size_t n = static_cast<std::size_t>(m->rows) * static_cast<std::size_t>(m->cols);
    if (m->rows <= 0 || m->cols <= 0 || m->sa_um.size() != n || m->x_m.size() != n || m->y_m.size() != n)
    {
      complete(request, false, "the QA head's measurement is malformed");
      return;
    }
    QaMeasurement q;
    q.rows = m->rows;
    q.cols = m->cols;
    q.patch_size_m = m->patch_size_m;
    const auto& part = thresholds_.part(strategy_->part.name);
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
      QaPatchResult p;
      p.row = static_cast<int>(i) / m->cols;
      p.col = static_cast<int>(i) % m->cols;
      p.x_m = m->x_m[i];
      p.y_m = m->y_m[i];
      p.sa_um = m->sa_um[i];
      p.zone = part.geometry.zoneAt(p.x_m, p.y_m);
      sum += p.sa_um;
      q.patches.push_back(p);
    }
    last_sa_um_ = sum / static_cast<double>(n);
    // The verdict per patch against the part's bands (its own target for a QA step that names one).
    const ParameterValues& params = r->second.request.parameters;
    const auto target = params.find("target_sa_um");
    const PartThresholds bands = target == params.end() ? part : withTarget(part, target->second);
    const std::vector<Verdict> verdicts = judgePatches(q, bands);
    const auto run = step_runs_.find(r->second.request.step);
    const bool stored = run != step_runs_.end() &&
                        write("QA results", [this, sid = session_id_, rid = run->second, q, verdicts] { db_->addQaResults(sid, rid, q, verdicts); });
    std::ostringstream text;
    text << "QA " << r->second.request.step_id << ": mean Sa " << last_sa_um_ << " um over " << n << " patches";
    for (const auto& zv : judgeMeasurement(q, bands))
      text << "; " << zv.zone << " " << verdictName(zv.verdict) << " (mean " << zv.mean_sa_um << " um)";
    message(cell_msgs::ProcessMessage::INFO, text.str());
    store(cell_msgs::ProcessMessage::INFO, "qa", text.str());
    complete(request, stored, stored ? text.str() : "the QA results could not be written yet: kept until the database works again");
  }

  // ---------------------------------------------------------------------------------------------
  // Requests of the session.

  struct Outstanding
  {
    Request request;
    double since_s = 0.0;
    bool seen_running = false;
    bool waiting_for_measurement = false;
    int retries = 0;
    std::string phaseName() const { return cell_process::phaseName(request.phase); }
  };

  void complete(std::uint64_t request, bool ok, const std::string& text)
  {
    auto it = requests_.find(request);
    if (it == requests_.end())
      return;
    requests_.erase(it);
    if (session_)
      session_->complete(request, ok, text, now());
    if (!ok)
      message(cell_msgs::ProcessMessage::WARNING, text);
  }

  std::uint32_t sendProgram(std::uint8_t command, const std::string& name, const std::vector<ProgramPoint>& points,
                            const std::string& process, const ParameterValues& parameters)
  {
    cell_msgs::RobotProgramCommand c;
    c.header.stamp = ros::Time::now();
    c.command = command;
    c.id = ++program_id_;
    c.name = name;
    c.process = process;
    c.source = "session executor";
    for (const auto& [k, v] : parameters)
    {
      c.parameter_names.push_back(k);
      c.parameter_values.push_back(v);
    }
    for (const auto& p : points)
    {
      cell_msgs::ProgramWaypoint w;
      w.motion = p.linear ? cell_msgs::ProgramWaypoint::LINEAR : cell_msgs::ProgramWaypoint::JOINT;
      w.axes = p.axes;
      const Eigen::Quaterniond q(p.tcp_in_cell.linear());
      w.tcp_in_cell.position.x = p.tcp_in_cell.translation().x();
      w.tcp_in_cell.position.y = p.tcp_in_cell.translation().y();
      w.tcp_in_cell.position.z = p.tcp_in_cell.translation().z();
      w.tcp_in_cell.orientation.w = q.w();
      w.tcp_in_cell.orientation.x = q.x();
      w.tcp_in_cell.orientation.y = q.y();
      w.tcp_in_cell.orientation.z = q.z();
      w.track_m = p.track_m;
      w.tcp_speed_mm_s = p.tcp_speed_mm_s;
      w.zone_m = p.zone_m;
      c.waypoints.push_back(w);
    }
    if (!program_tx_.publish(c))
      throw std::runtime_error("the robot controller's program link is not up: " + program_tx_.status());
    return c.id;
  }

  // The operator's start or resume of a session is their start at the panel: the safety manager
  // gives the permission to move (refused while latched; every rule still limits the motion).
  void requestSafetyStart(const std::string& who)
  {
    if (view_.safety_state != "STOPPED")
      return;  // moving is permitted already (or a latch needs a reset first)
    cell_msgs::SafetyRequest r;
    r.header.stamp = ros::Time::now();
    r.request = cell_msgs::SafetyRequest::START;
    r.id = ++safety_request_id_;
    r.source = "session executor, " + who;
    if (!safety_tx_.publish(r))
      message(cell_msgs::ProcessMessage::WARNING, "the start request could not be sent: " + safety_tx_.status());
  }

  void requestSafetyStop()
  {
    cell_msgs::SafetyRequest r;
    r.header.stamp = ros::Time::now();
    r.request = cell_msgs::SafetyRequest::STOP;
    r.id = ++safety_request_id_;
    r.source = "session executor";
    if (!safety_tx_.publish(r))
      ROS_ERROR_THROTTLE(1.0, "session executor: the stop request could not be sent: %s", safety_tx_.status().c_str());
    cell_msgs::RobotProgramCommand c;
    c.header.stamp = ros::Time::now();
    c.command = cell_msgs::RobotProgramCommand::HOLD;
    c.id = ++program_id_;
    c.source = "session executor";
    program_tx_.publish(c);
  }

  void carryOut(const Request& r)
  {
    const double t = now();
    switch (r.kind)
    {
      case Request::Kind::SetPhase:
      {
        cell_msgs::SafetyRequest q;
        q.header.stamp = ros::Time::now();
        q.request = cell_msgs::SafetyRequest::SET_PHASE;
        q.phase = phaseName(r.phase);
        q.id = ++safety_request_id_;
        q.source = "session executor, step " + r.step_id;
        requests_[r.id] = { r, t };
        if (!safety_tx_.publish(q))
        {
          complete(r.id, false, "the safety manager's request link is not up: " + safety_tx_.status());
          return;
        }
        phase_requests_[q.id] = r.id;
        return;
      }
      case Request::Kind::CloseDoors:
      case Request::Kind::OpenDoors:
      {
        const bool open = r.kind == Request::Kind::OpenDoors;
        for (const auto& d : entry_doors_)
        {
          cell_msgs::DoorCommand c;
          c.header.stamp = ros::Time::now();
          c.door = d;
          c.open = open;
          door_pub_.publish(c);
        }
        requests_[r.id] = { r, t };
        return;  // complete when the cell I/O shows it (tick)
      }
      case Request::Kind::ChangeTool:
        requests_[r.id] = { r, t };
        program_requests_[sendProgram(cell_msgs::RobotProgramCommand::CHANGE_TOOL, r.tool, {}, "", {})] = r.id;
        return;
      case Request::Kind::RunProcedure:
      case Request::Kind::Measure:
      {
        requests_[r.id] = { r, t };
        const auto module = modules_.find(lower(r.module));
        if (module == modules_.end())
        {
          complete(r.id, false, "module '" + r.module + "' is not loaded");
          return;
        }
        ConvertedProgram program;
        try
        {
          program = programFromMoves(rapid::toCellMoves(module->second, r.procedure), last_track_m_);
        }
        catch (const std::exception& e)
        {
          complete(r.id, false, r.module + "." + r.procedure + ": " + e.what());
          return;
        }
        for (const auto& note : program.notes)
          message(cell_msgs::ProcessMessage::INFO, r.module + ": " + note);
        // The step's parameters shape the program: AF's feed is the speed of its lines (the CAM
        // speeddata is nominal), and `passes` runs the procedure's path that many times.
        const auto feed = r.parameters.find("feed_mm_s");
        if (r.kind == Request::Kind::RunProcedure && r.phase == Phase::AF && feed != r.parameters.end())
          for (auto& p : program.points)
            if (p.linear)
              p.tcp_speed_mm_s = feed->second;
        const auto passes = r.parameters.find("passes");
        if (passes != r.parameters.end() && passes->second > 1)
        {
          const std::vector<ProgramPoint> once = program.points;
          for (int k = 1; k < static_cast<int>(passes->second); ++k)
            program.points.insert(program.points.end(), once.begin(), once.end());
        }
        if (!program.points.empty())
          last_track_m_ = program.points.back().track_m;
        const std::string process = r.kind == Request::Kind::Measure ? "QA" : r.step == kNoStep ? "" : phaseName(r.phase);
        ParameterValues parameters = r.parameters;
        if (r.kind == Request::Kind::Measure && !parameters.count("grid_rows"))
        {
          const auto& g = thresholds_.part(strategy_->part.name).geometry;
          parameters["grid_rows"] = g.grid_rows;
          parameters["grid_cols"] = g.grid_cols;
        }
        program_requests_[sendProgram(cell_msgs::RobotProgramCommand::LOAD, r.module + "." + r.procedure, program.points,
                                      process, parameters)] = r.id;
        return;
      }
      case Request::Kind::PauseMotion:
        sendProgram(cell_msgs::RobotProgramCommand::HOLD, "", {}, "", {});
        session_->complete(r.id, true, "held", t);
        return;
      case Request::Kind::ResumeMotion:
        sendProgram(cell_msgs::RobotProgramCommand::RESUME, "", {}, "", {});
        session_->complete(r.id, true, "resumed", t);
        return;
      case Request::Kind::StopMotion:
        sendProgram(cell_msgs::RobotProgramCommand::ABORT, "", {}, "", {});
        // The program requests it ends are abandoned by the session.
        for (auto it = program_requests_.begin(); it != program_requests_.end();)
          it = program_requests_.erase(it);
        session_->complete(r.id, true, "stopped", t);
        return;
      case Request::Kind::AwaitOperator:
        message(cell_msgs::ProcessMessage::WARNING, r.text.empty() ? "the operator's turn: confirm when done and out of the cell" : r.text);
        session_->complete(r.id, true, "shown", t);
        return;
    }
  }

  void tick()
  {
    if (!session_)
    {
      publishState();
      return;
    }
    const double t = now();
    flushBacklog();
    view_.robot_busy = !program_requests_.empty();
    for (auto it = retry_at_.begin(); it != retry_at_.end();)
    {
      const auto r = requests_.find(it->first);
      if (r == requests_.end())
        it = retry_at_.erase(it);
      else if (t >= it->second)
      {
        const Request request = r->second.request;
        const int retries = r->second.retries;
        it = retry_at_.erase(it);
        carryOut(request);
        auto again = requests_.find(request.id);
        if (again != requests_.end())
          again->second.retries = retries;
      }
      else
        ++it;
    }
    // Doors and phases the view confirms; timeouts.
    for (auto it = requests_.begin(); it != requests_.end();)
    {
      const Outstanding& o = it->second;
      const std::uint64_t id = it->first;
      ++it;
      if (o.request.kind == Request::Kind::CloseDoors && view_.all_doors_closed)
        complete(id, true, "doors closed");
      else if (o.request.kind == Request::Kind::OpenDoors && view_.entry_doors_open)
        complete(id, true, "doors open");
      else if ((o.request.kind == Request::Kind::CloseDoors || o.request.kind == Request::Kind::OpenDoors) &&
               t - o.since_s > door_timeout_s_)
      {
        std::string which;
        for (const auto& d : open_doors_)
          which += (which.empty() ? "" : ", ") + d;
        complete(id, false, o.request.kind == Request::Kind::CloseDoors
                                ? "the doors did not close" + (which.empty() ? std::string() : " (open: " + which + "; hinged doors close by hand)")
                                : "the entry doors did not open");
      }
      else if (o.request.kind == Request::Kind::SetPhase && t - o.since_s > phase_timeout_s_)
      {
        for (auto p = phase_requests_.begin(); p != phase_requests_.end(); ++p)
          if (p->second == id)
          {
            phase_requests_.erase(p);
            break;
          }
        complete(id, false, "no answer from the safety manager to phase " + o.phaseName());
      }
    }
    if (autostart_ && have_io_ && !view_.safety_state.empty() && view_.safety_state != "STARTING" && program_tx_.ready() &&
        safety_tx_.ready())
    {
      autostart_ = false;
      std::string why;
      if (!session_->start(t, &why))
        message(cell_msgs::ProcessMessage::WARNING, "autostart refused: " + why);
      else
        audit("start", "autostart");
    }
    std::vector<std::string> stale;
    const CellView fresh = freshView(view_, arrivals_, steadyNow(), input_max_age_s_, &stale);
    if (!stale.empty() && !view_.safety_state.empty())
    {
      std::string text;
      for (const auto& x : stale)
        text += (text.empty() ? "" : ", ") + x;
      ROS_WARN_THROTTLE(5.0, "session executor: silent inputs read as their safe value (no step starts, no confirm): %s", text.c_str());
    }
    for (const Request& r : session_->update(fresh, t))
    {
      try
      {
        carryOut(r);
      }
      catch (const std::exception& e)
      {
        complete(r.id, false, e.what());
      }
    }
    recordEvents();
    publishState();
  }

  // ---------------------------------------------------------------------------------------------
  // The database.

  void store(std::uint8_t severity, const std::string& source, const std::string& text)
  {
    if (session_id_ == 0)
      return;
    MessageRecord m;
    m.severity = severity == cell_msgs::ProcessMessage::ERROR ? Severity::Error
                 : severity == cell_msgs::ProcessMessage::WARNING ? Severity::Warning
                                                                  : Severity::Info;
    m.source = source;
    m.text = text;
    m.time_s = wallNow();
    write("a message", [this, sid = session_id_, m] { db_->addMessage(sid, m); });
  }

  void audit(const std::string& action, const std::string& details, const std::string& user = "")
  {
    AuditRecord a;
    a.user = user.empty() ? user_ : user;
    a.action = action;
    a.details = details + (session_id_ ? " (session " + std::to_string(session_id_) + ")" : "");
    a.time_s = wallNow();
    write("the audit trail", [this, a] { db_->addAudit(a); });
  }

  void recordEvents()
  {
    for (const SessionEvent& e : session_->takeEvents())
    {
      const std::uint8_t severity = e.severity == "error" ? cell_msgs::ProcessMessage::ERROR
                                    : e.severity == "warning" ? cell_msgs::ProcessMessage::WARNING
                                                              : cell_msgs::ProcessMessage::INFO;
      switch (e.kind)
      {
        case SessionEvent::Kind::StepStarted:
        {
          const SessionStatus st = session_->status();
          StepRunRecord run;
          run.session_id = session_id_;
          run.step_id = e.step_id;
          const StepStatus& s = st.steps.at(e.step);
          run.phase = s.phase;
          run.intervention = s.intervention;
          if (e.step < strategy_->steps.size())
          {
            run.tool = strategy_->steps[e.step].tool;
            run.procedure = strategy_->steps[e.step].module + "." + strategy_->steps[e.step].procedure;
          }
          run.parameters = e.parameters;
          run.reason = e.text;
          if (const auto id = guardedDb([&] { return db_->beginStepRun(run); }))
            step_runs_[e.step] = *id;
          message(severity, "step " + e.step_id + " started: " + e.text);
          break;
        }
        case SessionEvent::Kind::StepEnded:
        {
          const auto run = step_runs_.find(e.step);
          const std::string state = e.text.rfind("done", 0) == 0          ? step_state::kCompleted
                                    : e.text.rfind("interrupted", 0) == 0 ? step_state::kAborted
                                    : e.text.rfind("skipped", 0) == 0     ? step_state::kSkipped
                                                                          : step_state::kFailed;
          if (run != step_runs_.end())
            write("a step run's end", [this, rid = run->second, state, t = wallNow(), text = e.text] { db_->endStepRun(rid, state, t, text); });
          message(severity, "step " + e.step_id + " ended: " + e.text);
          break;
        }
        case SessionEvent::Kind::Message:
          message(severity, e.text);
          store(severity, "session", e.text);
          break;
        case SessionEvent::Kind::StateChanged:
        {
          message(severity, "session: " + e.text);
          store(severity, "session", e.text);
          const SessionState s = session_->status().state;
          if (session_id_ != 0)
          {
            if (s == SessionState::Finished)
              write("the session's state", [this, sid = session_id_, t = wallNow()] { db_->setSessionState(sid, session_state::kCompleted, t); });
            else if (s == SessionState::Aborted)
              write("the session's state", [this, sid = session_id_, t = wallNow()] { db_->setSessionState(sid, session_state::kAborted, t); });
            else if (s == SessionState::Stopped && db_ok_)
              write("the session's state", [this, sid = session_id_, t = wallNow()] { db_->setSessionState(sid, session_state::kFailed, t); });
            else if (s == SessionState::Paused)
              write("the session's state", [this, sid = session_id_] { db_->setSessionState(sid, session_state::kPaused); });
            else if (s == SessionState::Running)
              write("the session's state", [this, sid = session_id_] { db_->setSessionState(sid, session_state::kRunning); });
          }
          break;
        }
      }
    }
  }

  // ---------------------------------------------------------------------------------------------
  // Loading a strategy and the operator's commands.

  bool load(const std::string& file, Modality modality, const std::vector<std::size_t>& steps, std::int64_t resume_id,
            std::string* why)
  {
    if (session_)
    {
      const SessionState s = session_->status().state;
      if (s != SessionState::Finished && s != SessionState::Aborted && s != SessionState::Stopped && s != SessionState::Loaded)
      {
        *why = "a session is running: abort it first";
        return false;
      }
    }
    try
    {
      // Read once: what is checked is what the database records (an upload may replace the file).
      std::string yaml_text;
      Strategy loaded = loadStrategy(file, catalogue_, &yaml_text);
      std::map<std::string, std::string> texts;  // each module entry as written -> its text
      const std::vector<std::string> paths = loaded.modulePaths();
      for (std::size_t i = 0; i < paths.size(); ++i)
        texts[loaded.modules[i]] = readFile(paths[i]);
      StrategyPackage package = checkStrategyPackage(std::move(loaded), texts, thresholds_);
      for (const auto& [name, m] : package.modules)
        for (const auto& w : m.warnings)
          message(cell_msgs::ProcessMessage::WARNING, w.text());
      const Strategy& strategy = package.strategy;
      std::map<std::string, rapid::Module>& modules = package.modules;
      Session session(strategy, modality, steps);
      // The database: the part, the strategy with its modules, the session (or the one resumed).
      StrategyRecord record;
      record.name = strategy.name;
      record.yaml = yaml_text;
      for (std::size_t i = 0; i < paths.size(); ++i)
        record.modules.push_back({ paths[i].substr(paths[i].find_last_of('/') + 1), texts[strategy.modules[i]], "" });
      std::int64_t part_id = 0, strategy_id = 0, session_id = resume_id;
      std::vector<std::size_t> done;
      const bool ok = guardedDbVoid([&] {
        auto part = db_->part(strategy.part.name);
        if (!part)
        {
          PartRecord p;
          p.name = strategy.part.name;
          p.material = strategy.part.material;
          p.size_x_m = strategy.part.size_x_m;
          p.size_y_m = strategy.part.size_y_m;
          p.geometry = "flat surface " + std::to_string(strategy.part.size_x_m) + " x " + std::to_string(strategy.part.size_y_m) + " m";
          part_id = db_->addPart(p);
        }
        else
          part_id = part->id;
        strategy_id = db_->addStrategy(record);
        if (resume_id != 0)
        {
          const SessionDetail d = db_->session(resume_id);
          if (d.session.ended_s)
            throw std::runtime_error("session " + std::to_string(resume_id) + " has ended: nothing to resume");
          for (const auto& run : d.steps)
            if (run.run.state == step_state::kCompleted && !run.run.intervention)
              done.push_back(strategy.stepIndex(run.run.step_id));
          db_->setSessionState(resume_id, session_state::kRunning);
        }
        else
        {
          SessionRecord s;
          s.part_id = part_id;
          s.strategy_id = strategy_id;
          s.modality = modalityName(modality);
          s.cell_id = cell_id_;
          s.user = session_user_.empty() ? user_ : session_user_;
          session_id = db_->beginSession(s);
        }
      });
      if (!ok)
      {
        *why = "the database failed: " + db_error_;
        return false;
      }
      if (!done.empty())
        session.restoreDone(done);
      session_ = std::move(session);
      strategy_ = strategy;
      modules_ = std::move(modules);
      session_id_ = session_id;
      step_runs_.clear();
      requests_.clear();
      program_requests_.clear();
      phase_requests_.clear();
      measurement_for_program_.clear();
      retry_at_.clear();
      last_sa_um_ = 0.0;
      message(cell_msgs::ProcessMessage::INFO, "strategy '" + strategy.name + "' loaded for part " + strategy.part.name +
                                                   " (session " + std::to_string(session_id_) +
                                                   (resume_id ? ", resumed with " + std::to_string(done.size()) + " steps done" : "") + ")");
      audit(resume_id ? "resume" : "load", file);
      return true;
    }
    catch (const std::exception& e)
    {
      *why = e.what();
      return false;
    }
  }

  bool onCommand(cell_msgs::SessionCommand::Request& req, cell_msgs::SessionCommand::Response& res)
  {
    try
    {
      const double t = now();
      std::string why;
      bool ok = false;
      const std::string who = req.user.empty() ? user_ : req.user;
      if (req.command == "load")
      {
        Modality modality = Modality::Cascade;
        if (req.modality == "single")
          modality = Modality::Single;
        else if (!req.modality.empty() && req.modality != "cascade")
          why = "modality '" + req.modality + "' unknown (cascade or single)";
        if (why.empty())
        {
          session_user_ = who;  // the session's user in the database: who loaded it
          ok = load(req.strategy_file, modality, std::vector<std::size_t>(req.steps.begin(), req.steps.end()), req.session_id, &why);
        }
      }
      else if (req.command == "close")
      {
        next_backlog_try_s_ = 0.0;
        flushBacklog();  // what waits for the database goes first, in order
        if (!backlog_.empty())
          why = "the database still fails: " + std::to_string(backlog_.size()) + " records wait to be written";
        else
          ok = guardedDbVoid([&] {
          const SessionDetail d = db_->session(req.session_id);
          if (d.session.ended_s)
            throw std::runtime_error("session " + std::to_string(req.session_id) + " has already ended");
          if (req.session_id == session_id_ && session_ && session_->status().state != SessionState::Stopped)
            throw std::runtime_error("session " + std::to_string(req.session_id) + " is the running one: abort it");
          db_->setSessionState(req.session_id, session_state::kAborted, 0.0);
        });
        if (!ok && why.empty())
          why = db_error_;
      }
      else if (req.command == "unfinished")
      {
        if (const auto u = guardedDb([&] { return db_->unfinishedSessions(cell_id_); }))
        {
          ok = true;
          for (const auto& s : *u)
            why += (why.empty() ? "" : ", ") + std::to_string(s.id);
          why = "unfinished sessions: " + (why.empty() ? std::string("none") : why);
        }
      }
      else if (!session_)
        why = "no strategy loaded";
      else if (req.command == "start")
      {
        ok = session_->start(t, &why);
        if (ok)
          requestSafetyStart(who);
      }
      else if (req.command == "pause")
        ok = session_->pause(t, &why);
      else if (req.command == "resume")
      {
        ok = session_->resume(t, &why);
        if (ok)
          requestSafetyStart(who);
      }
      else if (req.command == "intervene")
        ok = session_->intervene(t, &why);
      else if (req.command == "confirm")
        ok = session_->confirm(t, &why);
      else if (req.command == "abort")
        ok = session_->abort(t, "aborted by " + who);
      else if (req.command == "set_parameter")
        ok = session_->setParameter(req.step, req.name, req.value, req.supervisor, &why);
      else
        why = "unknown command '" + req.command + "' (load, start, pause, resume, intervene, confirm, abort, set_parameter, close, unfinished)";
      res.ok = ok;
      res.message = ok ? (why.empty() ? req.command + ": done" : why) : req.command + " refused: " + why;
      res.session_id = session_id_;
      audit(req.command + (ok ? "" : " (refused)"),
            req.command == "set_parameter" ? "step " + std::to_string(req.step) + " " + req.name + " = " + formatValue(req.value)
                                           : res.message,
            who);
      if (!ok)
        message(cell_msgs::ProcessMessage::WARNING, res.message);
      if (session_)
        recordEvents();
      publishState();
    }
    catch (const std::exception& e)
    {
      res.ok = false;
      res.message = std::string("error: ") + e.what();
    }
    return true;
  }

  // ---------------------------------------------------------------------------------------------
  // What the HMI and the terminal see.

  void message(std::uint8_t severity, const std::string& text)
  {
    cell_msgs::ProcessMessagePtr m(new cell_msgs::ProcessMessage);
    m->header.stamp = ros::Time::now();
    m->severity = severity;
    m->source = "session";
    m->text = text;
    m->session_id = session_id_;
    message_pub_.publish(m);
    if (severity == cell_msgs::ProcessMessage::ERROR)
      ROS_ERROR("process: %s", text.c_str());
    else if (severity == cell_msgs::ProcessMessage::WARNING)
      ROS_WARN("process: %s", text.c_str());
    else
      ROS_INFO("process: %s", text.c_str());
  }

  void publishState()
  {
    cell_msgs::SessionStatePtr m(new cell_msgs::SessionState);
    m->header.stamp = ros::Time::now();
    m->session_id = session_id_;
    m->database = db_ ? db_->url() : url_;
    m->database_ok = db_ok_;
    m->last_sa_um = last_sa_um_;
    m->current = -1;
    if (!session_)
    {
      m->state = "none";
      state_pub_.publish(m);
      return;
    }
    const SessionStatus s = session_->status();
    m->strategy = strategy_->name;
    m->part = strategy_->part.name;
    m->target_sa_um = strategy_->target_sa_um;
    m->modality = modalityName(s.modality);
    m->state = s.state == SessionState::AwaitingConfirm ? "awaiting_confirm" : token(sessionStateName(s.state));
    m->progress = s.progress;
    m->reason = s.reason;
    for (std::size_t k = 0; k < s.order.size(); ++k)
    {
      const StepStatus& st = s.steps.at(s.order[k]);
      if (s.current && *s.current == st.index)
        m->current = static_cast<int>(k);
      cell_msgs::ProcessStep p;
      p.id = st.id;
      p.phase = phaseName(st.phase);
      if (st.index < strategy_->steps.size())
      {
        const StepSpec& spec = strategy_->steps[st.index];
        p.tool = spec.tool;
        p.holder = spec.holder;
        p.module = spec.module;
        p.procedure = spec.procedure;
        for (const auto& ps : spec.parameters)
        {
          p.parameter_names.push_back(ps.name);
          const auto v = st.parameters.find(ps.name);
          p.parameter_values.push_back(v == st.parameters.end() ? ps.value : v->second);
          p.parameter_editable.push_back(ps.editable);
          p.parameter_min.push_back(ps.min);
          p.parameter_max.push_back(ps.max);
        }
      }
      p.state = token(stepStateName(st.state));
      p.stage = st.stage;
      p.reason = st.reason;
      p.progress = st.progress;
      p.intervention = st.intervention;
      p.started_s = st.started_s < 0 ? 0.0 : st.started_s;
      p.ended_s = st.ended_s < 0 ? 0.0 : st.ended_s;
      m->steps.push_back(p);
    }
    state_pub_.publish(m);
  }

  ros::NodeHandle nh_, pnh_;
  Catalogue catalogue_;
  Thresholds thresholds_;
  std::string url_, cell_id_, user_;
  std::string session_user_;  // who asked for the load being done (the service's user)
  std::unique_ptr<Database> db_;
  bool db_ok_ = true;
  static constexpr std::size_t kMaxBacklog = 100000;
  static constexpr double kBacklogRetryS = 2.0;
  std::deque<std::pair<std::string, std::function<void()>>> backlog_;
  std::uint64_t backlog_lost_ = 0;
  double next_backlog_try_s_ = 0.0;
  std::string db_error_;
  std::vector<std::string> entry_doors_;
  double door_timeout_s_ = 20.0, phase_timeout_s_ = 5.0;

  std::optional<Session> session_;
  std::optional<Strategy> strategy_;
  std::map<std::string, rapid::Module> modules_;  // by the lower-case stem of the module's file
  std::int64_t session_id_ = 0;
  std::map<std::size_t, std::int64_t> step_runs_;  // step index -> its latest run in the database
  bool autostart_ = false;

  CellView view_;            // the latest of each input
  InputArrivals arrivals_;   // when each arrived (steady)
  double input_max_age_s_ = 1.0;
  bool have_io_ = false;
  std::vector<std::string> open_doors_;
  double last_sa_um_ = 0.0;
  double last_track_m_ = 0.0;

  std::map<std::uint64_t, Outstanding> requests_;                  // session request id -> what is out
  std::map<std::uint32_t, std::uint64_t> program_requests_;        // program command id -> session request
  std::map<std::uint32_t, std::uint64_t> phase_requests_;          // safety request id -> session request
  std::map<std::uint32_t, std::uint64_t> measurement_for_program_; // QA program id -> session request
  std::map<std::uint64_t, double> retry_at_;                      // session request -> when to send it again
  std::uint32_t program_id_ = 0, safety_request_id_ = 0;

  safety_channel::TelegramPublisher<cell_msgs::RobotProgramCommand> program_tx_;
  safety_channel::TelegramPublisher<cell_msgs::SafetyRequest> safety_tx_;
  ros::Publisher state_pub_, message_pub_, door_pub_;
  ros::Subscriber io_sub_, safety_sub_, phase_sub_, events_sub_, scanners_sub_, program_sub_, qa_sub_;
  ros::ServiceServer command_srv_;
  ros::SteadyTimer timer_;
};

}  // namespace cell_process

int main(int argc, char** argv)
{
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come, also through a pipe
  ros::init(argc, argv, "session_executor");
  try
  {
    cell_process::SessionExecutor executor;
    ros::spin();  // one thread: callbacks, the timer and the service never run at the same time
  }
  catch (const std::exception& e)
  {
    return 1;
  }
  return 0;
}
