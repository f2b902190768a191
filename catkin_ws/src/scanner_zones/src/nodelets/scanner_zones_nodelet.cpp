// ScannerZones: both laser scanners together (paper section 4.2), a thin layer over
// scanner_zones::ScannerZones.
//
// Subscribes: <scanner>/scan (sensor_msgs/LaserScan) for each of ~scanners, joint_states,
//             cell/io (doors, mounted tool), TF from `cell` to <scanner>_link, /robot_description,
//             /cell_sensors/scanners/<scanner>/* (the scanners' layout, config/sensors.yaml);
//             the phase (SO, QA, AF, FP, MF; unknown until the first) only as telegrams of the
//             black channel (safety_channel) on safety/phase_telegram: cell_msgs/SafetyRequest
//             SET_PHASE from one of ~phase_senders (/safety_manager), since it chooses the zone
//             bank (a plain topic would let anyone switch the protective zone).
// Publishes:  scanner_zones/state (cell_msgs/ScannerZones) on every scan, and from a steady
//             timer (~watchdog_rate_hz) whenever no scan has come for a scan period, so that a
//             silent scanner still reads as a fault; each of them also as a telegram on
//             scanner_zones/state_telegram to ~telegram_receiver (/safety_manager), which is what
//             the safety manager acts on (the plain topic: display, plots, tests);
//             scanner_zones/markers (zones, reference, clusters, persons, the robot's footprint,
//             at ~markers_rate_hz); <scanner>/health (cell_msgs/SensorHealth) per scan; /diagnostics.
// Every input is checked first: a scan against its scanner's layout (checkScan), in
// <scanner>_link, its stamp not more than ~max_future_stamp_s ahead of the clock (going back:
// the health's "stamp went backwards"); joint states with matching names and finite positions,
// not going back; cell/io with matching lists and a known tool. A rejected scan is a malformed
// scan of that scanner's health, a rejected joint state leaves the reference unknown, a rejected
// cell/io is a fault until a good one; a rejected phase telegram is counted. Each counted per
// input in /diagnostics with the last reason, with a throttled error. No exception leaves a
// callback.
// Parameters: ~config_file (config/scanner_zones.yaml, required), ~key_file (the cell's key,
//             required), ~telegram_receiver, ~phase_senders, ~telegram_max_age_s (0.1),
//             ~max_future_stamp_s (0.1), ~robot_root_link,
//             ~tool_mount_link, ~tools, ~watchdog_rate_hz (20), ~markers_rate_hz (10),
//             ~watchdog_override_s (0: the config's health.max_age_s and max_joint_age_s),
//             ~max_scan_skew_override_s (0: the config's max_scan_skew_s); a replay widens them.
// Safety inputs are subscribed at start (never lazily); a bad configuration refuses to start,
// naming the parameter or key.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CellIO.h>
#include <cell_msgs/ScannerZones.h>
#include <cell_msgs/SensorHealth.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <sensor_msgs/JointState.h>
#include <cell_msgs/SafetyRequest.h>
#include <safety_channel/ros_channel.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include "safety_channel/ros_node.h"
#include "safety_channel/checked_tf_listener.h"
#include "safety_channel/ros_params.h"
#include "safety_channel/ros_diagnostics.h"
#include "cell_model/joint_states.h"
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include "cell_model/input_checks.h"
#include "scanner_zones/scanner_zones.h"

