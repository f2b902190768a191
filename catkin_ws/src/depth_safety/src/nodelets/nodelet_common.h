// What the depth_safety nodelets share: refusing to start, and feeding joint states to a history.
// (Their parameters: depth_safety/config.h.)
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "depth_safety/config.h"
#include "depth_safety/joint_history.h"
#include "safety_channel/ros_params.h"

namespace depth_safety
{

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

/// Adds a joint state to `history`; false (with `error` set) when it is malformed.
inline bool addJointState(JointHistory& history, const sensor_msgs::JointState& msg, std::string& error)
{
  try
  {
    history.add({ msg.header.stamp.toSec(), msg.name, msg.position });
    return true;
  }
  catch (const std::invalid_argument& e)
  {
    error = e.what();
    return false;
  }
}

}  // namespace depth_safety
