// RobotFilter (robot_filter_node.h: RobotFilterNode, the nodelet robot_filter.cpp): the real depth image with the robot removed (paper eq. 5), and the camera's
// health (section 6.3), for one camera.
//
// Subscribes: <camera>/depth/image_raw (16UC1 or 32FC1), <camera>/robot_depth/nearest and
//             <camera>/background_depth/image (32FC1, same stamp, from RobotRender, which has
//             already taken the nearest surface within its ~lateral_margin_px in both),
//             <camera>/depth/camera_info (checked: a bad one makes the camera unhealthy),
//             <camera>/background_depth/exact and <camera>/render_info (the static cell as
//             rendered, for the frames due for the calibration check, and the camera model it
//             was rendered with, from RobotRender).
// The filter itself is depth_safety::filterFrame (camera_pipeline.h).
// Publishes:  <camera>/filtered_depth/image (the real image's encoding; the robot, the static cell
//             and what is behind them at max_depth_m: what is left are obstacles),
//             <camera>/health (cell_msgs/SensorHealth, with every frame and at health_rate_hz from
//             a steady timer), <camera>/calibration (cell_msgs/CalibrationCheck, after each check),
//             /diagnostics.
// The calibration check (calibration_check.h) runs on its own thread, off the frame's path, on
// the frames RobotRender sent the exact static cell for: confirm_checks failing checks in a row
// make the camera's health a fault naming the pose error ("calibration check: moved 50 mm ...")
// until a check passes again.
// The health is a fault while any check of SensorHealthMonitor fails, and also when no filtered
// frame has come out for max_age_s (the render failed, or its input is missing), and while the
// newest camera_info is unusable. Every input is checked first (input_checks.h: layout against
// the data, the camera's optical frame ~optical_frame, stamps not more than ~max_future_stamp_s
// ahead of the clock); a rejected one is counted per input in /diagnostics with its reason, and
// a rejected frame is a malformed frame of the camera's health. No exception leaves a callback.
#pragma once

#include <ros/ros.h>

#include <cell_msgs/CalibrationCheck.h>
#include <cell_msgs/RenderInfo.h>
#include <cell_msgs/SensorHealth.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <boost/bind/bind.hpp>
#include <functional>
#include <memory>
#include <mutex>

#include "cell_model/latest_job_worker.h"
#include "depth_safety/calibration_check.h"
#include "depth_safety/camera_pipeline.h"
#include "cell_model/input_checks.h"
#include "depth_safety/render_info.h"
#include "depth_safety/robot_depth_model.h"
#include "depth_safety/robot_filter.h"
#include "cell_model/sensor_health.h"

#include "nodelet_common.h"
#include "safety_channel/ros_camera.h"
#include "safety_channel/ros_diagnostics.h"

namespace depth_safety
{
namespace
{

// The calibration check's thread yields to the manager's workers: its answer may come late, the
// frames, distances and watchdogs must not (a full fresh-clone run once saw the manager stall
// 0.15 s on a loaded machine, long enough for the watchdogs to stop the cell).
constexpr int kCalibrationNice = 10;


template <typename T>
std::size_t countInvalid(const sensor_msgs::Image& image)
{
  std::size_t n = 0;
  for (std::uint32_t v = 0; v < image.height; ++v)
  {
    const T* row = reinterpret_cast<const T*>(&image.data[static_cast<std::size_t>(v) * image.step]);
    for (std::uint32_t u = 0; u < image.width; ++u)
      n += cell_model::DepthTraits<T>::valid(row[u]) ? 0 : 1;
  }
  return n;
}

}  // namespace

/// The ROS side of the filter and the camera's health for one camera (the RobotFilter nodelet,
/// or a part of the combined CameraPipeline nodelet). It takes every real frame from its topic
/// for the health; standalone (`subscribe_frames`), RobotRender's images from theirs too; in the
/// combined nodelet it is handed them (onPair, onCalibrationFrame). Each filtered image is published, then
/// handed to `sink` (if set).
class RobotFilterNode
{
public:
  using Sink = std::function<void(const sensor_msgs::ImageConstPtr& filtered)>;

  RobotFilterNode(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name, const DepthSafetyConfig& config,
                  const std::string& config_hash, const std::string& camera, const std::string& optical_frame,
                  bool subscribe_frames, Sink sink = {})
    : name_(name), camera_(camera), optical_frame_(optical_frame), config_hash_(config_hash), sink_(std::move(sink))
  {
    init(nh, pnh, config, subscribe_frames);
  }

private:
  struct CalibrationJob
  {
    sensor_msgs::ImageConstPtr real, robot, exact;
    PinholeIntrinsics intrinsics;
  };

