// RobotRender (robot_render_node.h: RobotRenderNode, the nodelet robot_render.cpp): the virtual depth image of the robot for one camera, paired with each real frame
// (same stamp, same size), at the joint state interpolated at the frame's stamp; and the virtual
// depth image of the static cell (the background) for the same frame.
//
// Subscribes: <camera>/depth/image_raw + <camera>/depth/camera_info (same stamp), joint_states,
//             cell/io (the mounted tool); TF from the fixed frame to the camera's optical frame.
// Publishes:  <camera>/robot_depth/image (32FC1 metres, NaN where there is no robot),
//             <camera>/robot_depth/nearest (32FC1 metres, NaN where none: the nearest robot
//             surface within ~lateral_margin_px of each pixel, see nearestWithin; what the filter
//             compares with, since silhouettes jitter sideways),
//             <camera>/robot_depth/labels (16UC1: 1 + index of the robot part seen, in the order
//             RobotParts gives for the same robot_root_link and tools; 0 = none),
//             <camera>/background_depth/image (32FC1 metres, NaN where nothing: the nearest static
//             surface within ~lateral_margin_px of each pixel, see nearestWithin; rendered again
//             only when the doors, the mounted tool or the camera pose change),
//             <camera>/background_depth/exact (32FC1 metres, NaN where nothing: the static cell as
//             rendered, without the lateral spreading; only for the frames due for the calibration
//             check, every calibration/period_s of data time: the filter compares it with the
//             live frame, see calibration_check.h),
//             <camera>/render_info (cell_msgs/RenderInfo: what the images were rendered from, on the
//             frame's stamp; the filter and the distance use it instead of rebuilding it),
//             /diagnostics (how many frames were rendered ahead and on arrival).
// A thin wrapper of depth_safety::RenderStage (camera_pipeline.h), which does the rendering,
// rendering ahead and the static cell's cache; this nodelet checks the inputs and looks up the
// camera's pose in TF.
// The joint positions of a frame are those of the newest joint state at or before its stamp (held,
// at most ~max_joint_extrapolation_s old).
// Rendering ahead (~render_ahead, default on): a frame's exposure is over before the frame arrives,
// and so is the joint state at its stamp. Once the joint state that fixes the joint positions at
// the next frame's expected stamp is in, the images for that stamp are rendered, off the frame's
// path. When the frame comes, they are
// published only if everything they were made from is what the frame itself gives (stamp, joint
// positions at that stamp, camera pose at that stamp, intrinsics, tool; see RenderInputs::sameAs);
// otherwise the frame is rendered as it comes. Either way the output is the same images
// (test/render_ahead.test).
// When a frame cannot be rendered (bad camera_info, no TF, no joint state near its stamp, NaN
// joint angles) nothing is published for it and a throttled error says why; the filter's health
// then goes to fault (its output goes stale), never to "no robot".
// Every input is checked first (input_checks.h): image and camera_info readable and in the
// camera's optical frame ~optical_frame, joint states with matching names and finite positions,
// cell/io with matching lists and a known tool, stamps set, not more than ~max_future_stamp_s
// ahead of the clock and (joint states) not going back. A rejected input is counted per input in
// /diagnostics with the last reason; a rejected cell/io makes the tool unknown (no frame is
// rendered until a good one). No exception leaves a callback.
#pragma once

#include <ros/ros.h>

#include <cell_msgs/CellIO.h>
#include <cell_msgs/RenderInfo.h>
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
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>

#include "depth_safety/camera_pipeline.h"
#include "cell_model/input_checks.h"
#include "depth_safety/render_info.h"

#include "nodelet_common.h"
#include "safety_channel/ros_camera.h"
#include "safety_channel/ros_diagnostics.h"

namespace depth_safety
{
/// What RobotRender published for a frame (its input too): the combined nodelet hands it on.
struct RenderOutputs
{
  sensor_msgs::ImageConstPtr image;
  sensor_msgs::ImageConstPtr robot, nearest, labels, background, exact;  // exact: null unless calibration_due
  cell_msgs::RenderInfoConstPtr render_info;
};

/// The ROS side of RenderStage for one camera (the RobotRender nodelet, or a part of the
/// combined CameraPipeline nodelet): subscribes to the frames, joint states and cell I/O,
/// publishes the virtual images and the render info, then hands them to `sink` (if set); and
/// hands every joint state, before it takes it, to `joint_sink` (if set: the combined
/// nodelet's Distance, so that the camera has one joint-state subscription, not two).
class RobotRenderNode
{
public:
  using Sink = std::function<void(const RenderOutputs&)>;
  using JointSink = std::function<void(const sensor_msgs::JointStateConstPtr&)>;

