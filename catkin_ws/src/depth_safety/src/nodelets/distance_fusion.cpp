// DistanceFusion: the minimum distance over the working inner cameras, the ISO/TS 15066
// protective separation distance and the discontinuity check
// (section 6.3), for the safety manager; rviz markers of the closest pair and the surveillance
// region.
//
// Subscribes: <camera>/distance (cell_msgs/CameraDistance) and <camera>/health (SensorHealth) for
//             each of ~cameras; robot/status (the TCP speed for S_p).
// Publishes:  depth_safety/distance (cell_msgs/FusedDistance) on every camera distance, and from a
//             steady timer at ~min_rate_hz_fused when none comes (then invalid, saying why);
//             each of them also as a telegram of the black channel (safety_channel) on
//             depth_safety/distance_telegram, to ~telegram_receiver (/safety_manager): that is
//             what the safety manager acts on, the plain topic is for display, plots and tests;
//             depth_safety/markers (visualization_msgs/MarkerArray) at ~marker_rate_hz; /diagnostics.
// The cell's key comes from ~key_file; without it the nodelet refuses to start.
// Every input is checked first (input_checks.h): a camera distance must name its camera, be in
// ~fixed_frame with its frame in the camera's optical frame, carry finite points and distances,
// a rho of at least the fusion's, and stamps not more than ~max_future_stamp_s ahead of the clock
// nor more than ~max_stamp_step_back_s behind the camera's newest; a health report must name its
// camera and be ok only without reasons; a robot status must carry a finite speed >= 0. A
// rejected distance or health report makes that camera unusable until the next good one (with
// the reason in the fused distance's reasons); a rejected robot status makes the fused distance
// invalid while S_p raises d_min (use_for_d_min). Counted per input in /diagnostics.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/RobotStatus.h>
#include <cell_msgs/SensorHealth.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <visualization_msgs/MarkerArray.h>

#include <tf2_eigen/tf2_eigen.h>

#include <boost/function.hpp>
#include <memory>
#include <mutex>

#include <safety_channel/ros_channel.h>

#include "depth_safety/distance_fusion.h"
#include "cell_model/input_checks.h"

#include "nodelet_common.h"
#include "safety_channel/ros_diagnostics.h"

