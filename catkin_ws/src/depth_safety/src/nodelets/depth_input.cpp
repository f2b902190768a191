// DepthInput: a stock depth driver's layout as the pipeline's input (launch/hardware.launch).
//
// Subscribes: ~image_topic + ~info_topic (same stamp; e.g. kinect2_bridge's
//             /<base>/sd/image_depth_rect and /<base>/sd/camera_info), never lazily.
// Publishes:  <camera>/depth/image_raw + <camera>/depth/camera_info, what RobotRender and
//             RobotFilter take: the stamps moved back by ~stamp_offset_s (a driver that stamps
//             on reception, not at exposure: the exposure was that much earlier), the frame
//             name as the driver gave it (the description adds the driver's frame names), the
//             camera_info as adaptDriverCameraInfo makes it (a rectified input's K from P, D
//             zero). With no offset and nothing to change the driver's own messages are passed
//             on (zero-copy); with an offset, a new message per output.
//             /diagnostics under this nodelet's name: frames passed and refused, the newest reason.
//
// A refused frame (a distorted image on an input that must be rectified, an unusable
// camera_info, a stamp the offset would move before time 0) is not passed on: the reason is
// logged (throttled) and in the diagnostics, and the pipeline's watchdogs make the camera a fault.
// Parameters (strict, a misspelt key refuses to start): camera (required), image_topic,
// info_topic (required), rectified (false: the image is the driver's rectified one; a non-zero D
// is then the raw lens', and the image follows P), stamp_offset_s (0 to 1).
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <diagnostic_updater/diagnostic_updater.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <boost/bind/bind.hpp>
#include <memory>
#include <mutex>

#include "cell_model/input_checks.h"
#include "nodelet_common.h"

namespace depth_safety
{

class DepthInput : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string image_topic, info_topic;
    try
    {
      cell_model::ConfigReader r = safety_channel::privateConfig(pnh, getName());
      r.require("camera", camera_);
      r.require("image_topic", image_topic);
      r.require("info_topic", info_topic);
      r.get("rectified", rectified_);
      r.get("stamp_offset_s", stamp_offset_s_, cell_model::Range::closed(0.0, 1.0));
      // A raw topic declared rectified would have its distortion dropped: the names tell.
      r.check(!rectified_ || image_topic.find("rect") != std::string::npos,
              "parameter ~rectified is true but ~image_topic '" + image_topic +
                  "' is not a rectified image (a driver names those *rect*, e.g. sd/image_depth_rect)");
      safety_channel::finishConfig(r);
    }
    catch (const std::invalid_argument& e)
    {
      failStartup(getName(), e.what());
    }
    faults_ = cell_model::InputFaults({ kFrame });
    image_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/depth/image_raw", 5);
    info_pub_ = nh.advertise<sensor_msgs::CameraInfo>(camera_ + "/depth/camera_info", 5);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID(camera_);
    updater_->add(camera_ + " depth input", this, &DepthInput::diagnose);
    image_sub_.subscribe(nh, image_topic, 5);
    info_sub_.subscribe(nh, info_topic, 5);
    sync_ = std::make_unique<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>>(image_sub_, info_sub_, 10);
    sync_->registerCallback(boost::bind(&DepthInput::onFrame, this, boost::placeholders::_1, boost::placeholders::_2));
    diagnostics_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
      try
      {
        updater_->force_update();
      }
      catch (const std::exception& e)
      {
        NODELET_ERROR_THROTTLE(1.0, "depth input for %s: diagnostics: %s", camera_.c_str(), e.what());
      }
    });
    NODELET_INFO("depth input for %s: %s + %s, %s, stamps moved back by %.3f s", camera_.c_str(), image_sub_.getTopic().c_str(),
                 info_sub_.getTopic().c_str(), rectified_ ? "rectified by the driver" : "must carry no distortion", stamp_offset_s_);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto recent = faults_.recent(ros::SteadyTime::now().toSec(), 1.0);
    if (recent.empty())
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "passing frames on");
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "frames refused: " + recent.front());
    status.add("rectified", rectified_ ? "true" : "false");
    status.add("stamp offset (s)", stamp_offset_s_);
    cell_model::addInputFaults(status, faults_);
  }

  void onFrame(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info)
  {
    try
    {
      cell_model::CameraInfoFields fields;
      std::string problem = cell_model::adaptDriverCameraInfo(cell_model::cameraInfoFields(*info), rectified_, fields);
      const double stamp = image->header.stamp.toSec() - stamp_offset_s_;
      if (problem.empty() && !(stamp > 0.0))
        problem = "stamp " + std::to_string(image->header.stamp.toSec()) + " s less the offset is not after time 0";
      if (!problem.empty())
      {
        std::lock_guard<std::mutex> lock(mutex_);
        faults_.reject(kFrame, problem, ros::SteadyTime::now().toSec());
        NODELET_ERROR_THROTTLE(1.0, "depth input for %s: frame refused: %s", camera_.c_str(), problem.c_str());
        return;
      }
      const bool same_info = fields.K == cell_model::cameraInfoFields(*info).K && fields.D == cell_model::cameraInfoFields(*info).D;
      if (stamp_offset_s_ == 0.0 && same_info)
      {
        info_pub_.publish(info);  // the driver's own messages: nothing to change
        image_pub_.publish(image);
      }
      else
      {
        const ros::Time t(stamp);
        sensor_msgs::CameraInfoPtr out_info(new sensor_msgs::CameraInfo(*info));
        out_info->header.stamp = t;
        std::copy(fields.K.begin(), fields.K.end(), out_info->K.begin());
        out_info->D = fields.D;
        sensor_msgs::ImagePtr out_image;
        if (stamp_offset_s_ == 0.0)
          out_image = boost::const_pointer_cast<sensor_msgs::Image>(image);  // never touched: published as it came
        else
        {
          out_image.reset(new sensor_msgs::Image(*image));
          out_image->header.stamp = t;
        }
        info_pub_.publish(out_info);
        image_pub_.publish(out_image);  // last touch: the messages belong to the subscribers now
      }
      std::lock_guard<std::mutex> lock(mutex_);
      faults_.accept(kFrame);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "depth input for %s: %s", camera_.c_str(), e.what());
    }
    catch (...)
    {
      NODELET_ERROR_THROTTLE(1.0, "depth input for %s: unknown exception", camera_.c_str());
    }
  }

  static constexpr const char* kFrame = "driver frame";
  std::string camera_;
  bool rectified_ = false;
  double stamp_offset_s_ = 0.0;
  std::mutex mutex_;
  cell_model::InputFaults faults_;
  ros::Publisher image_pub_, info_pub_;
  message_filters::Subscriber<sensor_msgs::Image> image_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>> sync_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::SteadyTimer diagnostics_timer_;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::DepthInput, nodelet::Nodelet)