namespace scanner_zones
{

namespace
{

using safety_channel::kRecentFaultS;
using safety_channel::steadyNow;

bool knownPhase(const std::string& p) { return p == "SO" || p == "QA" || p == "AF" || p == "FP" || p == "MF"; }

geometry_msgs::Point point(const Eigen::Vector2d& p, double z = 0.0)
{
  geometry_msgs::Point out;
  out.x = p.x();
  out.y = p.y();
  out.z = z;
  return out;
}

}  // namespace

class ScannerZonesNodelet : public nodelet::Nodelet
{
private:
  [[noreturn]] void fail(const std::string& why) { safety_channel::failStartup(getName(), why); }

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string config_file, description, receiver = "/safety_manager";
    std::string root_link = "track_carriage", mount_link = "tool_mount";
    std::vector<std::string> tools{ "spindle", "fluidjet_lance", "qa_head" };
    std::vector<std::string> phase_senders{ "/safety_manager" };
    double watchdog_rate = 20.0, markers_rate = 10.0, telegram_max_age = 0.1, max_future = 0.1;
    double watchdog_override = 0.0, skew_override = 0.0;
    std::stringstream text;
    try
    {
      // Every key strictly: a misspelt one refuses to start, naming it. The zones file itself is
      // parsed strictly by parseScannerZonesConfig.
      cell_model::ConfigReader r = safety_channel::privateConfig(pnh, getName());
      r.require("config_file", config_file);
      r.getNonEmpty("robot_root_link", root_link);
      r.getNonEmpty("tool_mount_link", mount_link);
      r.get("tools", tools);
      // The scanners' frames as their drivers stamp them (launch/hardware.launch: <scanner>_scan),
      // in the order of the zones file's `scanners`; <scanner>_link unless given.
      r.get("scanner_frames", scanner_frames_);
      r.get("watchdog_rate_hz", watchdog_rate, cell_model::Range::leftOpen(0.0, 1000.0));
      r.get("markers_rate_hz", markers_rate, cell_model::Range::leftOpen(0.0, 100.0));
      r.getNonEmpty("telegram_receiver", receiver);
      r.get("phase_senders", phase_senders);
      r.check(!phase_senders.empty() && std::none_of(phase_senders.begin(), phase_senders.end(), [](const std::string& n) { return n.empty(); }),
              "parameter ~phase_senders must name at least one sender (the safety manager's nodelet)");
      r.get("telegram_max_age_s", telegram_max_age, cell_model::Range::leftOpen(0.0, 10.0));
      r.get("max_future_stamp_s", max_future, cell_model::Range::leftOpen(0.0, 1.0));
      // A replay (launch/replay.launch) widens the steady-time watchdogs: there they would judge
      // the player and the machine, not the scanners; and the scanners' skew: a bag holds the
      // messages in the order the recorder got them, not in the order of their stamps.
      r.get("watchdog_override_s", watchdog_override, cell_model::Range::closed(0.0, 5.0));
      r.get("max_scan_skew_override_s", skew_override, cell_model::Range::closed(0.0, 1.0));
      r.allow("key_file");
      safety_channel::finishConfig(r);
      std::ifstream in(config_file);
      if (!in)
        fail("parameter ~config_file: cannot read '" + config_file + "'");
      text << in.rdbuf();
      // The scanners' configuration checksum: the zones file as written, and the parameters in force.
      config_hash_ = cell_model::ConfigReader::digest(text.str() + "\n" + r.effectiveText());
    }
    catch (const std::invalid_argument& e)
    {
      fail(e.what());
    }
    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    safety_channel::Key key;
    try
    {
      key = safety_channel::loadKeyFromParam(pnh);
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }
    safety_channel::ReceiverConfig phase_config;
    phase_config.senders = phase_senders;
    phase_config.max_age_s = telegram_max_age;
    tools_ = tools;
    try
    {
      ScannerZonesConfig config = parseScannerZonesConfig(text.str());
      if (watchdog_override > 0.0)
      {
        config.health.max_age_s = watchdog_override;
        config.max_joint_age_s = watchdog_override;
      }
      if (skew_override > 0.0)
        config.max_scan_skew_s = skew_override;
      std::vector<ScannerConfig> scanners;
      double height = NAN;
      for (const auto& name : config.scanners)
      {
        const std::string ns = "/cell_sensors/scanners/" + name + "/";
        ScannerConfig s;
        s.name = name;
        double angle_max = 0.0;
        std::vector<double> xyz;
        if (!nh.getParam(ns + "angle_min_rad", s.angle_min_rad) || !nh.getParam(ns + "angle_max_rad", angle_max) ||
            !nh.getParam(ns + "angle_increment_rad", s.angle_increment_rad) || !nh.getParam(ns + "range_min_m", s.range_min_m) ||
            !nh.getParam(ns + "range_max_m", s.range_max_m) || !nh.getParam(ns + "xyz", xyz) || xyz.size() != 3)
          throw std::invalid_argument("parameters " + ns + "{angle_min_rad, angle_max_rad, angle_increment_rad, range_min_m, "
                                      "range_max_m, xyz} are required (config/sensors.yaml)");
        if (!(s.angle_increment_rad > 0.0))
          throw std::invalid_argument("parameter " + ns + "angle_increment_rad must be > 0");
        s.beams = static_cast<std::size_t>(std::llround((angle_max - s.angle_min_rad) / s.angle_increment_rad)) + 1;
        // One reference serves every scanner: they must scan the same plane.
        if (std::isnan(height))
          height = xyz[2];
        else if (std::abs(xyz[2] - height) > config.reference.band_m)
          throw std::invalid_argument("parameter " + ns + "xyz: the scanners are not at one height (reference.band_m)");
        scanners.push_back(s);
      }
      config.reference.plane_height_m = height;
      model_ = std::make_unique<cell_model::CellModel>(cell_model::CellModel::fromString(description));
      robot_ = std::make_unique<cell_model::RobotParts>(*model_, model_->subtreeLinks(root_link), tools, mount_link);
      core_ = std::make_unique<ScannerZones>(*model_, *robot_, config, scanners);
      scanner_configs_ = scanners;
      if (scanner_frames_.empty())
        for (const auto& s : scanners)
          scanner_frames_.push_back(s.name + "_link");
      if (scanner_frames_.size() != scanners.size())
        throw std::invalid_argument("parameter ~scanner_frames names " + std::to_string(scanner_frames_.size()) + " frames for " +
                                    std::to_string(scanners.size()) + " scanners (the zones file's scanners)");
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }
    std::vector<std::string> inputs{ kJoints, kIO, kPhase };
    for (const auto& s : scanner_configs_)
    {
      inputs.push_back(s.name + "/scan");
      scan_stamps_.emplace_back(max_future);
    }
    faults_ = cell_model::InputFaults(inputs);
    // A joint state older than the newest is a fault (the next one is taken afresh).
    joint_stamps_ = cell_model::StampCheck(max_future, 0.0);
    io_stamps_ = cell_model::StampCheck(max_future, std::numeric_limits<double>::infinity(), true);  // a state, often latched without a stamp
    tf_ = safety_channel::SharedTransforms::get();
    state_pub_ = nh.advertise<cell_msgs::ScannerZones>("scanner_zones/state", 20);
    state_telegram_.start(nh, "scanner_zones/state_telegram", getName(), key, receiver);
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("scanner_zones/markers", 2);
    for (std::size_t i = 0; i < core_->scannerCount(); ++i)
      health_pubs_.push_back(nh.advertise<cell_msgs::SensorHealth>(core_->config().scanners[i] + "/health", 10));
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());  // statuses under this nodelet's name, not the manager's
    output_diag_ = std::make_unique<safety_channel::OutputDiagnostic>(*updater_, "scanner_zones/state", watchdog_rate, 5000.0, 0.5);
    updater_->setHardwareID("laser scanners");
    updater_->add("scanner zones", this, &ScannerZonesNodelet::diagnose);
    // Subscriptions last: their callbacks start on the manager's workers at once, while this
    // runs, and use every publisher above (a scan arriving while health_pubs_ was being filled
    // crashed the manager).
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < core_->scannerCount(); ++i)
    {
      boost::function<void(const sensor_msgs::LaserScanConstPtr&)> cb = [this, i](const sensor_msgs::LaserScanConstPtr& m) {
        onScan(i, m);
      };
      scan_subs_.push_back(nh.subscribe<sensor_msgs::LaserScan>(core_->config().scanners[i] + "/scan", 10, cb, ros::VoidConstPtr(),
                                                                  ros::TransportHints().tcpNoDelay()));
    }
    joint_sub_ = nh.subscribe("joint_states", 50, &ScannerZonesNodelet::onJointState, this, ros::TransportHints().tcpNoDelay());
    io_sub_ = nh.subscribe("cell/io", 5, &ScannerZonesNodelet::onCellIO, this);
    // The phase only from the black channel: it switches the protective zone.
    phase_rx_.start(
        nh, "safety/phase_telegram", getName(), key, phase_config,
        [this](const cell_msgs::SafetyRequestConstPtr& m, const std::string& sender) { onPhase(m, sender); },
        [this](safety_channel::Verdict, const std::string& why) {
          std::lock_guard<std::mutex> lock(mutex_);
          reject(kPhase, "telegram rejected: " + why);
        });
    watchdog_ = nh.createSteadyTimer(ros::WallDuration(1.0 / watchdog_rate), [this](const ros::SteadyTimerEvent&) { onWatchdog(); });
    markers_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0 / markers_rate), [this](const ros::SteadyTimerEvent&) {
      guarded("markers timer", [this] {
        publishMarkers();
        updater_->force_update();
      });
    });
    NODELET_INFO("scanner zones: %zu scanners, %zu zone banks, scan plane at %.2f m", core_->scannerCount(),
                 core_->config().zones.banks.size(), core_->config().reference.plane_height_m);
  }

  // Runs a callback's body; what it throws is counted for `input` and logged, never passed to
  // the manager. Takes mutex_ only to count.
  template <class F>
  void guarded(const std::string& input, F&& body)
  {
    try
    {
      body();
    }
    catch (const std::exception& e)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(input, std::string("callback failed: ") + e.what());
    }
    catch (...)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(input, "callback failed: unknown exception");
    }
  }

  // A rejected input: counted and logged (throttled). Caller holds mutex_.
  void reject(const std::string& input, const std::string& why)
  {
    faults_.reject(input, why, steadyNow());
    NODELET_ERROR_THROTTLE(1.0, "scanner zones: %s rejected: %s", input.c_str(), why.c_str());
  }

  void onScan(std::size_t index, const sensor_msgs::LaserScanConstPtr& m)
  {
    const std::string input = scanner_configs_.at(index).name + "/scan";
    guarded(input, [&] {
      const double arrival = steadyNow();
      const ScannerConfig& config = scanner_configs_[index];
      const std::string& frame = scanner_frames_[index];
      std::string problem = checkScan(config, scanFields(*m));
      if (problem.empty())
        problem = cell_model::checkFrame(m->header.frame_id, frame);
      std::optional<Eigen::Isometry3d> pose;
      std::string tf_problem;
      if (problem.empty())
        try
        {
          pose = tf2::transformToEigen(tf_->buffer().lookupTransform("cell", frame, ros::Time(0)));
        }
        catch (const tf2::TransformException& e)
        {
          tf_problem = e.what();
        }
      std::lock_guard<std::mutex> lock(mutex_);
      if (problem.empty())
        problem = scan_stamps_[index].check(m->header.stamp.toSec(), ros::Time::now().toSec());
      // The reference follows the newest joint state, once per scan rather than per joint state.
      applyJoints();
      if (!problem.empty())
      {
        core_->onBadScan(index, arrival, problem);
        reject(input, problem);
      }
      else
      {
        faults_.accept(input);
        core_->onScan(index, m->header.stamp.toSec(), arrival, { m->angle_min, m->angle_increment, m->ranges.size() }, m->ranges,
                      pose);
      }
      if (!tf_problem.empty())
        NODELET_ERROR_THROTTLE(1.0, "scanner zones: %s: no TF: %s", config.name.c_str(), tf_problem.c_str());
      publishState(arrival);
    });
  }

  // The newest joint state (or why it was rejected) to the core. Caller holds mutex_.
  void applyJoints()
  {
    // A description whose root is not the cell frame (a stock support package) is placed by TF.
    if (model_->rootLink() != "cell")
      try
      {
        core_->setRootPose(tf2::transformToEigen(tf_->buffer().lookupTransform("cell", model_->rootLink(), ros::Time(0))));
      }
      catch (const tf2::TransformException& e)
      {
        core_->onBadJoints("no TF from cell to the description's root '" + model_->rootLink() + "': " + e.what());
        return;
      }
    if (!joints_problem_.empty())
      core_->onBadJoints(joints_problem_);
    else if (joints_.has_value())
      core_->onJoints(*joints_, tool_, joints_arrival_);
  }

  void onJointState(const sensor_msgs::JointStateConstPtr& m)
  {
    guarded(kJoints, [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      std::string problem = cell_model::checkJointState(*m);
      if (problem.empty())
        problem = joint_stamps_.check(m->header.stamp.toSec(), ros::Time::now().toSec());
      joints_problem_ = problem;
      if (!problem.empty())
      {
        reject(kJoints, problem);
        return;
      }
      faults_.accept(kJoints);
      // Merged per name (the robot driver and the door PLC publish separately): the reference
      // follows the robot's joints, as old as the oldest of them.
      const double now = steadyNow();
      merged_joints_.add(m->name, m->position, m->header.stamp.toSec(), now);
      const std::string missing = merged_joints_.stale(robot_->requiredJoints(), now, cell_model::JointAges{ 1e9, {} });
      if (!missing.empty())
      {
        joints_problem_ = "joint states: " + missing;
        return;
      }
      double oldest = now;
      for (const auto& j : robot_->requiredJoints())
        oldest = std::min(oldest, merged_joints_.joints().at(j).arrival_s);
      joints_ = merged_joints_.positions();
      joints_arrival_ = oldest;
    });
  }

  void onCellIO(const cell_msgs::CellIOConstPtr& m)
  {
    guarded(kIO, [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      std::string problem = cell_model::checkCellIO(*m, tools_);
      if (problem.empty())
        problem = io_stamps_.check(m->header.stamp.toSec(), ros::Time::now().toSec());
      io_problem_ = problem;
      if (!problem.empty())
      {
        core_->onBadCellState(problem);
        reject(kIO, problem);
        return;
      }
      faults_.accept(kIO);
      bool open = m->door_closed.empty();  // no door switches: take them as open
      for (const bool closed : m->door_closed)
        open = open || !closed;
      doors_open_ = open;
      tool_ = m->mounted_tool;
      core_->setCellState(*doors_open_, phase_);
    });
  }

  // An accepted telegram (the channel has checked its sender, number, age and check value).
  void onPhase(const cell_msgs::SafetyRequestConstPtr& m, const std::string& sender)
  {
    guarded(kPhase, [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      if (m->request != cell_msgs::SafetyRequest::SET_PHASE || !knownPhase(m->phase))
      {
        reject(kPhase, "from " + sender + ": request " + std::to_string(m->request) + " phase '" + m->phase +
                           "' is not SET_PHASE with one of SO, QA, AF, FP, MF");
        return;
      }
      faults_.accept(kPhase);
      if (m->phase != phase_)
        NODELET_INFO("scanner zones: phase %s (from %s)", m->phase.c_str(), sender.c_str());
      phase_ = m->phase;
      if (have_io())
      {
        core_->setCellState(*doors_open_, phase_);
        if (!io_problem_.empty())
          core_->onBadCellState(io_problem_);  // the cell/io after the good one is still bad
      }
    });
  }

  bool have_io() const { return doors_open_.has_value(); }

  void onWatchdog()
  {
    guarded("watchdog", [this] {
      const double now = steadyNow();
      std::lock_guard<std::mutex> lock(mutex_);
      if (now - last_published_ > core_->config().health.max_age_s / 2.0)
        publishState(now);
    });
  }

  // Caller holds mutex_.
  void publishState(double now)
  {
    last_ = core_->evaluate(now);
    last_published_ = now;
    const Evaluation& e = last_;
    cell_msgs::ScannerZonesPtr msg(new cell_msgs::ScannerZones);
    msg->header.stamp = e.stamp_s > 0.0 ? ros::Time(e.stamp_s) : ros::Time(0);
    msg->header.frame_id = "cell";
    msg->config_hash = config_hash_;
    msg->ok = e.ok;
    msg->reasons = e.reasons;
    msg->bank = e.bank;
    msg->protective_intruded = e.protective_intruded;
    msg->warning_zones = e.warning_zones;
    for (const bool w : e.warning_intruded)
      msg->warning_intruded.push_back(w);
    msg->persons_in_cabin = static_cast<std::uint32_t>(e.persons_in_cabin);
    msg->min_robot_distance_m = e.min_robot_distance_m;
    for (const PersonReport& r : e.persons)
    {
      cell_msgs::ScannerPerson p;
      p.id = static_cast<std::uint32_t>(r.track.id);
      p.position = point(r.track.person.position);
      p.legs = static_cast<std::uint8_t>(r.track.unseen_s > 0.0 ? 0 : r.track.person.clusters.size());
      p.width_m = r.track.person.width_m;
      p.unseen_s = r.track.unseen_s;
      p.inside_cabin = r.inside_cabin;
      p.in_protective_zone = r.in_protective_zone;
      p.warning_zones = r.warning_zones;
      p.robot_distance_m = r.robot_distance_m;
      msg->persons.push_back(p);
    }
    for (std::size_t i = 0; i < e.health.size(); ++i)
    {
      cell_msgs::SensorHealthPtr h(new cell_msgs::SensorHealth);
      h->header = msg->header;
      h->header.frame_id = scanner_frames_[i];
      h->sensor = core_->config().scanners[i];
      h->ok = e.health[i].ok;
      h->reasons = e.health[i].reasons;
      h->rate_hz = e.health[i].rate_hz;
      h->invalid_fraction = e.health[i].invalid_fraction;
      h->age_s = std::isfinite(e.health[i].age_s) ? e.health[i].age_s : -1.0;
      h->repeats = e.health[i].repeats;
      msg->scanners.push_back(*h);
      health_pubs_[i].publish(h);
    }
    if (!e.ok)
    {
      std::string all;
      for (const auto& r : e.reasons)
        all += (all.empty() ? "" : "; ") + r;
      NODELET_WARN_THROTTLE(2.0, "scanner zones: not trusted: %s", all.c_str());
    }
    // The telegram first: publishing `msg` hands it to the subscribers.
    output_diag_->tick(msg->header.stamp);
    if (!state_telegram_.publish(*msg))
      NODELET_WARN_THROTTLE(10.0, "scanner zones: telegram not sent: %s", state_telegram_.status().c_str());
    state_pub_.publish(msg);  // last touch: the message belongs to the subscribers now
  }

  void publishMarkers()
  {
    if (markers_pub_.getNumSubscribers() == 0)
      return;  // rviz only: the safety outputs above are never lazy
    visualization_msgs::MarkerArrayPtr out(new visualization_msgs::MarkerArray);
    std::lock_guard<std::mutex> lock(mutex_);
    const Evaluation& e = last_;
    int id = 0;
    auto marker = [&](const std::string& ns, int type, float r, float g, float b, float a) {
      visualization_msgs::Marker m;
      m.header.frame_id = "cell";
      m.header.stamp = ros::Time(0);
      m.ns = ns;
      m.id = id++;
      m.type = type;
      m.action = visualization_msgs::Marker::ADD;
      m.pose.orientation.w = 1.0;
      m.color.r = r;
      m.color.g = g;
      m.color.b = b;
      m.color.a = a;
      m.lifetime = ros::Duration(0.5);
      return m;
    };
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    out->markers.push_back(clear);
    const double z = core_->config().reference.plane_height_m;
    auto outline = [&](const Polygon& poly, const std::string& ns, float r, float g, float b, double width) {
      visualization_msgs::Marker m = marker(ns, visualization_msgs::Marker::LINE_STRIP, r, g, b, 1.0f);
      m.scale.x = width;
      for (const auto& v : poly)
        m.points.push_back(point(v, z));
      if (!poly.empty())
        m.points.push_back(point(poly.front(), z));
      out->markers.push_back(m);
    };
    outline(core_->config().zones.cabin.vertices(), "cabin", 0.6f, 0.6f, 0.6f, 0.01);
    for (const ZoneBank& bank : core_->config().zones.banks)
    {
      if (bank.name != e.bank)
        continue;
      outline(bank.protective.vertices(), "protective zone", 1.0f, e.protective_intruded ? 0.0f : 0.5f, 0.0f,
              e.protective_intruded ? 0.04 : 0.02);
      for (std::size_t w = 0; w < bank.warnings.size(); ++w)
      {
        const bool hit = w < e.warning_intruded.size() && e.warning_intruded[w];
        outline(bank.warnings[w].region.vertices(), "warning zones", 1.0f, 0.9f, 0.0f, hit ? 0.03 : 0.01);
      }
    }
    outline(core_->reference().robotFootprint(), "robot footprint", 0.2f, 0.4f, 1.0f, 0.02);
    visualization_msgs::Marker ref = marker("reference", visualization_msgs::Marker::LINE_LIST, 0.3f, 0.8f, 0.3f, 0.8f);
    ref.scale.x = 0.01;
    for (const Polygon& piece : core_->reference().outlines())
      for (std::size_t i = 0; i + 1 < piece.size() || (piece.size() > 2 && i + 1 == piece.size()); ++i)
      {
        ref.points.push_back(point(piece[i], z));
        ref.points.push_back(point(piece[(i + 1) % piece.size()], z));
      }
    out->markers.push_back(ref);
    visualization_msgs::Marker clusters = marker("clusters", visualization_msgs::Marker::POINTS, 1.0f, 0.2f, 0.2f, 1.0f);
    clusters.scale.x = clusters.scale.y = 0.03;
    for (const Cluster& c : e.clusters)
      for (const auto& p : c.points)
        clusters.points.push_back(point(p, z));
    out->markers.push_back(clusters);
    for (const PersonReport& r : e.persons)
    {
      visualization_msgs::Marker body = marker("persons", visualization_msgs::Marker::CYLINDER, 1.0f,
                                               r.in_protective_zone ? 0.0f : 0.6f, 0.0f, 0.6f);
      body.pose.position = point(r.track.person.position, 0.9);
      body.scale.x = body.scale.y = 0.4;
      body.scale.z = 1.8;
      out->markers.push_back(body);
      visualization_msgs::Marker label = marker("persons", visualization_msgs::Marker::TEXT_VIEW_FACING, 1.0f, 1.0f, 1.0f, 1.0f);
      label.pose.position = point(r.track.person.position, 2.0);
      label.scale.z = 0.15;
      std::ostringstream text;
      text.precision(2);
      text << std::fixed << "#" << r.track.id << " d0 " << r.robot_distance_m << " m" << (r.inside_cabin ? "" : " (outside)")
           << (r.track.unseen_s > 0.0 ? " (hidden)" : "");
      label.text = text.str();
      out->markers.push_back(label);
    }
    markers_pub_.publish(out);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const Evaluation& e = last_;
    status.add("configuration hash", config_hash_);
    std::string summary;
    for (const auto& r : e.reasons)
      summary += (summary.empty() ? "" : "; ") + r;
    status.summary(e.ok ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR,
                   e.ok ? "trusted" : summary);
    status.add("zone bank", e.bank);
    status.add("protective zone intruded", e.protective_intruded);
    status.add("persons in the cabin", e.persons_in_cabin);
    status.add("d_0 (m)", e.min_robot_distance_m);
    for (std::size_t i = 0; i < e.health.size(); ++i)
      status.add(core_->config().scanners[i] + " scan rate (Hz)", e.health[i].rate_hz);
    status.add("phase", phase_.empty() ? "unknown" : phase_);
    const auto phase = phase_rx_.counts();
    status.add("phase telegrams accepted", std::to_string(phase.accepted));
    status.add("phase telegrams rejected", std::to_string(phase.rejected));
    if (!phase.last_rejection.empty())
      status.add("phase telegram last rejection", phase.last_rejection);
    status.add("state telegrams (" + state_telegram_.topic() + ")", state_telegram_.status());
    cell_model::addInputFaults(status, faults_);
    if (e.ok)
    {
      const std::string summary = faults_.recentSummary(steadyNow(), kRecentFaultS);
      if (!summary.empty())
        status.summary(diagnostic_msgs::DiagnosticStatus::WARN, summary);
      else if (!state_telegram_.ready())
        status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "state telegrams: " + state_telegram_.status());
    }
  }

  std::unique_ptr<cell_model::CellModel> model_;
  std::unique_ptr<cell_model::RobotParts> robot_;
  static constexpr const char* kJoints = "joint_states";
  static constexpr const char* kIO = "cell/io";
  static constexpr const char* kPhase = "safety/phase_telegram";

  std::unique_ptr<ScannerZones> core_;
  std::vector<std::string> scanner_frames_;      // per scanner, read-only after onInit
  std::vector<ScannerConfig> scanner_configs_;  // as the core has them (read-only after onInit)
  std::vector<std::string> tools_;
  std::string config_hash_;  // the zones file and the parameters in force
  std::shared_ptr<safety_channel::SharedTransforms> tf_;  // the process's one (checked: no /tf message can crash the manager)
  ros::Publisher state_pub_, markers_pub_;
  std::vector<ros::Publisher> health_pubs_;
  std::vector<ros::Subscriber> scan_subs_;
  ros::Subscriber joint_sub_, io_sub_;
  safety_channel::TelegramPublisher<cell_msgs::ScannerZones> state_telegram_;
  safety_channel::TelegramSubscriber<cell_msgs::SafetyRequest> phase_rx_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<safety_channel::OutputDiagnostic> output_diag_;
  ros::SteadyTimer watchdog_, markers_timer_;
  std::mutex mutex_;  // guards everything below and the core
  Evaluation last_;
  double last_published_ = -1e9;
  std::optional<bool> doors_open_;
  cell_model::JointStateMerger merged_joints_;
  std::optional<cell_model::JointPositions> joints_;
  double joints_arrival_ = 0.0;
  std::string tool_, phase_;
  std::string joints_problem_, io_problem_;  // why the newest one was rejected ("" when good)
  std::vector<cell_model::StampCheck> scan_stamps_;  // per scanner
  cell_model::StampCheck joint_stamps_, io_stamps_;
  cell_model::InputFaults faults_;
};

}  // namespace scanner_zones

PLUGINLIB_EXPORT_CLASS(scanner_zones::ScannerZonesNodelet, nodelet::Nodelet)
