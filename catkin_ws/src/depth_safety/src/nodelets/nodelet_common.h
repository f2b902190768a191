// What the depth_safety nodelets share: refusing to start, feeding joint states to a history, and
// the views of an image message's pixels.
// (Their parameters: depth_safety/config.h.)
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <opencv2/core.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "depth_safety/camera_pipeline.h"
#include "depth_safety/config.h"
#include "depth_safety/depth_view.h"
#include "depth_safety/input_checks.h"
#include "depth_safety/joint_history.h"
#include "safety_channel/ros_params.h"

namespace depth_safety
{

/// Now in steady time (s): the ages and watchdogs of the nodelets (the wall clock can step back
/// and make stale data look fresh; data time is the data's).
inline double steadyNow() { return ros::SteadyTime::now().toSec(); }

/// Rejected inputs stay in a nodelet's diagnostics summary this long (steady s).
constexpr double kRecentFaultS = 1.0;

/// Runs f; nothing it throws leaves the callback: logged as "<who>: <what>: <why>", throttled
/// to once a second per call site (each lambda is a type of its own, so each call site has its
/// own throttle).
template <class F>
void guarded(const std::string& who, const char* what, F&& f)
{
  try
  {
    f();
  }
  catch (const std::exception& e)
  {
    ROS_ERROR_THROTTLE(1.0, "%s: %s: %s", who.c_str(), what, e.what());
  }
  catch (...)
  {
    ROS_ERROR_THROTTLE(1.0, "%s: %s: unknown exception", who.c_str(), what);
  }
}

/// Logs why the nodelet `name` cannot start and throws (the manager then refuses to load it).
[[noreturn]] inline void failStartup(const std::string& name, const std::string& why)
{
  ROS_FATAL("%s: %s", name.c_str(), why.c_str());
  throw std::runtime_error(why);
}

/// The start of every depth nodelet: config/depth_safety.yaml whole (depth_safety/config.h), the
/// nodelet's own launch-given keys (`own`), no unknown key; logs the effective configuration and
/// sets `hash` to the file's (the same in each nodelet). Refuses to start naming the key.
inline DepthSafetyConfig readDepthNodeletConfig(const ros::NodeHandle& pnh, const std::string& name, std::string& hash,
                                                const std::function<void(cell_model::ConfigReader&)>& own)
{
  try
  {
    cell_model::ConfigReader r = safety_channel::privateConfig(pnh, name);
    DepthSafetyConfig config = readDepthSafetyConfig(r);
    own(r);
    safety_channel::finishConfig(r);
    hash = r.hash(depthSafetyKeys());
    return config;
  }
  catch (const std::invalid_argument& e)
  {
    failStartup(name, e.what());
  }
}

/// ~camera (required) and ~optical_frame (<camera>_depth_optical_frame unless given).
inline void readCameraKeys(cell_model::ConfigReader& r, std::string& camera, std::string& optical_frame)
{
  r.require("camera", camera);
  optical_frame = camera + "_depth_optical_frame";
  r.getNonEmpty("optical_frame", optical_frame);
}

inline void addSample(JointHistory& history, JointSample sample) { history.add(std::move(sample)); }
inline void addSample(RenderStage& stage, JointSample sample) { stage.addJointState(std::move(sample)); }

/// Adds a joint state to `target` (a JointHistory or a RenderStage); false (with `error` set)
/// when it is malformed.
template <class Target>
bool addJointState(Target& target, const sensor_msgs::JointState& msg, std::string& error)
{
  try
  {
    addSample(target, { msg.header.stamp.toSec(), msg.name, msg.position });
    return true;
  }
  catch (const std::invalid_argument& e)
  {
    error = e.what();
    return false;
  }
}

/// The pixels of a depth image checkImage() accepted (no copy: valid while the message is); a
/// MutableDepthView of a message that is not const.
template <class Image>
auto depthViewOf(Image& m) -> std::enable_if_t<std::is_same<std::remove_const_t<Image>, sensor_msgs::Image>::value,
                                               BasicDepthView<std::conditional_t<std::is_const<Image>::value, const std::uint8_t, std::uint8_t>>>
{
  BasicDepthView<std::conditional_t<std::is_const<Image>::value, const std::uint8_t, std::uint8_t>> view;
  view.encoding = depthEncoding(m.encoding);
  view.data = m.data.data();
  view.step = m.step;
  view.width = static_cast<int>(m.width);
  view.height = static_cast<int>(m.height);
  return view;
}

/// A matrix over an image checkImage() accepted with `cv_type`'s encoding (no copy: valid while
/// the message is; never written).
inline cv::Mat matOf(const sensor_msgs::Image& m, int cv_type)
{
  return cv::Mat(static_cast<int>(m.height), static_cast<int>(m.width), cv_type, const_cast<std::uint8_t*>(m.data.data()), m.step);
}

/// A joint state checked (checkJointState, its stamp against `stamps` and the clock) and added
/// to `target` (a JointHistory or a RenderStage): "" when it went in, else why not.
template <class Target>
std::string acceptJointState(Target& target, StampCheck& stamps, const sensor_msgs::JointState& msg)
{
  std::string error = checkJointState(msg);
  if (error.empty())
    error = stamps.check(msg.header.stamp.toSec(), ros::Time::now().toSec());
  if (error.empty())
    addJointState(target, msg, error);
  return error;
}

}  // namespace depth_safety
