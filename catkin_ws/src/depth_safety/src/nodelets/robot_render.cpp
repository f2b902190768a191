// RobotRender: the virtual depth image of the robot for one camera, paired with each real frame
// (same stamp, same size), at the joint state interpolated at the frame's stamp.
//
// Subscribes: <camera>/depth/image_raw + <camera>/depth/camera_info (same stamp), joint_states,
//             cell/io (the mounted tool); TF from the fixed frame to the camera's optical frame.
// Publishes:  <camera>/robot_depth/image (32FC1 metres, NaN where there is no robot).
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
#include <deque>
#include <memory>
#include <mutex>

#include "depth_safety/robot_depth_model.h"

namespace depth_safety
{

class RobotRender : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string description, root_link, mount_link;
    std::vector<std::string> tools{ "spindle", "fluidjet_lance", "qa_head" };
    PaddingConfig padding;
    if (!pnh.getParam("camera", camera_))
      fail("parameter ~camera is required");
    pnh.param<std::string>("fixed_frame", fixed_frame_, "cell");
    pnh.param<std::string>("robot_root_link", root_link, "track_carriage");
    pnh.param<std::string>("tool_mount_link", mount_link, "tool_mount");
    pnh.param("tools", tools, tools);
    pnh.param("padding_offset_m", padding.offset_m, padding.offset_m);
    pnh.param("padding_scale", padding.scale, padding.scale);
    pnh.param("max_joint_extrapolation_s", max_extrapolation_s_, 0.02);
    if (!(max_extrapolation_s_ >= 0.0 && max_extrapolation_s_ < 1.0))
      fail("parameter ~max_joint_extrapolation_s must be in [0, 1)");
    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");
    try
    {
      padding.validate();
      const auto model = cell_model::CellModel::fromString(description);
      model_ = std::make_unique<RobotDepthModel>(model, model.subtreeLinks(root_link), tools, mount_link, padding, 1024, 1024);
    }
    catch (const std::exception& e)
    {
      fail(std::string("cannot build the robot model: ") + e.what());
    }
    tf_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_);
    pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/robot_depth/image", 5);
    joint_sub_ = nh.subscribe("joint_states", 400, &RobotRender::onJointState, this);
    io_sub_ = nh.subscribe("cell/io", 5, &RobotRender::onCellIO, this);
    image_sub_.subscribe(nh, camera_ + "/depth/image_raw", 5);
    info_sub_.subscribe(nh, camera_ + "/depth/camera_info", 5);
    sync_ = std::make_unique<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>>(image_sub_, info_sub_, 10);
    sync_->registerCallback(boost::bind(&RobotRender::onFrame, this, boost::placeholders::_1, boost::placeholders::_2));
    NODELET_INFO("robot render for %s: %zu joints, padding %.3f m", camera_.c_str(), model_->requiredJoints().size(), padding.offset_m);
  }

  [[noreturn]] void fail(const std::string& why)
  {
    NODELET_FATAL("%s", why.c_str());
    throw std::runtime_error(why);
  }

  void onJointState(const sensor_msgs::JointStateConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!joints_.empty() && msg->header.stamp < joints_.back()->header.stamp)
      joints_.clear();  // time went backwards (a looping bag): start afresh
    joints_.push_back(msg);
    while (joints_.size() > 2 && (msg->header.stamp - joints_.front()->header.stamp).toSec() > 2.0)
      joints_.pop_front();
  }

  void onCellIO(const cell_msgs::CellIOConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    mounted_tool_ = msg->mounted_tool;
    io_seen_ = true;
  }

  // Joint positions at `stamp`: linear interpolation between the two joint states around it, or
  // the newest one when the frame is at most max_extrapolation_s newer. Throws when there is none.
  cell_model::JointPositions jointsAt(const ros::Time& stamp)
  {
    if (joints_.empty())
      throw std::runtime_error("no joint states yet");
    const auto& newest = joints_.back();
    if (stamp >= newest->header.stamp)
    {
      if ((stamp - newest->header.stamp).toSec() > max_extrapolation_s_)
        throw std::runtime_error("the newest joint state is " + std::to_string((stamp - newest->header.stamp).toSec()) +
                                 " s older than the frame");
      return positions(*newest, *newest, 0.0);
    }
    if (stamp < joints_.front()->header.stamp)
      throw std::runtime_error("the frame is older than every buffered joint state");
    for (std::size_t i = 1; i < joints_.size(); ++i)
      if (joints_[i]->header.stamp >= stamp)
      {
        const auto& a = *joints_[i - 1];
        const auto& b = *joints_[i];
        const double span = (b.header.stamp - a.header.stamp).toSec();
        return positions(a, b, span > 0.0 ? (stamp - a.header.stamp).toSec() / span : 0.0);
      }
    return positions(*newest, *newest, 0.0);
  }

  static cell_model::JointPositions positions(const sensor_msgs::JointState& a, const sensor_msgs::JointState& b, double w)
  {
    if (a.name.size() != a.position.size() || b.name.size() != b.position.size())
      throw std::runtime_error("a joint state has different numbers of names and positions");
    cell_model::JointPositions q;
    for (std::size_t i = 0; i < a.name.size(); ++i)
      q[a.name[i]] = a.position[i];
    for (std::size_t i = 0; i < b.name.size(); ++i)
    {
      auto it = q.find(b.name[i]);
      q[b.name[i]] = it == q.end() ? b.position[i] : it->second + w * (b.position[i] - it->second);
    }
    return q;
  }

  void onFrame(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info)
  {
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
        q = jointsAt(image->header.stamp);
        if (!io_seen_)
          throw std::runtime_error("no cell/io yet: the mounted tool is unknown");
        tool = mounted_tool_;
      }
      cv::Mat depth;
      model_->render(camera, pose, q, tool, depth);
      sensor_msgs::ImagePtr out(new sensor_msgs::Image);
      out->header = image->header;
      out->height = image->height;
      out->width = image->width;
      out->encoding = "32FC1";
      out->is_bigendian = 0;
      out->step = out->width * 4;
      out->data.resize(static_cast<std::size_t>(out->step) * out->height);
      for (int v = 0; v < depth.rows; ++v)
      {
        float* row = reinterpret_cast<float*>(&out->data[static_cast<std::size_t>(v) * out->step]);
        const float* d = depth.ptr<float>(v);
        for (int u = 0; u < depth.cols; ++u)
          row[u] = d[u] > 0.0f ? d[u] : std::numeric_limits<float>::quiet_NaN();  // REP 118: NaN is "no robot here"
      }
      pub_.publish(out);  // last touch: the message belongs to the subscribers now
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "robot render for %s: frame %.3f not rendered: %s", camera_.c_str(),
                             image->header.stamp.toSec(), e.what());
    }
  }

  std::string camera_, fixed_frame_;
  double max_extrapolation_s_ = 0.02;
  std::unique_ptr<RobotDepthModel> model_;
  std::unique_ptr<tf2_ros::Buffer> tf_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher pub_;
  ros::Subscriber joint_sub_, io_sub_;
  message_filters::Subscriber<sensor_msgs::Image> image_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>> sync_;
  std::mutex mutex_;
  std::deque<sensor_msgs::JointStateConstPtr> joints_;
  std::string mounted_tool_;
  bool io_seen_ = false;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::RobotRender, nodelet::Nodelet)
