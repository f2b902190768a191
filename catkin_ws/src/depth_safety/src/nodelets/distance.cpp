// Distance: the robot-obstacle distance in depth space (eqs. 6-9) for one camera, computed when a
// filtered frame arrives and again for every newer joint state (the robot points of the frame's
// virtual image moved to the new joint angles, against the same obstacles), so that it follows
// the robot at the joint-state rate (200 Hz), not only at the camera's 30 Hz.
//
// Subscribes: <camera>/filtered_depth/image, <camera>/robot_depth/image, <camera>/robot_depth/labels,
//             <camera>/depth/camera_info (same stamp); joint_states; cell/io (the mounted tool);
//             TF from the fixed frame to the camera's optical frame.
// Publishes:  <camera>/distance (cell_msgs/CameraDistance) for every frame and joint state.
//             /diagnostics (inputs rejected, per input, with the last reason).
// Nothing reads as "clear" by default: without a usable frame (none yet, malformed, older than
// max_frame_age_s) every joint state gets an invalid distance that says why.
// Every input is checked first (input_checks.h): the four images of a frame readable, of one
// size and in the camera's optical frame ~optical_frame, camera_info a usable pinhole camera,
// joint states with matching names and finite positions, not going back, cell/io with matching
// lists and a known tool, stamps not more than ~max_future_stamp_s ahead of the clock. A rejected
// frame or joint state gets an invalid distance saying why (the fusion then does not use the
// camera); a rejected cell/io makes the tool unknown. No exception leaves a callback.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/CellIO.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include "safety_channel/checked_tf_listener.h"

#include <boost/bind/bind.hpp>
#include <chrono>
#include <memory>
#include <mutex>

#include "depth_safety/depth_distance.h"
#include "depth_safety/input_checks.h"
#include "depth_safety/joint_history.h"
#include "depth_safety/robot_depth_model.h"

#include "nodelet_common.h"
#include "safety_channel/ros_diagnostics.h"

