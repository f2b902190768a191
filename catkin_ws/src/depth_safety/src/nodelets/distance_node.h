// Distance (distance_node.h: DistanceNode, the nodelet distance.cpp): the robot-obstacle distance in depth space (eqs. 6-9) for one camera, computed when a
// filtered frame arrives and again for every newer joint state (the robot points of the frame's
// virtual image moved to the new joint angles, against the same obstacles), so that it follows
// the robot at the joint-state rate (200 Hz), not only at the camera's 30 Hz.
//
// Subscribes: <camera>/filtered_depth/image, <camera>/robot_depth/image, <camera>/robot_depth/labels,
//             <camera>/render_info (same stamp: what RobotRender rendered the frame from, its
//             camera model, pose, joint positions and tool); joint_states.
// Publishes:  <camera>/distance (cell_msgs/CameraDistance) for every frame and joint state.
//             /diagnostics (inputs rejected, per input, with the last reason).
// A thin wrapper of depth_safety::DistanceStage (camera_pipeline.h): nothing reads as "clear" by
// default: without a usable frame (none yet, malformed, older than max_frame_age_s) every joint
// state gets an invalid distance that says why.
// Every input is checked first (input_checks.h, render_info.h): the three images of a frame
// readable, of one size and in the camera's optical frame ~optical_frame, the render info usable
// and of the images' size and frame, joint states with matching names and finite positions, not
// going back, stamps not more than ~max_future_stamp_s ahead of the clock. A rejected frame or
// joint state gets an invalid distance saying why (the fusion then does not use the camera). No
// exception leaves a callback.
#pragma once

#include <ros/ros.h>

#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/RenderInfo.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_eigen/tf2_eigen.h>

#include <boost/bind/bind.hpp>
#include <memory>
#include <mutex>

#include "depth_safety/camera_pipeline.h"
#include "cell_model/input_checks.h"
#include "depth_safety/render_info.h"

#include "nodelet_common.h"
#include "safety_channel/ros_diagnostics.h"