namespace depth_safety
{
namespace
{

// No robot of the cell moves its TCP faster (mm/s): a larger speed is a corrupted status.
constexpr double kMaxTcpSpeedMmS = 10000.0;

bool finite(const geometry_msgs::Point& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

Eigen::Vector3d fromMsg(const geometry_msgs::Point& p)
{
  Eigen::Vector3d v;
  tf2::fromMsg(p, v);
  return v;
}

std::string joined(const std::vector<std::string>& v)
{
  std::string s;
  for (const auto& x : v)
    s += (s.empty() ? "" : "; ") + x;
  return s;
}

}  // namespace

class DistanceFusionNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string receiver = "/safety_manager";
    const DepthSafetyConfig config = readDepthNodeletConfig(pnh, getName(), config_hash_, [&](cell_model::ConfigReader& r) {
      r.getNonEmpty("telegram_receiver", receiver);
      // The cameras' frames as their drivers name them (launch/hardware.launch: kinect2_bridge's
      // <camera>_ir_optical_frame), in the order of `cameras`; <camera>_depth_optical_frame unless given.
      r.get("optical_frames", optical_frames_);
      r.allow("key_file");
    });
    const FusionConfig& c = config.fusion;
    if (optical_frames_.empty())
      for (const auto& camera : c.cameras)
        optical_frames_.push_back(camera + "_depth_optical_frame");
    if (optical_frames_.size() != c.cameras.size())
      fail("parameter ~optical_frames names " + std::to_string(optical_frames_.size()) + " frames for " +
           std::to_string(c.cameras.size()) + " cameras (~cameras)");
    const double min_rate = config.min_rate_hz_fused, marker_rate = config.marker_rate_hz, max_future = config.max_future_stamp_s,
                 max_back = config.max_stamp_step_back_s;
    fixed_frame_ = config.fixed_frame;
    try
    {
      fusion_ = std::make_unique<DistanceFusion>(c);
    }
    catch (const std::invalid_argument& e)
    {
      fail(e.what());
    }
    marker_period_s_ = 1.0 / marker_rate;
    period_s_ = 1.0 / min_rate;
    safety_channel::Key key;
    try
    {
      key = safety_channel::loadKeyFromParam(pnh);
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }
    std::vector<std::string> inputs{ kStatus };
    for (const auto& camera : c.cameras)
    {
      distance_stamps_.emplace_back(max_future, max_back);
      health_stamps_.emplace_back(max_future, std::numeric_limits<double>::infinity(), true);
      inputs.push_back(camera + "/distance");
      inputs.push_back(camera + "/health");
    }
    faults_ = cell_model::InputFaults(inputs);
    status_stamps_ = cell_model::StampCheck(max_future, std::numeric_limits<double>::infinity(), true);  // only its speed is used
    pub_ = nh.advertise<cell_msgs::FusedDistance>("depth_safety/distance", 50);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());  // before the subscriptions: the callbacks tick output_diag_; statuses under this nodelet's name, not the manager's
    output_diag_ = std::make_unique<safety_channel::OutputDiagnostic>(*updater_, "depth_safety/distance", min_rate, 5000.0, 0.5);
    telegram_.start(nh, "depth_safety/distance_telegram", getName(), key, receiver);
    // The markers take their colours from the safety manager's thresholds in safety/state, which
    // comes at the rate of the manager's evaluations (hundreds a second): subscribed only while
    // someone (rviz) watches the markers. Not a safety input.
    const ros::SubscriberStatusCallback watch_markers = [this](const ros::SingleSubscriberPublisher&) { watchMarkers(); };
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("depth_safety/markers", 2, watch_markers, watch_markers);
    nh_ = nh;
    for (std::size_t i = 0; i < c.cameras.size(); ++i)
    {
      // Never lazy: the fusion is on the safety path.
      boost::function<void(const cell_msgs::CameraDistanceConstPtr&)> on_distance =
          [this, i](const cell_msgs::CameraDistanceConstPtr& m) { onDistance(i, m); };
      boost::function<void(const cell_msgs::SensorHealthConstPtr&)> on_health =
          [this, i](const cell_msgs::SensorHealthConstPtr& m) { onHealth(i, m); };
      subs_.push_back(nh.subscribe<cell_msgs::CameraDistance>(c.cameras[i] + "/distance", 20, on_distance,
                                                              ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
      subs_.push_back(nh.subscribe<cell_msgs::SensorHealth>(c.cameras[i] + "/health", 10, on_health));
    }
    subs_.push_back(nh.subscribe("robot/status", 10, &DistanceFusionNodelet::onStatus, this));
    updater_->setHardwareID("inner cameras");
    updater_->add("depth distance fusion", this, &DistanceFusionNodelet::diagnose);
    timer_ = nh.createSteadyTimer(ros::WallDuration(1.0 / min_rate), [this](const ros::SteadyTimerEvent&) { onTimer(); });
    NODELET_INFO("distance fusion over %zu cameras: rho %.3f m, S_p %s", c.cameras.size(), c.rho_m,
                 c.separation.use_for_d_min ? "raises the safety manager's d_min" : "computed, not used");
  }

  [[noreturn]] void fail(const std::string& why) { failStartup(getName(), why); }

  // A rejected input: counted and logged (throttled). Caller holds mutex_.
  void reject(const std::string& input, const std::string& why)
  {
    faults_.reject(input, why, steadyNow());
    NODELET_ERROR_THROTTLE(1.0, "distance fusion: %s rejected: %s", input.c_str(), why.c_str());
  }

  // Why a camera's distance cannot be used ("" when it can). An invalid one is checked only for
  // whose it is and its stamp (it stamps the fused distance): it can only make the fusion
  // stricter. Caller holds mutex_.
  std::string distanceProblem(std::size_t camera, const cell_msgs::CameraDistance& m)
  {
    const std::string& name = fusion_->config().cameras[camera];
    if (m.camera != name)
      return "names camera '" + m.camera + "'";
    if (!m.valid)
      return distance_stamps_[camera].check(m.header.stamp.toSec(), ros::Time::now().toSec());
    std::string problem = cell_model::checkFrame(m.header.frame_id, fixed_frame_);
    if (problem.empty())
      problem = cell_model::checkFrame(m.frame_id, optical_frames_[camera]);
    if (!problem.empty())
      return problem;
    if (m.source != cell_msgs::CameraDistance::SOURCE_FRAME && m.source != cell_msgs::CameraDistance::SOURCE_JOINT_STATE)
      return "unknown source " + std::to_string(m.source);
    if (m.obstacle_in_region &&
        !(std::isfinite(m.distance_m) && m.distance_m >= 0.0 && finite(m.robot_point) && finite(m.obstacle_point)))
      return "an obstacle in the region without a finite distance and points";
    if (!m.obstacle_in_region && !(std::isnan(m.distance_m) || m.distance_m >= m.rho_m))
      return "no obstacle in the region, but a distance of " + std::to_string(m.distance_m) + " m";
    // "Nothing within rho" says "at least rho": the camera's rho must reach the fusion's.
    if (!(std::isfinite(m.rho_m) && m.rho_m >= fusion_->config().rho_m - 1e-9))
      return "rho " + std::to_string(m.rho_m) + " m below the fusion's " + std::to_string(fusion_->config().rho_m) + " m";
    if (m.frame_stamp.isZero() || m.frame_stamp > m.header.stamp)
      return "its frame's stamp is not set or newer than its own";
    return distance_stamps_[camera].check(m.header.stamp.toSec(), ros::Time::now().toSec());
  }

  void onDistance(std::size_t camera, const cell_msgs::CameraDistanceConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string input = fusion_->config().cameras.at(camera) + "/distance";
    try
    {
      CameraSample s;
      s.arrival_steady_s = steadyNow();
      const std::string problem = distanceProblem(camera, *m);
      if (!problem.empty())
      {
        // The camera's last good distance no longer stands for it.
        reject(input, problem);
        s.valid = false;
        s.reason = "distance rejected: " + problem;
        s.stamp_s = s.frame_stamp_s = 0.0;
        fusion_->onSample(camera, s);
        publish(s.arrival_steady_s);
        return;
      }
      faults_.accept(input);
      s.stamp_s = m->header.stamp.toSec();
      s.frame_stamp_s = m->frame_stamp.toSec();
      s.valid = m->valid;
      s.reason = m->valid ? "" : m->reason;
      s.distance_m = m->obstacle_in_region ? m->distance_m : std::numeric_limits<double>::infinity();
      s.robot_point = fromMsg(m->robot_point);
      s.obstacle_point = fromMsg(m->obstacle_point);
      s.robot_link = m->robot_link;
      // How far behind the measured obstacle the occlusion rule took the closest point.
      if (m->occluded)
        s.occlusion_depth_m = (fromMsg(m->occluded_point_camera) - fromMsg(m->obstacle_point_camera)).norm();
      fusion_->onSample(camera, s);
      frame_stamps_.resize(fusion_->config().cameras.size());
      frame_stamps_[camera] = m->frame_stamp;
      last_stamp_ = m->header.stamp;
      publish(s.arrival_steady_s);
    }
    catch (const std::exception& e)
    {
      callbackFailed(input, e.what());
    }
    catch (...)
    {
      callbackFailed(input, "unknown exception");
    }
  }

  void onHealth(std::size_t camera, const cell_msgs::SensorHealthConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string& name = fusion_->config().cameras.at(camera);
    const std::string input = name + "/health";
    try
    {
      std::string problem;
      if (m->sensor != name)
        problem = "names sensor '" + m->sensor + "'";
      else if (m->ok && !m->reasons.empty())
        problem = "ok with reasons";
      else if (m->ok)
        problem = health_stamps_[camera].check(m->header.stamp.toSec(), ros::Time::now().toSec());
      if (!problem.empty())
      {
        reject(input, problem);
        fusion_->onHealth(camera, false, "health report rejected: " + problem, steadyNow());
        return;
      }
      faults_.accept(input);
      fusion_->onHealth(camera, m->ok, joined(m->reasons), steadyNow());
    }
    catch (const std::exception& e)
    {
      callbackFailed(input, e.what());
    }
    catch (...)
    {
      callbackFailed(input, "unknown exception");
    }
  }

  void onStatus(const cell_msgs::RobotStatusConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      std::string problem;
      if (!(std::isfinite(m->tcp_speed_mm_s) && m->tcp_speed_mm_s >= 0.0 && m->tcp_speed_mm_s <= kMaxTcpSpeedMmS))
        problem = "TCP speed " + std::to_string(m->tcp_speed_mm_s) + " mm/s is not in [0, " + std::to_string(kMaxTcpSpeedMmS) + "]";
      else
        problem = status_stamps_.check(m->header.stamp.toSec(), ros::Time::now().toSec());
      // The speed S_p is computed with stays the last good one; while S_p raises d_min, the
      // fused distance is invalid until a good status comes (see publish()).
      status_problem_ = problem;
      if (!problem.empty())
      {
        reject(kStatus, problem);
        return;
      }
      faults_.accept(kStatus);
      fusion_->onRobotSpeed(m->tcp_speed_mm_s * 1e-3);
    }
    catch (const std::exception& e)
    {
      status_problem_ = e.what();
      callbackFailed(kStatus, e.what());
    }
    catch (...)
    {
      status_problem_ = "unknown exception";
      callbackFailed(kStatus, "unknown exception");
    }
  }