  void init(ros::NodeHandle& nh, ros::NodeHandle& pnh, const DepthSafetyConfig& config, bool subscribe_frames)
  {
    const double health_rate = config.health_rate_hz, max_future = config.max_future_stamp_s;
    config_ = config.filter;
    health_config_ = config.health;
    calibration_config_ = config.calibration;
    try
    {
      health_ = std::make_unique<cell_model::SensorHealthMonitor>(health_config_);
      calibration_ = std::make_unique<CalibrationMonitor>(calibration_config_);
    }
    catch (const std::invalid_argument& e)
    {
      fail(e.what());
    }
    // Stamps going back are the health monitor's to judge ("stamp went backwards").
    image_stamps_ = cell_model::StampCheck(max_future);
    info_stamps_ = cell_model::StampCheck(max_future);
    faults_ = cell_model::InputFaults({ kImage, kInfo, kRobot, kBackground, kExact });

    filtered_pub_ = nh.advertise<sensor_msgs::Image>(camera_ + "/filtered_depth/image", 5);
    health_pub_ = nh.advertise<cell_msgs::SensorHealth>(camera_ + "/health", 10);
    calibration_pub_ = nh.advertise<cell_msgs::CalibrationCheck>(camera_ + "/calibration", 10);
    calibration_worker_ = std::make_unique<cell_model::LatestJobWorker<CalibrationJob>>(
        [this](CalibrationJob& job) { runCalibrationCheck(job); },
        [this](const std::string& what) {
          ROS_ERROR_THROTTLE(1.0, "robot filter for %s: calibration check: %s", camera_.c_str(), what.c_str());
        },
        kCalibrationNice);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, name_);  // before the subscriptions: the callbacks tick output_diag_; statuses under this nodelet's name, not the manager's
    output_diag_ = std::make_unique<safety_channel::OutputDiagnostic>(*updater_, camera_ + "/filtered_depth/image", health_config_.min_rate_hz, 100.0, 0.5);
    subscribeFrames(nh, subscribe_frames);
    info_sub_ = nh.subscribe(camera_ + "/depth/camera_info", 5, &RobotFilterNode::onInfo, this);
    updater_->setHardwareID(camera_);
    updater_->add(camera_ + " depth health", this, &RobotFilterNode::diagnose);
    timer_ = nh.createSteadyTimer(ros::WallDuration(1.0 / health_rate), [this](const ros::SteadyTimerEvent&) {
      try
      {
        publishHealth();
        updater_->force_update();
      }
      catch (const std::exception& e)
      {
        ROS_ERROR_THROTTLE(1.0, "robot filter for %s: health timer: %s", camera_.c_str(), e.what());
      }
      catch (...)
      {
        ROS_ERROR_THROTTLE(1.0, "robot filter for %s: health timer: unknown exception", camera_.c_str());
      }
    });
  }

  // Every real frame feeds the health; with `pairs`, the filter's inputs come from their topics too.
  void subscribeFrames(ros::NodeHandle& nh, bool pairs)
  {
    real_sub_.subscribe(nh, camera_ + "/depth/image_raw", 5);
    real_sub_.registerCallback(boost::bind(&RobotFilterNode::onReal, this, boost::placeholders::_1));
    if (!pairs)
      return;
    virtual_sub_.subscribe(nh, camera_ + "/robot_depth/nearest", 5);
    background_sub_.subscribe(nh, camera_ + "/background_depth/image", 5);
    sync_ = std::make_unique<Sync>(real_sub_, virtual_sub_, background_sub_, 10);
    sync_->registerCallback(boost::bind(&RobotFilterNode::onPair, this, boost::placeholders::_1, boost::placeholders::_2,
                                        boost::placeholders::_3));
    exact_sub_.subscribe(nh, camera_ + "/background_depth/exact", 5);
    render_info_sub_.subscribe(nh, camera_ + "/render_info", 5);
    calibration_sync_ = std::make_unique<CalibrationSync>(real_sub_, virtual_sub_, exact_sub_, render_info_sub_, 10);
    calibration_sync_->registerCallback(boost::bind(&RobotFilterNode::onCalibrationFrame, this, boost::placeholders::_1,
                                                    boost::placeholders::_2, boost::placeholders::_3, boost::placeholders::_4));
  }

  [[noreturn]] void fail(const std::string& why) { failStartup(name_, why); }

public:
  ~RobotFilterNode() { calibration_worker_.reset(); }  // its thread uses the members below