namespace depth_safety
{
/// The ROS side of DistanceStage for one camera (the Distance nodelet, or a part of the combined
/// CameraPipeline nodelet). Standalone (`subscribe_frames`), it takes a frame's filtered image,
/// robot image, labels and render info from their topics; in the combined nodelet it is handed
/// them (onFrame), and the joint states too (onJointState: the render's subscription passes
/// each on), unless `subscribe_joints`.
class DistanceNode
{
public:
  DistanceNode(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name, const DepthSafetyConfig& config,
               const std::string& config_hash, const std::string& camera, const std::string& optical_frame, bool subscribe_frames,
               bool subscribe_joints = true)
    : name_(name), camera_(camera), optical_frame_(optical_frame), config_hash_(config_hash)
  {
    init(nh, pnh, config, subscribe_frames, subscribe_joints);
  }

private:
  void init(ros::NodeHandle& nh, ros::NodeHandle& pnh, const DepthSafetyConfig& config, bool subscribe_frames, bool subscribe_joints)
  {
    std::string description;
    fixed_frame_ = config.fixed_frame;
    const double max_future = config.max_future_stamp_s;
    frame_stamps_ = cell_model::StampCheck(max_future);
    // Joint states come from several publishers (robot driver, door PLC), each with its own
    // stamps: the history orders them per joint (a joint going back starts its series afresh).
    joint_stamps_ = cell_model::StampCheck(max_future);
    joints_.setMaxHold(config.joint_max_hold_s);
    faults_ = cell_model::InputFaults({ kFrame, kJoints });
    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    try
    {
      const auto model = cell_model::CellModel::fromString(description);
      stage_ = std::make_unique<DistanceStage>(
          cell_model::RobotParts(model, model.subtreeLinks(config.robot_root_link), config.tools, config.tool_mount_link), config);
    }
    catch (const std::exception& e)
    {
      fail(std::string("cannot build the robot model: ") + e.what());
    }
    pub_ = nh.advertise<cell_msgs::CameraDistance>(camera_ + "/distance", 20);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, name_);  // before the subscriptions: the callbacks tick output_diag_; statuses under this nodelet's name, not the manager's
    output_diag_ = std::make_unique<safety_channel::OutputDiagnostic>(*updater_, camera_ + "/distance", 20.0, 2000.0, 0.5);
    if (subscribe_joints)
      joint_sub_ = nh.subscribe("joint_states", 400, &DistanceNode::onJointState, this, ros::TransportHints().tcpNoDelay());
    if (subscribe_frames)
    {
      filtered_sub_.subscribe(nh, camera_ + "/filtered_depth/image", 5);
      robot_sub_.subscribe(nh, camera_ + "/robot_depth/image", 5);
      labels_sub_.subscribe(nh, camera_ + "/robot_depth/labels", 5);
      info_sub_.subscribe(nh, camera_ + "/render_info", 5);
      sync_ = std::make_unique<Sync>(filtered_sub_, robot_sub_, labels_sub_, info_sub_, 10);
      sync_->registerCallback(boost::bind(&DistanceNode::onFrame, this, boost::placeholders::_1, boost::placeholders::_2,
                                          boost::placeholders::_3, boost::placeholders::_4));
    }
    updater_->setHardwareID(camera_);
    updater_->add(camera_ + " distance", this, &DistanceNode::diagnose);
    diagnostics_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
      try
      {
        updater_->force_update();
      }
      catch (const std::exception& e)
      {
        ROS_ERROR_THROTTLE(1.0, "distance for %s: diagnostics: %s", camera_.c_str(), e.what());
      }
      catch (...)
      {
        ROS_ERROR_THROTTLE(1.0, "distance for %s: diagnostics: unknown exception", camera_.c_str());
      }
    });
    ROS_INFO("distance for %s: rho %.2f m, occlusion rule %s, %s", camera_.c_str(), config.distance.rho_m,
                 toString(config.distance.occlusion), config.recompute_on_joint_states ? "recomputed for every joint state" : "per frame only");
  }

  [[noreturn]] void fail(const std::string& why) { failStartup(name_, why); }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    status.add("configuration hash", config_hash_);
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string summary = faults_.recentSummary(steadyNow(), kRecentFaultS);
    if (!summary.empty())
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, summary);
    else if (!stage_->haveFrame())
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                     stage_->frameProblem().empty() ? "no depth frame yet" : "last frame not usable: " + stage_->frameProblem());
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "computing");
    cell_model::addInputFaults(status, faults_);
  }

  // A rejected input: counted and logged (throttled). Caller holds mutex_.
  void reject(const char* input, const std::string& why)
  {
    faults_.reject(input, why, steadyNow());
    ROS_ERROR_THROTTLE(1.0, "distance for %s: %s rejected: %s", camera_.c_str(), input, why.c_str());
  }

  // Why the four inputs of a frame cannot be used together ("" when they can). Caller holds mutex_.
  std::string frameProblem(const sensor_msgs::Image& filtered, const sensor_msgs::Image& robot, const sensor_msgs::Image& labels,
                           const cell_msgs::RenderInfo& info)
  {
    const std::pair<const sensor_msgs::Image*, const char*> images[] = { { &filtered, "the filtered image" },
                                                                         { &robot, "the robot image" },
                                                                         { &labels, "the robot labels" } };
    const char* encodings[] = { "", "32FC1", "16UC1" };
    for (int i = 0; i < 3; ++i)
    {
      std::string problem = cell_model::checkImage(cell_model::imageLayout(*images[i].first), encodings[i]);
      if (problem.empty())
        problem = cell_model::checkFrame(images[i].first->header.frame_id, optical_frame_);
      if (problem.empty() && (images[i].first->width != filtered.width || images[i].first->height != filtered.height))
        problem = "its size differs from the filtered image's";
      if (!problem.empty())
        return std::string(images[i].second) + ": " + problem;
    }
    std::string problem = checkRenderInfo(info, cell_model::kMaxImageSide);
    if (problem.empty())
      problem = cell_model::checkFrame(info.header.frame_id, optical_frame_);
    if (problem.empty() && info.fixed_frame != fixed_frame_)
      problem = "render info: the fixed frame is '" + info.fixed_frame + "', not '" + fixed_frame_ + "'";
    if (problem.empty() && (info.width != filtered.width || info.height != filtered.height))
      problem = "the render info is " + std::to_string(info.width) + "x" + std::to_string(info.height) + ", the images " +
                std::to_string(filtered.width) + "x" + std::to_string(filtered.height);
    if (problem.empty())
      problem = frame_stamps_.check(filtered.header.stamp.toSec(), ros::Time::now().toSec());
    return problem;
  }

public:
  void onFrame(const sensor_msgs::ImageConstPtr& filtered, const sensor_msgs::ImageConstPtr& robot,
               const sensor_msgs::ImageConstPtr& labels, const cell_msgs::RenderInfoConstPtr& info)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      const std::string problem = frameProblem(*filtered, *robot, *labels, *info);
      if (!problem.empty())
      {
        reject(kFrame, problem);
        stage_->frameNotUsed(problem);
        frameNotUsed(filtered->header.stamp, problem);
        return;
      }
      faults_.accept(kFrame);
      frame_id_ = filtered->header.frame_id;
      const CameraDistanceOutcome o = stage_->onFrame(depthViewOf(*filtered), matOf(*robot, CV_32FC1), matOf(*labels, CV_16UC1),
                                                      fromRenderInfo(*info, info->header.stamp.toSec()));
      if (!o.valid)
      {
        faults_.reject(kFrame, "not used: " + o.reason, steadyNow());
        frameNotUsed(filtered->header.stamp, o.reason);
        return;
      }
      frame_stamp_ = filtered->header.stamp;
      publish(filtered->header.stamp, cell_msgs::CameraDistance::SOURCE_FRAME, o);
    }
    catch (const std::exception& e)
    {
      faults_.reject(kFrame, std::string("not used: ") + e.what(), steadyNow());
      stage_->frameNotUsed(e.what());
      frameNotUsed(filtered->header.stamp, e.what());
    }
    catch (...)
    {
      faults_.reject(kFrame, "not used: unknown exception", steadyNow());
      stage_->frameNotUsed("unknown exception");
      frameNotUsed(filtered->header.stamp, "unknown exception");
    }
  }

