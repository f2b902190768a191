// RobotRender: the virtual depth image of the robot for one camera, paired with each real frame
// (same stamp, same size), at the joint state interpolated at the frame's stamp; and the virtual
// depth image of the static cell (the background) for the same frame.
//
// Subscribes: <camera>/depth/image_raw + <camera>/depth/camera_info (same stamp), joint_states,
//             cell/io (the mounted tool); TF from the fixed frame to the camera's optical frame.
// Publishes:  <camera>/robot_depth/image (32FC1 metres, NaN where there is no robot),
//             <camera>/robot_depth/labels (16UC1: 1 + index of the robot part seen, in the order
//             RobotParts gives for the same robot_root_link and tools; 0 = none),
//             <camera>/background_depth/image (32FC1 metres, NaN where nothing: the nearest static
//             surface within ~lateral_margin_px of each pixel, see nearestWithin; rendered again
//             only when the doors, the mounted tool or the camera pose change).
// When a frame cannot be rendered (bad camera_info, no TF, no joint state near its stamp, NaN
// joint angles) nothing is published for it and a throttled error says why; the filter's health
// then goes to fault (its output goes stale), never to "no robot".
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CellIO.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include <boost/bind/bind.hpp>
#include <cstring>
#include <memory>
#include <mutex>

#include "depth_safety/joint_history.h"
#include "depth_safety/robot_depth_model.h"

#include "nodelet_common.h"