  RobotRenderNode(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name, const DepthSafetyConfig& config,
                  const std::string& config_hash, const std::string& camera, const std::string& optical_frame, Sink sink = {},
                  JointSink joint_sink = {})
    : name_(name), camera_(camera), optical_frame_(optical_frame), config_hash_(config_hash), sink_(std::move(sink)),
      joint_sink_(std::move(joint_sink))
  {
    init(nh, pnh, config);
  }

  ~RobotRenderNode()
  {
    if (stage_ && render_ahead_)
      std::fprintf(stderr, "robot render for %s: %llu frames rendered ahead, %llu on arrival\n", camera_.c_str(),
                   static_cast<unsigned long long>(stage_->framesRenderedAhead()),
                   static_cast<unsigned long long>(stage_->framesRenderedOnArrival()));
  }

private:
  void init(ros::NodeHandle& nh, ros::NodeHandle& pnh, const DepthSafetyConfig& config)
  {
    std::string description;
    fixed_frame_ = config.fixed_frame;
    render_ahead_ = config.render_ahead;
    const double max_future = config.max_future_stamp_s;
    frame_stamps_ = cell_model::StampCheck(max_future);
    // Joint states come from several publishers (robot driver, door PLC), each with its own
    // stamps: the history orders them per joint (a joint going back starts its series afresh).
    joint_stamps_ = cell_model::StampCheck(max_future);
    io_stamps_ = cell_model::StampCheck(max_future, std::numeric_limits<double>::infinity(), true);  // a state, often latched without a stamp
    tools_ = config.tools;
    faults_ = cell_model::InputFaults({ kFrame, kInfo, kJoints, kIO });

    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    try
    {
      const auto model = cell_model::CellModel::fromString(description);
      // The link poses are the description's root's: the camera is placed in that frame too,
      // by TF (a stock support package's root is not at the cell's origin).
      root_frame_ = model.rootLink();
      stage_ = std::make_unique<RenderStage>(model, config);
    }
    catch (const std::exception& e)
    {
      fail(std::string("cannot build the robot model: ") + e.what());
    }
    tf_ = safety_channel::SharedTransforms::get();
    pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/image", 5);
    labels_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/labels", 5);
    nearest_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/nearest", 5);
    background_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/background_depth/image", 5);
    exact_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/background_depth/exact", 5);
    info_pub_ = nh.advertise<cell_msgs::RenderInfo>(camera_ + "/render_info", 5);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, name_);  // before the subscriptions: the callbacks tick output_diag_; statuses under this nodelet's name, not the manager's
    output_diag_ = std::make_unique<safety_channel::OutputDiagnostic>(*updater_, camera_ + "/robot_depth/image", 20.0, 100.0, 0.5);
    joint_sub_ = nh.subscribe("joint_states", 400, &RobotRenderNode::onJointState, this);
    io_sub_ = nh.subscribe("cell/io", 5, &RobotRenderNode::onCellIO, this);
    image_sub_.subscribe(nh, camera_ + "/depth/image_raw", 5);
    info_sub_.subscribe(nh, camera_ + "/depth/camera_info", 5);
    sync_ = std::make_unique<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>>(image_sub_, info_sub_, 10);
    sync_->registerCallback(boost::bind(&RobotRenderNode::onFrame, this, boost::placeholders::_1, boost::placeholders::_2));
    updater_->setHardwareID(camera_);
    updater_->add(camera_ + " robot render", this, &RobotRenderNode::diagnose);
    diagnostics_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
      guarded("robot render for " + camera_, "diagnostics", [this] { updater_->force_update(); });
    });
    ROS_INFO("robot render for %s: %zu joints, padding %.3f m", camera_.c_str(), stage_->requiredJointCount(), config.padding.offset_m);
  }

  [[noreturn]] void fail(const std::string& why) { failStartup(name_, why); }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    status.add("configuration hash", config_hash_);
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string summary = faults_.recentSummary(steadyNow(), kRecentFaultS);
    if (summary.empty())
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "rendering");
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, summary);
    status.add("render ahead", render_ahead_ ? "true" : "false");
    status.add("frames rendered ahead", stage_->framesRenderedAhead());
    status.add("frames rendered on arrival", stage_->framesRenderedOnArrival());
    cell_model::addInputFaults(status, faults_);
  }

  // A rejected input: counted and logged (throttled). Caller holds mutex_.
  void reject(const char* input, const std::string& why)
  {
    faults_.reject(input, why, steadyNow());
    ROS_ERROR_THROTTLE(1.0, "robot render for %s: %s rejected: %s", camera_.c_str(), input, why.c_str());
  }

  // The camera's poses at `stamp` (0: the latest) by TF.
  CameraPose lookUpPose(const std::string& optical, const ros::Time& stamp, geometry_msgs::Transform* root_tf = nullptr,
                        geometry_msgs::Transform* fixed_tf = nullptr)
  {
    const geometry_msgs::TransformStamped root = tf_->buffer().lookupTransform(root_frame_, optical, stamp);
    const geometry_msgs::TransformStamped fixed =
        fixed_frame_ == root_frame_ ? root : tf_->buffer().lookupTransform(fixed_frame_, optical, stamp);
    if (root_tf)
      *root_tf = root.transform;
    if (fixed_tf)
      *fixed_tf = fixed.transform;
    return { tf2::transformToEigen(root.transform), tf2::transformToEigen(fixed.transform) };
  }

  void onJointState(const sensor_msgs::JointStateConstPtr& msg)
  {
    // The sink first (outside mutex_: it takes its own): the distance of this joint state does
    // not wait for the render ahead it may start here.
    if (joint_sink_)
      joint_sink_(msg);
    takeJointState(msg);
  }

  void takeJointState(const sensor_msgs::JointStateConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      const std::string error = acceptJointState(*stage_, joint_stamps_, *msg);
      if (!error.empty())
      {
        reject(kJoints, error);
        return;
      }
      faults_.accept(kJoints);
      if (render_ahead_ && !optical_frame_.empty())
        stage_->renderAhead([this] { return lookUpPose(optical_frame_, ros::Time(0)); });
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

  void onCellIO(const cell_msgs::CellIOConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      std::string problem = cell_model::checkCellIO(*msg, tools_);
      if (problem.empty())
        problem = io_stamps_.check(msg->header.stamp.toSec(), ros::Time::now().toSec());
      if (!problem.empty())
      {
        // The tool it names cannot be trusted, nor the one before it any longer.
        stage_->toolUnknown();
        reject(kIO, problem);
        return;
      }
      faults_.accept(kIO);
      stage_->setTool(msg->mounted_tool);
    }
    catch (const std::exception& e)
    {
      stage_->toolUnknown();
      reject(kIO, std::string("cannot be used: ") + e.what());
    }
  }

  static sensor_msgs::ImagePtr toImage(const std_msgs::Header& header, const cv::Mat& mat)
  {
    sensor_msgs::ImagePtr out(new sensor_msgs::Image);
    out->header = header;
    out->height = mat.rows;
    out->width = mat.cols;
    out->is_bigendian = 0;
    if (mat.type() == CV_32FC1)
    {
      out->encoding = "32FC1";
      out->step = out->width * 4;
      out->data.resize(static_cast<std::size_t>(out->step) * out->height);
      for (int v = 0; v < mat.rows; ++v)
      {
        float* row = reinterpret_cast<float*>(&out->data[static_cast<std::size_t>(v) * out->step]);
        const float* d = mat.ptr<float>(v);
        for (int u = 0; u < mat.cols; ++u)
          row[u] = d[u] > 0.0f ? d[u] : std::numeric_limits<float>::quiet_NaN();  // REP 118: NaN is "nothing here"
      }
    }
    else
    {
      out->encoding = "16UC1";
      out->step = out->width * 2;
      out->data.resize(static_cast<std::size_t>(out->step) * out->height);
      for (int v = 0; v < mat.rows; ++v)
        std::memcpy(&out->data[static_cast<std::size_t>(v) * out->step], mat.ptr<std::uint16_t>(v), out->step);
    }
    return out;
  }

  // Why the pair cannot be rendered as the camera's ("" when it can), and which input is at
  // fault; the camera model of the pair in `camera`. Caller holds mutex_.
  std::string frameProblem(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info, const char*& input,
                           PinholeIntrinsics& camera)
  {
    input = kFrame;
    std::string problem = cell_model::checkImage(cell_model::imageLayout(image));
    if (problem.empty())
      problem = cell_model::checkFrame(image.header.frame_id, optical_frame_);
    if (problem.empty())
      problem = frame_stamps_.check(image.header.stamp.toSec(), ros::Time::now().toSec());
    if (!problem.empty())
      return problem;
    input = kInfo;
    problem = safety_channel::cameraModelOf(info, camera);
    if (problem.empty())
      problem = cell_model::checkFrame(info.header.frame_id, optical_frame_);
    if (problem.empty() && (info.width != image.width || info.height != image.height))
      problem = "camera_info is " + std::to_string(info.width) + "x" + std::to_string(info.height) + ", the image " +
                std::to_string(image.width) + "x" + std::to_string(image.height);
    return problem;
  }

  void onFrame(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info)
  {
    std::lock_guard<std::mutex> lock(mutex_);  // one frame at a time: the stage is not thread-safe
    try
    {
      const char* input = kFrame;
      PinholeIntrinsics camera;
      const std::string problem = frameProblem(*image, *info, input, camera);
      if (!problem.empty())
      {
        reject(input, problem);
        return;
      }
      faults_.accept(kFrame);
      faults_.accept(kInfo);
      cell_msgs::RenderInfoPtr render_info(new cell_msgs::RenderInfo);
      const CameraPose pose = lookUpPose(image->header.frame_id, image->header.stamp, &render_info->root_T_optical,
                                         &render_info->fixed_T_optical);
      const RenderInputs inputs =
          stage_->frameInputs(image->header.stamp.toSec(), camera, pose);
      const RenderedFrame images = stage_->render(inputs);
      const std_msgs::Header& header = image->header;
      // The exact static cell for the calibration check, for the frames due for one.
      sensor_msgs::ImagePtr exact;
      if (stage_->calibrationDue(header.stamp.toSec()) && !images.exact.empty())
        exact = toImage(header, images.exact);
      const geometry_msgs::Transform root_tf = render_info->root_T_optical, fixed_tf = render_info->fixed_T_optical;
      toRenderInfo(inputs, *render_info);
      render_info->root_T_optical = root_tf;  // as TF gave them: the readers make the same poses of them
      render_info->fixed_T_optical = fixed_tf;
      render_info->header = header;
      render_info->root_frame = root_frame_;
      render_info->fixed_frame = fixed_frame_;
      render_info->rendered_ahead = images.ahead;
      render_info->calibration_due = static_cast<bool>(exact);
      // New messages per output, published as the last step: they belong to the subscribers then.
      sensor_msgs::ImagePtr background = toImage(header, images.background), nearest = toImage(header, images.nearest),
                            labels = toImage(header, images.labels), robot = toImage(header, images.robot);
      output_diag_->tick(header.stamp);
      info_pub_.publish(render_info);
      if (exact)
        exact_pub_.publish(exact);
      background_pub_.publish(background);
      nearest_pub_.publish(nearest);
      labels_pub_.publish(labels);
      pub_.publish(robot);
      if (sink_)
        sink_({ image, robot, nearest, labels, background, exact, render_info });
    }
    catch (const std::exception& e)
    {
      notRendered(image->header.stamp, e.what());
    }
    catch (...)
    {
      notRendered(image->header.stamp, "unknown exception");
    }
  }

  // A frame whose inputs passed but that could not be rendered (no TF, no joint state near its
  // stamp, no cell/io): counted with the frame's input, logged (throttled). Caller holds mutex_.
  void notRendered(const ros::Time& stamp, const std::string& why)
  {
    guarded("robot render for " + camera_, "frame not rendered", [&] { faults_.reject(kFrame, "not rendered: " + why, steadyNow()); });
    ROS_ERROR_THROTTLE(1.0, "robot render for %s: frame %.3f not rendered: %s", camera_.c_str(), stamp.toSec(), why.c_str());
  }

  // The topics, as the input counts name them.
  static constexpr const char* kFrame = "depth/image_raw";
  static constexpr const char* kInfo = "depth/camera_info";
  static constexpr const char* kJoints = "joint_states";
  static constexpr const char* kIO = "cell/io";

  std::string name_, camera_, optical_frame_, config_hash_;
  Sink sink_;
  JointSink joint_sink_;
  std::string fixed_frame_, root_frame_;
  std::vector<std::string> tools_;
  bool render_ahead_ = true;
  std::shared_ptr<safety_channel::SharedTransforms> tf_;  // the process's one (checked: no /tf message can crash the manager)
  ros::Publisher pub_, nearest_pub_, labels_pub_, background_pub_, exact_pub_, info_pub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<safety_channel::OutputDiagnostic> output_diag_;
  ros::SteadyTimer diagnostics_timer_;
  ros::Subscriber joint_sub_, io_sub_;
  message_filters::Subscriber<sensor_msgs::Image> image_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>> sync_;
  std::mutex mutex_;
  // Guarded by mutex_.
  std::unique_ptr<RenderStage> stage_;
  cell_model::StampCheck frame_stamps_, joint_stamps_, io_stamps_;
  cell_model::InputFaults faults_;
};

}  // namespace depth_safety