private:
  // Caller holds mutex_.
  void frameNotUsed(const ros::Time& stamp, const std::string& why)
  {
    try
    {
      ROS_ERROR_THROTTLE(1.0, "distance for %s: frame %.3f not used: %s", camera_.c_str(), stamp.toSec(), why.c_str());
      publishInvalid(stamp, cell_msgs::CameraDistance::SOURCE_FRAME, why);
    }
    catch (const std::exception& e)
    {
      ROS_ERROR_THROTTLE(1.0, "distance for %s: %s", camera_.c_str(), e.what());
    }
  }

public:
  // A joint state: its distance at once, from the last frame (eq. 10 at the joint states' rate).
  void onJointState(const sensor_msgs::JointStateConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      const std::string error = acceptJointState(joints_, joint_stamps_, *msg);
      if (!error.empty())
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
      const std::optional<CameraDistanceOutcome> o = stage_->onJointState(msg->header.stamp.toSec(), joints_.newest());
      if (!o)
        return;
      if (!o->valid)
      {
        ROS_ERROR_THROTTLE(1.0, "distance for %s: joint state %.3f: %s", camera_.c_str(), msg->header.stamp.toSec(), o->reason.c_str());
        publishInvalid(msg->header.stamp, cell_msgs::CameraDistance::SOURCE_JOINT_STATE, o->reason);
        return;
      }
      publish(msg->header.stamp, cell_msgs::CameraDistance::SOURCE_JOINT_STATE, *o);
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

private:
  cell_msgs::CameraDistancePtr newMessage(const ros::Time& stamp, std::uint8_t source) const
  {
    cell_msgs::CameraDistancePtr out(new cell_msgs::CameraDistance);
    out->header.stamp = stamp;
    out->header.frame_id = fixed_frame_;
    out->camera = camera_;
    out->frame_stamp = frame_stamp_;
    out->frame_id = frame_id_;
    out->source = source;
    out->rho_m = stage_->config().rho_m;
    out->occlusion = toString(stage_->config().occlusion);
    return out;
  }

  void publish(const ros::Time& stamp, std::uint8_t source, const CameraDistanceOutcome& o)
  {
    cell_msgs::CameraDistancePtr out = newMessage(stamp, source);
    const DistanceResult& r = o.result;
    const Eigen::Isometry3d& cell_T_optical = stage_->frameInfo().pose.fixed_T_optical;  // outputs are in the fixed frame
    out->valid = true;
    out->obstacle_in_region = r.found;
    out->distance_m = r.distance_m;
    if (r.found)
    {
      out->robot_point = tf2::toMsg(Eigen::Vector3d(cell_T_optical * r.robot_point));
      out->obstacle_point = tf2::toMsg(Eigen::Vector3d(cell_T_optical * r.obstacle_point));
      out->occluded_point = tf2::toMsg(Eigen::Vector3d(cell_T_optical * r.occluded_point));
      out->robot_point_camera = tf2::toMsg(r.robot_point);
      out->obstacle_point_camera = tf2::toMsg(r.obstacle_point);
      out->occluded_point_camera = tf2::toMsg(r.occluded_point);
      out->occluded = r.occluded;
      const auto& links = stage_->parts().links();
      out->robot_link = r.robot_link >= 0 && static_cast<std::size_t>(r.robot_link) < links.size() ? links[r.robot_link] : "";
    }
    out->obstacle_pixels = static_cast<std::uint32_t>(r.obstacle_pixels);
    out->robot_points = static_cast<std::uint32_t>(r.robot_points);
    out->compute_time_s = o.compute_s;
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
  static constexpr const char* kFrame = "frame (filtered_depth/image, robot_depth/image, robot_depth/labels, render_info)";
  static constexpr const char* kJoints = "joint_states";

  std::string name_, camera_, optical_frame_, config_hash_;
  std::string fixed_frame_;
  ros::Publisher pub_;
  ros::Subscriber joint_sub_;
  message_filters::Subscriber<sensor_msgs::Image> filtered_sub_, robot_sub_, labels_sub_;
  message_filters::Subscriber<cell_msgs::RenderInfo> info_sub_;
  using Sync = message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::Image, cell_msgs::RenderInfo>;
  std::unique_ptr<Sync> sync_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<safety_channel::OutputDiagnostic> output_diag_;
  ros::SteadyTimer diagnostics_timer_;

  // Everything below is guarded by mutex_.
  std::mutex mutex_;
  std::unique_ptr<DistanceStage> stage_;
  JointHistory joints_;
  ros::Time frame_stamp_;
  std::string frame_id_;
  ros::Time last_joint_stamp_;
  cell_model::StampCheck frame_stamps_, joint_stamps_;
  cell_model::InputFaults faults_;
};

}  // namespace depth_safety
