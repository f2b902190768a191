// What the depth_safety nodelets share: their configuration, feeding joint states to a history,
// and the views of an image message's pixels (steady time, guarded callbacks and refusing to
// start: safety_channel/ros_node.h, as every node of the cell).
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
#include "cell_model/input_checks.h"
#include "depth_safety/joint_history.h"
#include "safety_channel/ros_node.h"
#include "safety_channel/ros_params.h"

namespace depth_safety
{

using safety_channel::failStartup;
using safety_channel::guarded;
using safety_channel::kRecentFaultS;
using safety_channel::steadyNow;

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
std::string acceptJointState(Target& target, cell_model::StampCheck& stamps, const sensor_msgs::JointState& msg)
{
  std::string error = cell_model::checkJointState(msg);
  if (error.empty())
    error = stamps.check(msg.header.stamp.toSec(), ros::Time::now().toSec());
  if (error.empty())
    addJointState(target, msg, error);
  return error;
}

}  // namespace depth_safety
