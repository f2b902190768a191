// RobotFilter: the real depth image with the robot removed (paper eq. 5), and the camera's
// health (section 6.3), for one camera.
//
// Subscribes: <camera>/depth/image_raw (16UC1 or 32FC1), <camera>/robot_depth/nearest and
//             <camera>/background_depth/image (32FC1, same stamp, from RobotRender, which has
//             already taken the nearest surface within its ~lateral_margin_px in both).
// Publishes:  <camera>/filtered_depth/image (the real image's encoding; the robot, the static cell
//             and what is behind them at max_depth_m: what is left are obstacles),
//             <camera>/health (cell_msgs/SensorHealth, with every frame and at health_rate_hz from
//             a steady timer), /diagnostics.
// The health is a fault while any check of SensorHealthMonitor fails, and also when no filtered
// frame has come out for max_age_s (the render failed, or its input is missing).
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/SensorHealth.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/Image.h>

#include <boost/bind/bind.hpp>
#include <memory>
#include <mutex>

#include "depth_safety/robot_depth_model.h"
#include "depth_safety/robot_filter.h"
#include "depth_safety/sensor_health.h"

#include "nodelet_common.h"

namespace depth_safety
{
namespace
{

double steadyNow() { return ros::WallTime::now().toSec(); }

template <typename T>
std::size_t countInvalid(const sensor_msgs::Image& image)
{
  std::size_t n = 0;
  for (std::uint32_t v = 0; v < image.height; ++v)
  {
    const T* row = reinterpret_cast<const T*>(&image.data[static_cast<std::size_t>(v) * image.step]);
    for (std::uint32_t u = 0; u < image.width; ++u)
      n += DepthTraits<T>::valid(row[u]) ? 0 : 1;
  }
  return n;
}

}  // namespace

class RobotFilter : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    if (!pnh.getParam("camera", camera_))
      fail("parameter ~camera is required");
    double margin = config_.margin_m, max_depth = config_.max_depth_m, health_rate = 10.0,
           background_margin = config_.background_margin_m;
    pnh.param("margin_m", margin, margin);
    pnh.param("background_margin_m", background_margin, background_margin);
    if (!(background_margin >= 0.0 && background_margin < 0.5))
      fail("parameter ~background_margin_m must be in [0, 0.5) m");
    pnh.param("max_depth_m", max_depth, max_depth);
    pnh.param("min_rate_hz", health_config_.min_rate_hz, health_config_.min_rate_hz);
    pnh.param("max_invalid_fraction", health_config_.max_invalid_fraction, health_config_.max_invalid_fraction);
    pnh.param("max_age_s", health_config_.max_age_s, health_config_.max_age_s);
    pnh.param("max_repeats", health_config_.max_repeats, health_config_.max_repeats);
    pnh.param("health_rate_hz", health_rate, health_rate);
    if (!(margin >= 0.0 && margin < 0.5))
      fail("parameter ~margin_m must be in [0, 0.5) m");
    if (!(max_depth > 0.5 && max_depth < 20.0))
      fail("parameter ~max_depth_m must be in (0.5, 20) m");
    if (!(health_rate > 0.0))
      fail("parameter ~health_rate_hz must be > 0");
    try
    {
      health_ = std::make_unique<SensorHealthMonitor>(health_config_);
    }
    catch (const std::invalid_argument& e)
    {
      fail(e.what());
    }
    config_.margin_m = static_cast<float>(margin);
    config_.background_margin_m = static_cast<float>(background_margin);
    config_.max_depth_m = static_cast<float>(max_depth);

