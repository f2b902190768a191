// ScannerZones: both laser scanners together (paper section 4.2), a thin layer over
// scanner_zones::ScannerZones.
//
// Subscribes: <scanner>/scan (sensor_msgs/LaserScan) for each of ~scanners, joint_states,
//             cell/io (doors, mounted tool), safety/phase (std_msgs/String: SO, QA, AF, FP, MF;
//             unknown until the first), TF from `cell` to <scanner>_link, /robot_description,
//             /cell_sensors/scanners/<scanner>/* (the scanners' layout, config/sensors.yaml).
// Publishes:  scanner_zones/state (cell_msgs/ScannerZones) on every scan, and from a steady
//             timer (~watchdog_rate_hz) whenever no scan has come for a scan period, so that a
//             silent scanner still reads as a fault; scanner_zones/markers (zones, reference,
//             clusters, persons, the robot's footprint, at ~markers_rate_hz); <scanner>/health
//             (cell_msgs/SensorHealth) per scan; /diagnostics.
// Parameters: ~config_file (config/scanner_zones.yaml, required), ~robot_root_link,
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
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include "scanner_zones/scanner_zones.h"

namespace scanner_zones
{

namespace
{

double steadyNow()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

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
  [[noreturn]] void fail(const std::string& why)
  {
    NODELET_FATAL("%s: %s", getName().c_str(), why.c_str());
    throw std::runtime_error(why);
  }

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string config_file, description;
    if (!pnh.getParam("config_file", config_file))
      fail("parameter ~config_file is required");
    std::ifstream in(config_file);
    if (!in)
      fail("parameter ~config_file: cannot read '" + config_file + "'");
    std::stringstream text;
    text << in.rdbuf();
    std::string root_link = "track_carriage", mount_link = "tool_mount";
    std::vector<std::string> tools{ "spindle", "fluidjet_lance", "qa_head" };
    pnh.param("robot_root_link", root_link, root_link);
    pnh.param("tool_mount_link", mount_link, mount_link);
    pnh.param("tools", tools, tools);
    double watchdog_rate = 20.0, markers_rate = 10.0;
    pnh.param("watchdog_rate_hz", watchdog_rate, watchdog_rate);
    pnh.param("markers_rate_hz", markers_rate, markers_rate);
    if (!(watchdog_rate > 0.0 && watchdog_rate <= 1000.0))
      fail("parameter ~watchdog_rate_hz must be in (0, 1000]");
    if (!(markers_rate > 0.0))
      fail("parameter ~markers_rate_hz must be > 0");
    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    try
    {
      ScannerZonesConfig config = parseScannerZonesConfig(text.str());
      // A replay (launch/replay.launch) widens the steady-time watchdogs: there they would judge
      // the player and the machine, not the scanners.
      double watchdog_override = 0.0;
      pnh.param("watchdog_override_s", watchdog_override, watchdog_override);
      if (watchdog_override < 0.0 || watchdog_override > 5.0)
        fail("parameter ~watchdog_override_s must be in [0, 5] (0: the config's)");
      if (watchdog_override > 0.0)
      {
        config.health.max_age_s = watchdog_override;
        config.max_joint_age_s = watchdog_override;
      }
      // ... and the scanners' skew: a bag holds the messages in the order the recorder got them,
      // not in the order of their stamps.
      double skew_override = 0.0;
      pnh.param("max_scan_skew_override_s", skew_override, skew_override);
      if (skew_override < 0.0 || skew_override > 1.0)
        fail("parameter ~max_scan_skew_override_s must be in [0, 1] (0: the config's)");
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
      robot_ = std::make_unique<depth_safety::RobotParts>(*model_, model_->subtreeLinks(root_link), tools, mount_link);
      core_ = std::make_unique<ScannerZones>(*model_, *robot_, config, scanners);
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }
    tf_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_);
    state_pub_ = nh.advertise<cell_msgs::ScannerZones>("scanner_zones/state", 20);
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("scanner_zones/markers", 2);
    for (std::size_t i = 0; i < core_->scannerCount(); ++i)
      health_pubs_.push_back(nh.advertise<cell_msgs::SensorHealth>(core_->config().scanners[i] + "/health", 10));
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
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
    phase_sub_ = nh.subscribe("safety/phase", 1, &ScannerZonesNodelet::onPhase, this);
    watchdog_ = nh.createWallTimer(ros::WallDuration(1.0 / watchdog_rate), [this](const ros::WallTimerEvent&) { onWatchdog(); });
    markers_timer_ = nh.createWallTimer(ros::WallDuration(1.0 / markers_rate), [this](const ros::WallTimerEvent&) {
      publishMarkers();
      updater_->force_update();
    });
    NODELET_INFO("scanner zones: %zu scanners, %zu zone banks, scan plane at %.2f m", core_->scannerCount(),
                 core_->config().zones.banks.size(), core_->config().reference.plane_height_m);
  }

  void onScan(std::size_t index, const sensor_msgs::LaserScanConstPtr& m)
  {
    const double arrival = steadyNow();
    std::optional<Eigen::Isometry3d> pose;
    std::string tf_problem;
    try
    {
      pose = tf2::transformToEigen(tf_->lookupTransform("cell", m->header.frame_id, ros::Time(0)));
    }
    catch (const tf2::TransformException& e)
    {
      tf_problem = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string& name = core_->config().scanners[index];
    // The reference follows the newest joint state, once per scan rather than per joint state.
    if (joints_.has_value())
      core_->onJoints(*joints_, tool_, joints_arrival_);
    if (m->header.frame_id != name + "_link")
      core_->onBadScan(index, arrival, "frame_id '" + m->header.frame_id + "', expected '" + name + "_link'");
    else
      core_->onScan(index, m->header.stamp.toSec(), arrival, { m->angle_min, m->angle_increment, m->ranges.size() }, m->ranges,
                    pose);
    if (!tf_problem.empty())
      NODELET_ERROR_THROTTLE(1.0, "scanner zones: %s: no TF: %s", name.c_str(), tf_problem.c_str());
    publishState(arrival);
  }

  void onJointState(const sensor_msgs::JointStateConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cell_model::JointPositions q;
    if (m->name.size() != m->position.size())
      NODELET_ERROR_THROTTLE(1.0, "scanner zones: a joint state has %zu names and %zu positions", m->name.size(), m->position.size());
    else
      for (std::size_t i = 0; i < m->name.size(); ++i)
        q[m->name[i]] = m->position[i];
    joints_ = q;  // empty when malformed: the reference then says it cannot follow
    joints_arrival_ = steadyNow();
  }

  void onCellIO(const cell_msgs::CellIOConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    bool open = m->door_closed.empty();  // no door switches: take them as open
    for (const bool closed : m->door_closed)
      open = open || !closed;
    doors_open_ = open;
    tool_ = m->mounted_tool;
    core_->setCellState(*doors_open_, phase_);
  }

  void onPhase(const std_msgs::StringConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    phase_ = m->data;
    if (have_io())
      core_->setCellState(*doors_open_, phase_);
  }

  bool have_io() const { return doors_open_.has_value(); }

  void onWatchdog()
  {
    const double now = steadyNow();
    std::lock_guard<std::mutex> lock(mutex_);
    if (now - last_published_ > core_->config().health.max_age_s / 2.0)
      publishState(now);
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
      h->header.frame_id = core_->config().scanners[i] + "_link";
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
  }

  std::unique_ptr<cell_model::CellModel> model_;
  std::unique_ptr<depth_safety::RobotParts> robot_;
  std::unique_ptr<ScannerZones> core_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher state_pub_, markers_pub_;
  std::vector<ros::Publisher> health_pubs_;
  std::vector<ros::Subscriber> scan_subs_;
  ros::Subscriber joint_sub_, io_sub_, phase_sub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer watchdog_, markers_timer_;
  std::mutex mutex_;  // guards everything below and the core
  Evaluation last_;
  double last_published_ = -1e9;
  std::optional<bool> doors_open_;
  std::optional<cell_model::JointPositions> joints_;
  double joints_arrival_ = 0.0;
  std::string tool_, phase_;
};

}  // namespace scanner_zones

PLUGINLIB_EXPORT_CLASS(scanner_zones::ScannerZonesNodelet, nodelet::Nodelet)