  // A frame due for the calibration check: handed to the worker (the images are shared and never
  // written, so no copy); a newer one replaces one still waiting.
  void onCalibrationFrame(const sensor_msgs::ImageConstPtr& real, const sensor_msgs::ImageConstPtr& robot,
                          const sensor_msgs::ImageConstPtr& exact, const cell_msgs::RenderInfoConstPtr& info)
  {
    try
    {
      if (!check(*real).empty())
        return;  // onReal has rejected it
      std::string problem = matches(*robot, *real);
      if (problem.empty())
        problem = matches(*exact, *real);
      if (problem.empty() && (robot->step != robot->width * sizeof(float) || exact->step != exact->width * sizeof(float)))
        problem = "rows are padded (step != width * 4)";
      if (problem.empty())
        problem = checkRenderInfo(*info, cell_model::kMaxImageSide);
      if (problem.empty() && (info->width != real->width || info->height != real->height))
        problem = "the render info is " + std::to_string(info->width) + "x" + std::to_string(info->height);
      // The camera model the static cell was rendered with: the check's projection.
      CalibrationJob job{ real, robot, exact, problem.empty() ? fromRenderInfo(*info, 0.0).camera : PinholeIntrinsics() };
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!problem.empty())
        {
          reject(kExact, "the exact static cell: " + problem, false);
          return;
        }
        faults_.accept(kExact);
      }
      calibration_worker_->post(std::move(job));
    }
    catch (const std::exception& e)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(kExact, std::string("calibration frame not taken: ") + e.what(), false);
    }
    catch (...)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(kExact, "calibration frame not taken: unknown exception", false);
    }
  }

  void runCalibrationCheck(CalibrationJob& job)
  {
    const double start = steadyNow();
    const auto* exact = reinterpret_cast<const float*>(job.exact->data.data());
    const auto* robot = reinterpret_cast<const float*>(job.robot->data.data());
    const CalibrationResult r =
        job.real->encoding == "16UC1"
            ? checkCalibration(reinterpret_cast<const std::uint16_t*>(job.real->data.data()), job.real->step, exact, robot,
                               job.intrinsics, calibration_config_)
            : checkCalibration(reinterpret_cast<const float*>(job.real->data.data()), job.real->step, exact, robot,
                               job.intrinsics, calibration_config_);
    const double duration_ms = 1000.0 * (steadyNow() - start);
    cell_msgs::CalibrationCheckPtr msg(new cell_msgs::CalibrationCheck);
    bool faulted = false, was_faulted = false;
    std::string reason;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      was_faulted = calibration_->faulted();
      calibration_->onResult(job.real->header.stamp.toSec(), r);
      faulted = calibration_->faulted();
      reason = calibration_->reason();
      last_calibration_ms_ = duration_ms;
    }
    if (faulted && !was_faulted)
      ROS_ERROR("robot filter for %s: %s", camera_.c_str(), reason.c_str());
    else if (!faulted && was_faulted)
      ROS_WARN("robot filter for %s: calibration check passes again: %s", camera_.c_str(), describe(r).c_str());
    msg->header = job.real->header;
    msg->camera = camera_;
    msg->decided = r.decided;
    msg->ok = r.ok;
    msg->faulted = faulted;
    msg->points = static_cast<std::uint32_t>(r.points);
    msg->residual_mm = r.residual_mm;
    msg->aligned_residual_mm = r.aligned_residual_mm;
    msg->translation_mm = r.translation_mm;
    msg->rotation_deg = r.rotation_deg;
    const Eigen::Quaterniond rotation(r.correction.linear());
    msg->correction.translation.x = r.correction.translation().x();
    msg->correction.translation.y = r.correction.translation().y();
    msg->correction.translation.z = r.correction.translation().z();
    msg->correction.rotation.x = rotation.x();
    msg->correction.rotation.y = rotation.y();
    msg->correction.rotation.z = rotation.z();
    msg->correction.rotation.w = rotation.w();
    msg->duration_ms = duration_ms;
    msg->reason = r.reason;
    calibration_pub_.publish(msg);  // last touch
    if (faulted != was_faulted)
      publishHealth();
  }

  // A rejected input: counted, logged (throttled), and, when it is the camera's own frame, a
  // malformed frame of the camera's health. Caller holds mutex_.
  void reject(const std::string& input, const std::string& why, bool camera_frame)
  {
    const double now = steadyNow();
    faults_.reject(input, why, now);
    if (camera_frame)
      health_->onMalformed(now, why);
    ROS_ERROR_THROTTLE(1.0, "robot filter for %s: %s rejected: %s", camera_.c_str(), input.c_str(), why.c_str());
  }

  // Every real frame feeds the health, filtered or not.
  void onReal(const sensor_msgs::ImageConstPtr& image)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      std::string problem = check(*image);
      if (problem.empty())
        problem = image_stamps_.check(image->header.stamp.toSec(), ros::Time::now().toSec());
      if (!problem.empty())
      {
        reject(kImage, problem, true);
        return;
      }
      faults_.accept(kImage);
      const std::size_t invalid =
          image->encoding == "16UC1" ? countInvalid<std::uint16_t>(*image) : countInvalid<float>(*image);
      health_->onFrame(image->header.stamp.toSec(), steadyNow(), invalid, static_cast<std::size_t>(image->width) * image->height,
                       cell_model::contentHash(image->data.data(), image->data.size()));
      last_stamp_ = image->header.stamp;
      frame_id_ = image->header.frame_id;
      last_width_ = image->width;
      last_height_ = image->height;
    }
    catch (const std::exception& e)
    {
      reject(kImage, std::string("cannot be read: ") + e.what(), true);
    }
    catch (...)
    {
      reject(kImage, "cannot be read: unknown exception", true);
    }
  }

  // camera_info is the render's input, not the filter's; it is checked here too so that the
  // camera's health says what is wrong with it at once (the render then makes no image, and
  // "no filtered frame" would only follow after max_age_s).
  void onInfo(const sensor_msgs::CameraInfoConstPtr& info)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      PinholeIntrinsics camera;
      std::string problem = safety_channel::cameraModelOf(*info, camera);
      if (problem.empty())
        problem = cell_model::checkFrame(info->header.frame_id, optical_frame_);
      if (problem.empty() && last_width_ > 0 && (info->width != last_width_ || info->height != last_height_))
        problem = "camera_info is " + std::to_string(info->width) + "x" + std::to_string(info->height) + ", the images " +
                  std::to_string(last_width_) + "x" + std::to_string(last_height_);
      if (problem.empty())
        problem = info_stamps_.check(info->header.stamp.toSec(), ros::Time::now().toSec());
      info_problem_ = problem;
      if (!problem.empty())
        reject(kInfo, problem, false);
      else
        faults_.accept(kInfo);
    }
    catch (const std::exception& e)
    {
      info_problem_ = std::string("cannot be read: ") + e.what();
      reject(kInfo, info_problem_, false);
    }
    catch (...)
    {
      info_problem_ = "cannot be read: unknown exception";
      reject(kInfo, info_problem_, false);
    }
  }

  // The real frame: readable as its encoding says, in the camera's optical frame.
  std::string check(const sensor_msgs::Image& image) const
  {
    std::string problem = cell_model::checkImage(cell_model::imageLayout(image));
    if (problem.empty())
      problem = cell_model::checkFrame(image.header.frame_id, optical_frame_);
    return problem;
  }

  // A virtual image (robot or background) for `real`: 32FC1, the same size and frame.
  static std::string matches(const sensor_msgs::Image& virt, const sensor_msgs::Image& real)
  {
    std::string problem = cell_model::checkImage(cell_model::imageLayout(virt), "32FC1");
    if (problem.empty() && (virt.width != real.width || virt.height != real.height))
      problem = std::to_string(virt.width) + "x" + std::to_string(virt.height) + ", the real one " + std::to_string(real.width) +
                "x" + std::to_string(real.height);
    if (problem.empty())
      problem = cell_model::checkFrame(virt.header.frame_id, real.header.frame_id);
    return problem.empty() ? "" : problem + " (does not match the real image)";
  }

  void onPair(const sensor_msgs::ImageConstPtr& real, const sensor_msgs::ImageConstPtr& robot,
              const sensor_msgs::ImageConstPtr& background)
  {
    try
    {
      if (!check(*real).empty())
        return;  // onReal has rejected it
      std::string robot_problem = matches(*robot, *real), background_problem;
      if (robot_problem.empty())
        background_problem = matches(*background, *real);
      if (!robot_problem.empty() || !background_problem.empty())
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!robot_problem.empty())
          reject(kRobot, "the virtual robot image: " + robot_problem, true);
        else
          reject(kBackground, "the background image: " + background_problem, true);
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
      RenderedFrame rendered;
      rendered.nearest = matOf(*robot, CV_32FC1);
      rendered.background = matOf(*background, CV_32FC1);
      filterFrame(depthViewOf(*real), rendered, config_, depthViewOf(*out));
      {
        std::lock_guard<std::mutex> lock(mutex_);
        faults_.accept(kRobot);
        faults_.accept(kBackground);
        last_filtered_steady_ = steadyNow();
      }
      output_diag_->tick(out->header.stamp);
      filtered_pub_.publish(out);  // the message belongs to the subscribers now: read only
      publishHealth();
      if (sink_)
        sink_(out);
    }
    catch (const std::exception& e)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(kRobot, std::string("frame not filtered: ") + e.what(), true);
    }
    catch (...)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(kRobot, "frame not filtered: unknown exception", true);
    }
  }

  cell_model::HealthReport report()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = steadyNow();
    cell_model::HealthReport r = health_->evaluate(now);
    // The filter's own output must keep coming: a frame that could not be rendered or paired
    // leaves the camera unusable.
    if (last_filtered_steady_ < 0.0 || now - last_filtered_steady_ > health_config_.max_age_s)
    {
      r.reasons.push_back(last_filtered_steady_ < 0.0 ? "no filtered frame yet (no virtual robot image)"
                                                      : "no filtered frame for " + std::to_string(now - last_filtered_steady_) + " s");
      r.ok = false;
    }
    // A camera knocked off its calibration: the static scene does not line up with its rendering.
    if (calibration_->faulted())
    {
      r.reasons.push_back(calibration_->reason());
      r.ok = false;
    }
    // A bad camera_info stands until a good one comes: the frames are projected with it.
    if (!info_problem_.empty())
    {
      r.reasons.push_back("camera_info rejected: " + info_problem_);
      r.ok = false;
    }
    return r;
  }

  void publishHealth()
  {
    const cell_model::HealthReport r = report();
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
    const cell_model::HealthReport r = report();
    std::string summary;
    for (const auto& reason : r.reasons)
      summary += (summary.empty() ? "" : "; ") + reason;
    status.summary(r.ok ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR,
                   r.ok ? "healthy" : summary);
    status.add("configuration hash", config_hash_);
    status.add("frame rate F (Hz)", r.rate_hz);
    status.add("invalid pixels n_B / pixels", r.invalid_fraction);
    status.add("age (s)", r.age_s);
    status.add("repeats", r.repeats);
    std::lock_guard<std::mutex> lock(mutex_);
    status.add("calibration checks", calibration_->checks());
    if (calibration_->hasResult())
    {
      status.add("calibration", describe(calibration_->last()));
      status.add("calibration check time (ms)", last_calibration_ms_);
    }
    cell_model::addInputFaults(status, faults_);
  }