namespace depth_safety
{
namespace
{

// Rejected inputs stay in the diagnostics' summary this long (steady s).
constexpr double kRecentFaultS = 1.0;

double steadyNow() { return ros::SteadyTime::now().toSec(); }

bool sameJoints(const cell_model::JointPositions& a, const cell_model::JointPositions& b, const std::vector<std::string>& names)
{
  for (const auto& n : names)
  {
    const auto ia = a.find(n), ib = b.find(n);
    if (ia == a.end() || ib == b.end() || ia->second != ib->second)
      return false;
  }
  return true;
}

}  // namespace

class Distance : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string description;
    const DepthSafetyConfig config = readDepthNodeletConfig(
        pnh, getName(), config_hash_, [this](cell_model::ConfigReader& r) { readCameraKeys(r, camera_, optical_frame_); });
    fixed_frame_ = config.fixed_frame;
    config_ = config.distance;
    obstacle_config_ = config.obstacles;
    max_frame_age_s_ = config.max_frame_age_s;
    max_extrapolation_s_ = config.max_joint_extrapolation_s;
    recompute_on_joints_ = config.recompute_on_joint_states;
    const double max_future = config.max_future_stamp_s;
    frame_stamps_ = StampCheck(max_future);
    // Joint states come from several publishers (robot driver, door PLC), each with its own
    // stamps: the history orders them per joint (a joint going back starts its series afresh).
    joint_stamps_ = StampCheck(max_future);
    joints_.setMaxHold(config.joint_max_hold_s);
    io_stamps_ = StampCheck(max_future, std::numeric_limits<double>::infinity(), true);  // a state, often latched without a stamp
    tools_ = config.tools;
    faults_ = InputFaults({ kFrame, kJoints, kIO });
    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    try
    {
      const auto model = cell_model::CellModel::fromString(description);
      root_frame_ = model.rootLink();
      parts_ = std::make_unique<RobotParts>(model, model.subtreeLinks(config.robot_root_link), config.tools, config.tool_mount_link);
    }
    catch (const std::exception& e)
    {
      fail(std::string("cannot build the robot model: ") + e.what());
    }
    tf_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<safety_channel::CheckedTransformListener>(*tf_);
    pub_ = nh.advertise<cell_msgs::CameraDistance>(camera_ + "/distance", 20);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());  // before the subscriptions: the callbacks tick output_diag_; statuses under this nodelet's name, not the manager's
    output_diag_ = std::make_unique<safety_channel::OutputDiagnostic>(*updater_, camera_ + "/distance", 20.0, 2000.0, 0.5);
    joint_sub_ = nh.subscribe("joint_states", 400, &Distance::onJointState, this, ros::TransportHints().tcpNoDelay());
    io_sub_ = nh.subscribe("cell/io", 5, &Distance::onCellIO, this);
    filtered_sub_.subscribe(nh, camera_ + "/filtered_depth/image", 5);
    robot_sub_.subscribe(nh, camera_ + "/robot_depth/image", 5);
    labels_sub_.subscribe(nh, camera_ + "/robot_depth/labels", 5);
    info_sub_.subscribe(nh, camera_ + "/depth/camera_info", 5);
    sync_ = std::make_unique<Sync>(filtered_sub_, robot_sub_, labels_sub_, info_sub_, 10);
    sync_->registerCallback(boost::bind(&Distance::onFrame, this, boost::placeholders::_1, boost::placeholders::_2,
                                        boost::placeholders::_3, boost::placeholders::_4));
    updater_->setHardwareID(camera_);
    updater_->add(camera_ + " distance", this, &Distance::diagnose);
    diagnostics_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
      try
      {
        updater_->force_update();
      }
      catch (const std::exception& e)
      {
        NODELET_ERROR_THROTTLE(1.0, "distance for %s: diagnostics: %s", camera_.c_str(), e.what());
      }
      catch (...)
      {
        NODELET_ERROR_THROTTLE(1.0, "distance for %s: diagnostics: unknown exception", camera_.c_str());
      }
    });
    NODELET_INFO("distance for %s: rho %.2f m, occlusion rule %s, %s", camera_.c_str(), config_.rho_m, toString(config_.occlusion),
                 recompute_on_joints_ ? "recomputed for every joint state" : "per frame only");
  }

  [[noreturn]] void fail(const std::string& why) { failStartup(getName(), why); }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    status.add("configuration hash", config_hash_);
    std::lock_guard<std::mutex> lock(mutex_);
    const std::vector<std::string> recent = faults_.recent(steadyNow(), kRecentFaultS);
    std::string summary;
    for (const auto& r : recent)
      summary += (summary.empty() ? "inputs rejected: " : "; ") + r;
    if (!recent.empty())
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, summary);
    else if (!have_frame_)
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                     frame_problem_.empty() ? "no depth frame yet" : "last frame not usable: " + frame_problem_);
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "computing");
    addInputFaults(status, faults_);
  }

  // A rejected input: counted and logged (throttled). Caller holds mutex_.
  void reject(const char* input, const std::string& why)
  {
    faults_.reject(input, why, steadyNow());
    NODELET_ERROR_THROTTLE(1.0, "distance for %s: %s rejected: %s", camera_.c_str(), input, why.c_str());
  }

  void onCellIO(const cell_msgs::CellIOConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      std::string problem = checkCellIO(*msg, tools_);
      if (problem.empty())
        problem = io_stamps_.check(msg->header.stamp.toSec(), ros::Time::now().toSec());
      if (!problem.empty())
      {
        // The tool it names cannot be trusted, nor the one before it any longer.
        io_seen_ = false;
        reject(kIO, problem);
        return;
      }
      faults_.accept(kIO);
      mounted_tool_ = msg->mounted_tool;
      io_seen_ = true;
    }
    catch (const std::exception& e)
    {
      io_seen_ = false;
      reject(kIO, std::string("cannot be used: ") + e.what());
    }
  }

  // Why the four inputs of a frame cannot be used together ("" when they can). Caller holds mutex_.
  std::string frameProblem(const sensor_msgs::Image& filtered, const sensor_msgs::Image& robot, const sensor_msgs::Image& labels,
                           const sensor_msgs::CameraInfo& info)
  {
    const std::pair<const sensor_msgs::Image*, const char*> images[] = { { &filtered, "the filtered image" },
                                                                         { &robot, "the robot image" },
                                                                         { &labels, "the robot labels" } };
    const char* encodings[] = { "", "32FC1", "16UC1" };
    for (int i = 0; i < 3; ++i)
    {
      std::string problem = checkImage(imageLayout(*images[i].first), encodings[i]);
      if (problem.empty())
        problem = checkFrame(images[i].first->header.frame_id, optical_frame_);
      if (problem.empty() && (images[i].first->width != filtered.width || images[i].first->height != filtered.height))
        problem = "its size differs from the filtered image's";
      if (!problem.empty())
        return std::string(images[i].second) + ": " + problem;
    }
    std::string problem = checkCameraInfo(cameraInfoFields(info));
    if (problem.empty())
      problem = checkFrame(info.header.frame_id, optical_frame_);
    if (problem.empty() && (info.width != filtered.width || info.height != filtered.height))
      problem = "camera_info is " + std::to_string(info.width) + "x" + std::to_string(info.height) + ", the images " +
                std::to_string(filtered.width) + "x" + std::to_string(filtered.height);
    if (problem.empty())
      problem = frame_stamps_.check(filtered.header.stamp.toSec(), ros::Time::now().toSec());
    return problem;
  }

  void onFrame(const sensor_msgs::ImageConstPtr& filtered, const sensor_msgs::ImageConstPtr& robot,
               const sensor_msgs::ImageConstPtr& labels, const sensor_msgs::CameraInfoConstPtr& info)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      const std::string problem = frameProblem(*filtered, *robot, *labels, *info);
      if (!problem.empty())
      {
        reject(kFrame, problem);
        frameNotUsed(filtered->header.stamp, problem);
        return;
      }
      faults_.accept(kFrame);
      const DepthIntrinsics k = intrinsicsFrom<DepthIntrinsics>(cameraInfoFields(*info));
      if (!fast_ || k.width != intrinsics_.width || k.height != intrinsics_.height || k.fx != intrinsics_.fx ||
          k.fy != intrinsics_.fy || k.cx != intrinsics_.cx || k.cy != intrinsics_.cy)
      {
        fast_ = std::make_unique<FastDepthDistance>(k, config_);
        intrinsics_ = k;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const ObstacleImage obstacles =
          filtered->encoding == "16UC1"
              ? obstaclesFromFiltered<std::uint16_t>(reinterpret_cast<const std::uint16_t*>(filtered->data.data()), filtered->step,
                                                     k.width, k.height, obstacle_config_)
              : obstaclesFromFiltered<float>(reinterpret_cast<const float*>(filtered->data.data()), filtered->step, k.width,
                                             k.height, obstacle_config_);
      fast_->setObstacles(obstacles);
      const cv::Mat robot_m(k.height, k.width, CV_32FC1, const_cast<std::uint8_t*>(robot->data.data()), robot->step);
      const cv::Mat labels_m(k.height, k.width, CV_16UC1, const_cast<std::uint8_t*>(labels->data.data()), labels->step);
      frame_points_ = robotPointsFromImage(robot_m, labels_m);
      for (const auto& p : frame_points_)
        if (p.link >= parts_->links().size())
          throw std::runtime_error("robot label " + std::to_string(p.link + 1) + " names no robot part: " +
                                   "RobotRender and Distance must share robot_root_link and tools");
      cell_T_optical_ = tf2::transformToEigen(tf_->lookupTransform(fixed_frame_, filtered->header.frame_id, filtered->header.stamp));
      // The link poses are the description's root's (placed by TF when it is not the fixed frame).
      root_T_optical_ = root_frame_ == fixed_frame_
                            ? cell_T_optical_
                            : tf2::transformToEigen(tf_->lookupTransform(root_frame_, filtered->header.frame_id, filtered->header.stamp));
      if (!io_seen_)
        throw std::runtime_error("no cell/io yet: the mounted tool is unknown");
      // As RobotRender took them (JointHistory::heldAt), so that the motion re-projected later is
      // relative to the pose the robot was rendered in.
      const cell_model::JointPositions frame_q = joints_.heldAt(filtered->header.stamp.toSec(), max_extrapolation_s_);
      parts_->checkJoints(frame_q);
      frame_tool_ = mounted_tool_;
      frame_poses_ = parts_->poses(frame_q, frame_tool_);
      frame_stamp_ = filtered->header.stamp;
      frame_id_ = filtered->header.frame_id;
      have_frame_ = true;
      const DistanceResult r = fast_->compute(frame_points_);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      last_q_ = frame_q;
      last_result_ = r;
      publish(filtered->header.stamp, cell_msgs::CameraDistance::SOURCE_FRAME, r, seconds);
    }
    catch (const std::exception& e)
    {
      faults_.reject(kFrame, std::string("not used: ") + e.what(), steadyNow());
      frameNotUsed(filtered->header.stamp, e.what());
    }
    catch (...)
    {
      faults_.reject(kFrame, "not used: unknown exception", steadyNow());
      frameNotUsed(filtered->header.stamp, "unknown exception");
    }
  }

  // Caller holds mutex_.
  void frameNotUsed(const ros::Time& stamp, const std::string& why)
  {
    try
    {
      have_frame_ = false;  // the previous frame must not stand in for this one
      frame_problem_ = why;
      NODELET_ERROR_THROTTLE(1.0, "distance for %s: frame %.3f not used: %s", camera_.c_str(), stamp.toSec(), why.c_str());
      publishInvalid(stamp, cell_msgs::CameraDistance::SOURCE_FRAME, why);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "distance for %s: %s", camera_.c_str(), e.what());
    }
  }

  void onJointState(const sensor_msgs::JointStateConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      std::string error = checkJointState(*msg);
      if (error.empty())
        error = joint_stamps_.check(msg->header.stamp.toSec(), ros::Time::now().toSec());
      if (!error.empty() || !addJointState(joints_, *msg, error))
      {
        // A fault of this camera's distance until the next good joint state: the robot is
        // where nobody knows. Stamped with the last good one (this one's stamp is not to be
        // trusted).
        reject(kJoints, error);
        publishInvalid(last_joint_stamp_.isZero() ? frame_stamp_ : last_joint_stamp_, cell_msgs::CameraDistance::SOURCE_JOINT_STATE,
                       "joint state rejected: " + error);
        return;
      }
      faults_.accept(kJoints);
      last_joint_stamp_ = msg->header.stamp;
      onGoodJointState(msg->header.stamp);
    }
    catch (const std::exception& e)
    {
      reject(kJoints, std::string("cannot be used: ") + e.what());
    }
    catch (...)
    {
      reject(kJoints, "cannot be used: unknown exception");
    }
  }

  // Caller holds mutex_.
  void onGoodJointState(const ros::Time& stamp)
  {
    if (!recompute_on_joints_)
      return;
    if (!have_frame_)
    {
      publishInvalid(stamp, cell_msgs::CameraDistance::SOURCE_JOINT_STATE,
                     frame_problem_.empty() ? "no depth frame yet" : "last frame not usable: " + frame_problem_);
      return;
    }
    if (stamp <= frame_stamp_)
      return;  // the frame's own result is newer
    if ((stamp - frame_stamp_).toSec() > max_frame_age_s_)
    {
      publishInvalid(stamp, cell_msgs::CameraDistance::SOURCE_JOINT_STATE,
                     "the newest depth frame is " + std::to_string((stamp - frame_stamp_).toSec()) + " s older than the joint state");
      return;
    }
    try
    {
      const cell_model::JointPositions q = joints_.newest();
      parts_->checkJoints(q);
      if (sameJoints(q, last_q_, parts_->requiredJoints()))
      {
        publish(stamp, cell_msgs::CameraDistance::SOURCE_JOINT_STATE, last_result_, 0.0);  // the robot did not move
        return;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const auto motion = RobotParts::motionInCamera(frame_poses_, parts_->poses(q, frame_tool_), root_T_optical_);
      moveRobotPoints(intrinsics_, frame_points_, motion, moved_points_);
      const DistanceResult r = fast_->compute(moved_points_);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      last_q_ = q;
      last_result_ = r;
      publish(stamp, cell_msgs::CameraDistance::SOURCE_JOINT_STATE, r, seconds);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "distance for %s: joint state %.3f: %s", camera_.c_str(), stamp.toSec(), e.what());
      publishInvalid(stamp, cell_msgs::CameraDistance::SOURCE_JOINT_STATE, e.what());
    }
  }

  cell_msgs::CameraDistancePtr newMessage(const ros::Time& stamp, std::uint8_t source) const
  {
    cell_msgs::CameraDistancePtr out(new cell_msgs::CameraDistance);
    out->header.stamp = stamp;
    out->header.frame_id = fixed_frame_;
    out->camera = camera_;
    out->frame_stamp = frame_stamp_;
    out->frame_id = frame_id_;
    out->source = source;
    out->rho_m = config_.rho_m;
    out->occlusion = toString(config_.occlusion);
    return out;
  }

  void publish(const ros::Time& stamp, std::uint8_t source, const DistanceResult& r, double seconds)
  {
    cell_msgs::CameraDistancePtr out = newMessage(stamp, source);
    out->valid = true;
    out->obstacle_in_region = r.found;
    out->distance_m = r.distance_m;
    if (r.found)
    {
      out->robot_point = tf2::toMsg(Eigen::Vector3d(cell_T_optical_ * r.robot_point));
      out->obstacle_point = tf2::toMsg(Eigen::Vector3d(cell_T_optical_ * r.obstacle_point));
      out->occluded_point = tf2::toMsg(Eigen::Vector3d(cell_T_optical_ * r.occluded_point));
      out->robot_point_camera = tf2::toMsg(r.robot_point);
      out->obstacle_point_camera = tf2::toMsg(r.obstacle_point);
      out->occluded_point_camera = tf2::toMsg(r.occluded_point);
      out->occluded = r.occluded;
      out->robot_link = r.robot_link >= 0 && static_cast<std::size_t>(r.robot_link) < parts_->links().size()
                            ? parts_->links()[r.robot_link]
                            : "";
    }
    out->obstacle_pixels = static_cast<std::uint32_t>(r.obstacle_pixels);
    out->robot_points = static_cast<std::uint32_t>(r.robot_points);
    out->compute_time_s = seconds;
    output_diag_->tick(stamp);
    pub_.publish(out);  // last touch: the message belongs to the subscribers now
  }

  void publishInvalid(const ros::Time& stamp, std::uint8_t source, const std::string& reason)
  {
    cell_msgs::CameraDistancePtr out = newMessage(stamp, source);
    out->valid = false;
    out->reason = reason;
    out->distance_m = std::numeric_limits<double>::quiet_NaN();
    output_diag_->tick(stamp);
    pub_.publish(out);
  }

  // The topics, as the input counts name them (a frame: its four synchronised inputs).
  static constexpr const char* kFrame = "frame (filtered_depth/image, robot_depth/image, robot_depth/labels, depth/camera_info)";
  static constexpr const char* kJoints = "joint_states";
  static constexpr const char* kIO = "cell/io";

  std::string camera_, fixed_frame_, optical_frame_, root_frame_;
  std::vector<std::string> tools_;
  DistanceConfig config_;
  ObstacleConfig obstacle_config_;
  double max_frame_age_s_ = 0.1, max_extrapolation_s_ = 0.02;
  bool recompute_on_joints_ = true;
  std::unique_ptr<RobotParts> parts_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<safety_channel::CheckedTransformListener> tf_listener_;  // no /tf message can crash the manager
  ros::Publisher pub_;
  ros::Subscriber joint_sub_, io_sub_;
  message_filters::Subscriber<sensor_msgs::Image> filtered_sub_, robot_sub_, labels_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  using Sync = message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::CameraInfo>;
  std::unique_ptr<Sync> sync_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<safety_channel::OutputDiagnostic> output_diag_;
  std::string config_hash_;  // of config/depth_safety.yaml as in force (the same in every nodelet of the pipeline)
  ros::SteadyTimer diagnostics_timer_;

  // Everything below is guarded by mutex_.
  std::mutex mutex_;
  JointHistory joints_;
  std::string mounted_tool_;
  bool io_seen_ = false;
  DepthIntrinsics intrinsics_;
  std::unique_ptr<FastDepthDistance> fast_;
  bool have_frame_ = false;
  std::string frame_problem_;
  ros::Time frame_stamp_;
  std::string frame_id_, frame_tool_;
  std::vector<RobotPoint> frame_points_, moved_points_;
  cell_model::JointPositions last_q_;
  std::vector<Eigen::Isometry3d> frame_poses_;
  Eigen::Isometry3d cell_T_optical_ = Eigen::Isometry3d::Identity();  // outputs are in the fixed frame
  Eigen::Isometry3d root_T_optical_ = Eigen::Isometry3d::Identity();  // the link poses' frame
  DistanceResult last_result_;
  ros::Time last_joint_stamp_;
  StampCheck frame_stamps_, joint_stamps_, io_stamps_;
  InputFaults faults_;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::Distance, nodelet::Nodelet)