    filtered_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/filtered_depth/image", 5);
    health_pub_ = nh.advertise<cell_msgs::SensorHealth>(camera_ + "/health", 10);
    real_sub_.subscribe(nh, camera_ + "/depth/image_raw", 5);
    virtual_sub_.subscribe(nh, camera_ + "/robot_depth/nearest", 5);
    background_sub_.subscribe(nh, camera_ + "/background_depth/image", 5);
    real_sub_.registerCallback(boost::bind(&RobotFilter::onReal, this, boost::placeholders::_1));
    sync_ = std::make_unique<Sync>(real_sub_, virtual_sub_, background_sub_, 10);
    sync_->registerCallback(boost::bind(&RobotFilter::onPair, this, boost::placeholders::_1, boost::placeholders::_2,
                                        boost::placeholders::_3));
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
    updater_->setHardwareID(camera_);
    updater_->add(camera_ + " depth health", this, &RobotFilter::diagnose);
    timer_ = nh.createWallTimer(ros::WallDuration(1.0 / health_rate), [this](const ros::WallTimerEvent&) {
      publishHealth();
      updater_->force_update();
    });
  }

  [[noreturn]] void fail(const std::string& why) { failStartup(getName(), why); }

  // Every real frame feeds the health, filtered or not.
  void onReal(const sensor_msgs::ImageConstPtr& image)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string problem = check(*image);
    if (!problem.empty())
    {
      health_->onMalformed(steadyNow(), problem);
      NODELET_ERROR_THROTTLE(1.0, "robot filter for %s: %s", camera_.c_str(), problem.c_str());
      return;
    }
    const std::size_t invalid =
        image->encoding == "16UC1" ? countInvalid<std::uint16_t>(*image) : countInvalid<float>(*image);
    health_->onFrame(image->header.stamp.toSec(), steadyNow(), invalid, static_cast<std::size_t>(image->width) * image->height,
                     contentHash(image->data.data(), image->data.size()));
    last_stamp_ = image->header.stamp;
    frame_id_ = image->header.frame_id;
  }

  static std::string check(const sensor_msgs::Image& image)
  {
    if (image.encoding != "16UC1" && image.encoding != "32FC1")
      return "encoding '" + image.encoding + "' is not 16UC1 or 32FC1 (REP 118)";
    const std::size_t bytes = image.encoding == "16UC1" ? 2 : 4;
    if (image.width == 0 || image.height == 0 || image.step < image.width * bytes ||
        image.data.size() < static_cast<std::size_t>(image.step) * image.height)
      return "image of " + std::to_string(image.width) + "x" + std::to_string(image.height) + " has an inconsistent size";
    if (image.is_bigendian)
      return "big-endian images are not supported";
    return "";
  }

  static bool matches(const sensor_msgs::Image& virt, const sensor_msgs::Image& real)
  {
    return virt.encoding == "32FC1" && virt.width == real.width && virt.height == real.height && !virt.is_bigendian &&
           virt.step >= virt.width * 4 && virt.data.size() >= static_cast<std::size_t>(virt.step) * virt.height;
  }

  void onPair(const sensor_msgs::ImageConstPtr& real, const sensor_msgs::ImageConstPtr& robot,
              const sensor_msgs::ImageConstPtr& background)
  {
    std::string problem = check(*real);
    if (problem.empty() && !matches(*robot, *real))
      problem = "the virtual robot image (" + robot->encoding + " " + std::to_string(robot->width) + "x" +
                std::to_string(robot->height) + ") does not match the real one";
    if (problem.empty() && !matches(*background, *real))
      problem = "the background image (" + background->encoding + " " + std::to_string(background->width) + "x" +
                std::to_string(background->height) + ") does not match the real one";
    if (!problem.empty())
    {
      std::lock_guard<std::mutex> lock(mutex_);
      health_->onMalformed(steadyNow(), problem);
      NODELET_ERROR_THROTTLE(1.0, "robot filter for %s: %s", camera_.c_str(), problem.c_str());
      return;
    }
    sensor_msgs::ImagePtr out(new sensor_msgs::Image);
    out->header = real->header;
    out->height = real->height;
    out->width = real->width;
    out->encoding = real->encoding;
    out->is_bigendian = 0;
    out->step = real->step;
    out->data.resize(real->data.size());
    const auto* virt = reinterpret_cast<const float*>(robot->data.data());
    const std::size_t virt_step = robot->step;
    const auto* back = reinterpret_cast<const float*>(background->data.data());
    const std::size_t back_step = background->step;
    if (real->encoding == "16UC1")
      filterRobot<std::uint16_t>(reinterpret_cast<const std::uint16_t*>(real->data.data()), real->step, virt, virt_step,
                                 static_cast<int>(real->width), static_cast<int>(real->height), config_,
                                 reinterpret_cast<std::uint16_t*>(out->data.data()), out->step, back, back_step);
    else
      filterRobot<float>(reinterpret_cast<const float*>(real->data.data()), real->step, virt, virt_step,
                         static_cast<int>(real->width), static_cast<int>(real->height), config_,
                         reinterpret_cast<float*>(out->data.data()), out->step, back, back_step);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_filtered_steady_ = steadyNow();
    }
    filtered_pub_.publish(out);  // last touch: the message belongs to the subscribers now
    publishHealth();
  }

  HealthReport report()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = steadyNow();
    HealthReport r = health_->evaluate(now);
    // The filter's own output must keep coming: a frame that could not be rendered or paired
    // leaves the camera unusable.
    if (last_filtered_steady_ < 0.0 || now - last_filtered_steady_ > health_config_.max_age_s)
    {
      r.reasons.push_back(last_filtered_steady_ < 0.0 ? "no filtered frame yet (no virtual robot image)"
                                                      : "no filtered frame for " + std::to_string(now - last_filtered_steady_) + " s");
      r.ok = false;
    }
    return r;
  }

  void publishHealth()
  {
    const HealthReport r = report();
    cell_msgs::SensorHealthPtr msg(new cell_msgs::SensorHealth);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      msg->header.stamp = last_stamp_;
      msg->header.frame_id = frame_id_;
    }
    msg->sensor = camera_;
    msg->ok = r.ok;
    msg->reasons = r.reasons;
    msg->rate_hz = r.rate_hz;
    msg->invalid_fraction = r.invalid_fraction;
    msg->age_s = std::isfinite(r.age_s) ? r.age_s : -1.0;
    msg->repeats = r.repeats;
    health_pub_.publish(msg);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    const HealthReport r = report();
    std::string summary;
    for (const auto& reason : r.reasons)
      summary += (summary.empty() ? "" : "; ") + reason;
    status.summary(r.ok ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR,
                   r.ok ? "healthy" : summary);
    status.add("frame rate F (Hz)", r.rate_hz);
    status.add("invalid pixels n_B / pixels", r.invalid_fraction);
    status.add("age (s)", r.age_s);
    status.add("repeats", r.repeats);
  }

  std::string camera_;
  RobotFilterConfig config_;
  HealthConfig health_config_;
  std::unique_ptr<SensorHealthMonitor> health_;
  ros::Publisher filtered_pub_, health_pub_;
  message_filters::Subscriber<sensor_msgs::Image> real_sub_, virtual_sub_, background_sub_;
  using Sync = message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::Image>;
  std::unique_ptr<Sync> sync_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer timer_;
  std::mutex mutex_;
  double last_filtered_steady_ = -1.0;
  ros::Time last_stamp_;
  std::string frame_id_;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::RobotFilter, nodelet::Nodelet)