namespace depth_safety
{

class RobotRender : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string description;
    RobotPartsParams robot;
    PaddingConfig padding;
    if (!pnh.getParam("camera", camera_))
      fail("parameter ~camera is required");
    pnh.param<std::string>("fixed_frame", fixed_frame_, "cell");
    robot.read(pnh);
    pnh.param("padding_offset_m", padding.offset_m, padding.offset_m);
    pnh.param("padding_scale", padding.scale, padding.scale);
    pnh.param("max_joint_extrapolation_s", max_extrapolation_s_, 0.02);
    pnh.param("lateral_margin_px", lateral_margin_px_, 4);
    if (lateral_margin_px_ < 0 || lateral_margin_px_ > 20)
      fail("parameter ~lateral_margin_px must be in [0, 20]");
    if (!(max_extrapolation_s_ >= 0.0 && max_extrapolation_s_ < 1.0))
      fail("parameter ~max_joint_extrapolation_s must be in [0, 1)");
    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    try
    {
      padding.validate();
      const auto model = cell_model::CellModel::fromString(description);
      model_ = std::make_unique<RobotDepthModel>(model, model.subtreeLinks(robot.root_link), robot.tools, robot.mount_link, padding,
                                                 1024, 1024);
    }
    catch (const std::exception& e)
    {
      fail(std::string("cannot build the robot model: ") + e.what());
    }
    tf_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_);
    pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/image", 5);
    labels_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/labels", 5);
    background_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/background_depth/image", 5);
    joint_sub_ = nh.subscribe("joint_states", 400, &RobotRender::onJointState, this);
    io_sub_ = nh.subscribe("cell/io", 5, &RobotRender::onCellIO, this);
    image_sub_.subscribe(nh, camera_ + "/depth/image_raw", 5);
    info_sub_.subscribe(nh, camera_ + "/depth/camera_info", 5);
    sync_ = std::make_unique<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>>(image_sub_, info_sub_, 10);
    sync_->registerCallback(boost::bind(&RobotRender::onFrame, this, boost::placeholders::_1, boost::placeholders::_2));
    NODELET_INFO("robot render for %s: %zu joints, padding %.3f m", camera_.c_str(), model_->requiredJoints().size(), padding.offset_m);
  }

  [[noreturn]] void fail(const std::string& why) { failStartup(getName(), why); }

  void onJointState(const sensor_msgs::JointStateConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string error;
    if (!addJointState(joints_, *msg, error))
      NODELET_ERROR_THROTTLE(1.0, "robot render for %s: joint state ignored: %s", camera_.c_str(), error.c_str());
  }

  void onCellIO(const cell_msgs::CellIOConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    mounted_tool_ = msg->mounted_tool;
    io_seen_ = true;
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

  // The background changes only with the doors, the tool and the camera: key on those.
  std::string backgroundKey(const cell_model::JointPositions& q, const std::string& tool, const Eigen::Isometry3d& pose,
                            const depth_render::PinholeCamera& camera) const
  {
    std::string key = tool + "|" + std::to_string(camera.width) + "x" + std::to_string(camera.height) + "|" +
                      std::to_string(camera.fx) + "," + std::to_string(camera.cx) + "," + std::to_string(camera.cy);
    for (const auto& joint : model_->backgroundJoints())
    {
      const auto it = q.find(joint);
      key += "|" + std::to_string(std::lround((it == q.end() ? 0.0 : it->second) * 1000.0));  // mm or mrad
    }
    const Eigen::Matrix4d m = pose.matrix();
    for (int i = 0; i < 12; ++i)
      key += "|" + std::to_string(std::lround(m(i % 3, i / 3) * 1e4));
    return key;
  }

  void onFrame(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info)
  {
    std::lock_guard<std::mutex> render_lock(render_mutex_);  // one frame at a time: the model and the background
    try
    {
      if (info->width != image->width || info->height != image->height)
        throw std::runtime_error("camera_info is " + std::to_string(info->width) + "x" + std::to_string(info->height) +
                                 ", the image " + std::to_string(image->width) + "x" + std::to_string(image->height));
      if (!(info->K[0] > 0.0 && info->K[4] > 0.0))
        throw std::runtime_error("camera_info has no focal lengths");
      if (image->header.frame_id.empty())
        throw std::runtime_error("the image has no frame_id");
      const depth_render::PinholeCamera camera{ static_cast<int>(info->width), static_cast<int>(info->height), info->K[0],
                                                info->K[4], info->K[2], info->K[5], 0.2, 12.0 };
      const Eigen::Isometry3d pose =
          tf2::transformToEigen(tf_->lookupTransform(fixed_frame_, image->header.frame_id, image->header.stamp));
      cell_model::JointPositions q;
      std::string tool;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        q = joints_.at(image->header.stamp.toSec(), max_extrapolation_s_);
        if (!io_seen_)
          throw std::runtime_error("no cell/io yet: the mounted tool is unknown");
        tool = mounted_tool_;
      }
      cv::Mat depth, labels;
      model_->render(camera, pose, q, tool, depth, &labels);
      const std::string key = backgroundKey(q, tool, pose, camera);
      if (key != background_key_)
      {
        cv::Mat exact;
        model_->renderBackground(camera, pose, q, tool, exact);
        nearestWithin(exact, lateral_margin_px_, background_);
        background_key_ = key;
      }
      // New messages per output, published as the last step: they belong to the subscribers then.
      sensor_msgs::ImagePtr robot = toImage(image->header, depth);
      sensor_msgs::ImagePtr robot_labels = toImage(image->header, labels);
      sensor_msgs::ImagePtr background = toImage(image->header, background_);
      background_pub_.publish(background);
      labels_pub_.publish(robot_labels);
      pub_.publish(robot);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "robot render for %s: frame %.3f not rendered: %s", camera_.c_str(),
                             image->header.stamp.toSec(), e.what());
    }
  }

  std::string camera_, fixed_frame_;
  double max_extrapolation_s_ = 0.02;
  int lateral_margin_px_ = 4;
  std::unique_ptr<RobotDepthModel> model_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher pub_, labels_pub_, background_pub_;
  cv::Mat background_;  // guarded by render_mutex_
  std::string background_key_;
  ros::Subscriber joint_sub_, io_sub_;
  message_filters::Subscriber<sensor_msgs::Image> image_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>> sync_;
  std::mutex mutex_, render_mutex_;
  JointHistory joints_;
  std::string mounted_tool_;
  bool io_seen_ = false;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::RobotRender, nodelet::Nodelet)