  void onTimer()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      const double now = steadyNow();
      if (now - last_publish_steady_ >= period_s_)
        publish(now);
      updater_->update();
    }
    catch (const std::exception& e)
    {
      callbackFailed("timer", e.what());
    }
    catch (...)
    {
      callbackFailed("timer", "unknown exception");
    }
  }

  // An exception out of a callback's own work (not a rejected input): counted and logged, and
  // the nodelet keeps running. Caller holds mutex_.
  void callbackFailed(const std::string& input, const std::string& why)
  {
    try
    {
      reject(input, "callback failed: " + why);
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "distance fusion: %s: callback failed", input.c_str());
    }
  }

  // Caller holds mutex_.
  void publish(double now)
  {
    FusedResult r = fusion_->fuse(now);
    if (!status_problem_.empty() && fusion_->config().separation.use_for_d_min)
    {
      // d_min in force comes from S_p at the robot's speed, which is not known now.
      r.valid = false;
      r.reasons.push_back("robot status rejected (S_p raises d_min): " + status_problem_);
    }
    last_publish_steady_ = now;
    last_ = r;
    const auto& cameras = fusion_->config().cameras;
    cell_msgs::FusedDistancePtr out(new cell_msgs::FusedDistance);
    out->header.stamp = r.valid ? ros::Time(r.stamp_s) : last_stamp_;
    out->header.frame_id = "cell";
    out->valid = r.valid;
    out->reasons = r.reasons;
    out->distance_m = r.distance_m;
    out->camera = r.camera >= 0 ? cameras[r.camera] : "";
    out->robot_point = tf2::toMsg(r.robot_point);
    out->obstacle_point = tf2::toMsg(r.obstacle_point);
    out->robot_link = r.robot_link;
    out->rho_m = fusion_->config().rho_m;
    out->config_hash = config_hash_;
    out->protective_distance_m = r.protective_distance_m;
    out->protective_distance_in_use = fusion_->config().separation.use_for_d_min;
    out->tcp_speed_mm_s = fusion_->tcpSpeedMps() * 1e3;
    out->discontinuity = r.discontinuity;
    out->discontinuity_reason = r.discontinuity_reason;
    out->cameras = cameras;
    frame_stamps_.resize(cameras.size());
    for (std::size_t i = 0; i < cameras.size(); ++i)
    {
      out->camera_used.push_back(r.camera_used[i]);
      const CameraSample& s = fusion_->latest(i);
      out->camera_distances_m.push_back(s.valid ? s.distance_m : std::numeric_limits<double>::quiet_NaN());
      out->camera_frame_stamps.push_back(frame_stamps_[i]);
    }
    if (!r.valid)
      NODELET_WARN_THROTTLE(2.0, "distance fusion: %s", joined(r.reasons).c_str());
    if (r.discontinuity)
      NODELET_WARN_THROTTLE(2.0, "distance fusion: discontinuity: %s", r.discontinuity_reason.c_str());
    const bool markers = now - last_marker_steady_ >= marker_period_s_ && markers_pub_.getNumSubscribers() > 0;
    output_diag_->tick(out->header.stamp);
    // The telegram first: publishing `out` hands it to the subscribers.
    if (!telegram_.publish(*out))
      NODELET_WARN_THROTTLE(10.0, "distance fusion: telegram not sent: %s", telegram_.status().c_str());
    pub_.publish(out);  // last touch
    if (markers)
    {
      last_marker_steady_ = now;
      publishMarkers(r);
    }
  }

  void publishMarkers(const FusedResult& r)
  {
    visualization_msgs::MarkerArrayPtr array(new visualization_msgs::MarkerArray);
    const bool pair = r.valid && std::isfinite(r.distance_m);
    auto base = [&](int id, int type) {
      visualization_msgs::Marker m;
      m.header.frame_id = "cell";
      m.header.stamp = last_stamp_;
      m.ns = "depth_distance";
      m.id = id;
      m.type = type;
      m.action = pair ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
      m.pose.orientation.w = 1.0;
      // Red at or below d_min, orange up to d_max, green beyond: the thresholds in force, as the
      // safety manager last said (grey before it has).
      const bool known = display_d_max_m_ > 0.0;
      const bool stop = r.distance_m <= display_d_min_m_, slow = r.distance_m <= display_d_max_m_;
      m.color.r = !known ? 0.6f : stop || slow ? 1.0f : 0.1f;
      m.color.g = !known ? 0.6f : stop ? 0.1f : (slow ? 0.6f : 0.9f);
      m.color.b = !known ? 0.6f : 0.1f;
      m.color.a = 1.0f;
      return m;
    };
    visualization_msgs::Marker line = base(0, visualization_msgs::Marker::LINE_LIST);
    line.scale.x = 0.01;
    line.points = { tf2::toMsg(r.robot_point), tf2::toMsg(r.obstacle_point) };
    array->markers.push_back(line);
    for (int i = 0; i < 2; ++i)
    {
      visualization_msgs::Marker sphere = base(1 + i, visualization_msgs::Marker::SPHERE);
      sphere.pose.position = tf2::toMsg(Eigen::Vector3d(i == 0 ? r.robot_point : r.obstacle_point));
      sphere.scale.x = sphere.scale.y = sphere.scale.z = 0.04;
      array->markers.push_back(sphere);
    }
    // The surveillance cube (eq. 8) around the closest robot point, axis-aligned in the cell
    // frame for display (the computation uses the camera's axes).
    visualization_msgs::Marker cube = base(3, visualization_msgs::Marker::CUBE);
    cube.pose.position = tf2::toMsg(r.robot_point);
    cube.scale.x = cube.scale.y = cube.scale.z = 2.0 * fusion_->config().rho_m;
    cube.color.a = 0.12f;
    array->markers.push_back(cube);
    visualization_msgs::Marker text = base(4, visualization_msgs::Marker::TEXT_VIEW_FACING);
    text.pose.position = tf2::toMsg(Eigen::Vector3d(0.5 * (r.robot_point + r.obstacle_point)));
    text.pose.position.z += 0.1;
    text.scale.z = 0.08;
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.3f m (%s)", r.distance_m, r.camera >= 0 ? fusion_->config().cameras[r.camera].c_str() : "");
    text.text = buf;
    array->markers.push_back(text);
    markers_pub_.publish(array);
  }

  // safety/state while the markers have subscribers (their colours only: the thresholds are the
  // safety manager's).
  void watchMarkers()
  {
    std::lock_guard<std::mutex> lock(state_sub_mutex_);
    const bool watched = markers_pub_.getNumSubscribers() > 0;
    if (watched && !state_sub_)
    {
      boost::function<void(const cell_msgs::SafetyStateConstPtr&)> on_state = [this](const cell_msgs::SafetyStateConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        display_d_min_m_ = m->d_min_m;
        display_d_max_m_ = m->d_max_m;
      };
      state_sub_ = nh_.subscribe<cell_msgs::SafetyState>("safety/state", 2, on_state);
    }
    else if (!watched && state_sub_)
      state_sub_.shutdown();
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
  {
    // Called from onTimer with mutex_ held.
    if (!last_.valid)
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "no working camera: " + joined(last_.reasons));
    else if (last_.discontinuity)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "discontinuity: " + last_.discontinuity_reason);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "distance from " + std::to_string(
                                                              std::count(last_.camera_used.begin(), last_.camera_used.end(), true)) +
                                                              " camera(s)");
    stat.add("distance_m", last_.distance_m);
    stat.add("rho_m", fusion_->config().rho_m);
    stat.add("configuration hash", config_hash_);
    stat.add("protective_distance_m", last_.protective_distance_m);
    for (std::size_t i = 0; i < fusion_->config().cameras.size(); ++i)
      stat.add(fusion_->config().cameras[i] + ": jumps explained by occlusion", fusion_->occlusionJumps(i));
    stat.add("telegrams (" + telegram_.topic() + ")", telegram_.status());
    cell_model::addInputFaults(stat, faults_);
    const std::string summary = faults_.recentSummary(steadyNow(), kRecentFaultS);
    if (!summary.empty() && last_.valid)
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, summary);
    if (!telegram_.ready())
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "telegrams: " + telegram_.status());
  }

  static constexpr const char* kStatus = "robot/status";

  std::unique_ptr<DistanceFusion> fusion_;
  std::string fixed_frame_;
  std::vector<std::string> optical_frames_;  // per camera, read-only after onInit
  double display_d_min_m_ = 0.0, display_d_max_m_ = 0.0;  // from safety/state, for the markers
  std::string config_hash_;  // of config/depth_safety.yaml as in force (the same in every nodelet of the pipeline)
  ros::Publisher pub_, markers_pub_;
  safety_channel::TelegramPublisher<cell_msgs::FusedDistance> telegram_;
  std::vector<ros::Subscriber> subs_;
  ros::NodeHandle nh_;
  std::mutex state_sub_mutex_;  // guards state_sub_
  ros::Subscriber state_sub_;   // safety/state, while the markers are watched
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<safety_channel::OutputDiagnostic> output_diag_;
  ros::SteadyTimer timer_;
  double period_s_ = 0.02, marker_period_s_ = 0.1;
  std::mutex mutex_;  // guards everything below and the fusion
  FusedResult last_;
  std::vector<ros::Time> frame_stamps_;
  ros::Time last_stamp_;
  double last_publish_steady_ = 0.0, last_marker_steady_ = 0.0;
  std::vector<cell_model::StampCheck> distance_stamps_, health_stamps_;  // per camera
  cell_model::StampCheck status_stamps_;
  std::string status_problem_;
  cell_model::InputFaults faults_;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::DistanceFusionNodelet, nodelet::Nodelet)