private:
  // The topics, as the input counts name them.
  static constexpr const char* kImage = "depth/image_raw";
  static constexpr const char* kInfo = "depth/camera_info";
  static constexpr const char* kRobot = "robot_depth/nearest";
  static constexpr const char* kBackground = "background_depth/image";
  static constexpr const char* kExact = "background_depth/exact";


  std::string name_, camera_, optical_frame_, config_hash_;
  Sink sink_;
  RobotFilterConfig config_;
  cell_model::HealthConfig health_config_;
  std::unique_ptr<cell_model::SensorHealthMonitor> health_;
  ros::Publisher filtered_pub_, health_pub_;
  message_filters::Subscriber<sensor_msgs::Image> real_sub_, virtual_sub_, background_sub_, exact_sub_;
  message_filters::Subscriber<cell_msgs::RenderInfo> render_info_sub_;
  using Sync = message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::Image>;
  std::unique_ptr<Sync> sync_;
  using CalibrationSync =
      message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::Image, cell_msgs::RenderInfo>;
  std::unique_ptr<CalibrationSync> calibration_sync_;
  ros::Publisher calibration_pub_;
  CalibrationConfig calibration_config_;
  std::unique_ptr<CalibrationMonitor> calibration_;  // guarded by mutex_
  double last_calibration_ms_ = 0.0;                 // guarded by mutex_
  ros::Subscriber info_sub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::unique_ptr<safety_channel::OutputDiagnostic> output_diag_;
  ros::SteadyTimer timer_;
  std::mutex mutex_;  // guards everything below and health_
  double last_filtered_steady_ = -1.0;
  ros::Time last_stamp_;
  std::string frame_id_;
  std::uint32_t last_width_ = 0, last_height_ = 0;
  cell_model::StampCheck image_stamps_, info_stamps_;
  std::string info_problem_;
  cell_model::InputFaults faults_;
  // Last: destroyed first, its thread gone before anything it uses.
  std::unique_ptr<cell_model::LatestJobWorker<CalibrationJob>> calibration_worker_;
};

}  // namespace depth_safety
