// What the depth_safety nodelets share: refusing to start, and feeding joint states to a history.
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "depth_safety/joint_history.h"

namespace depth_safety
{

/// Logs why the nodelet `name` cannot start and throws (the manager then refuses to load it).
[[noreturn]] inline void failStartup(const std::string& name, const std::string& why)
{
  ROS_FATAL("%s: %s", name.c_str(), why.c_str());
  throw std::runtime_error(why);
}

/// Which links are the robot (the parameters RobotRender and Distance must share): the subtree of
/// ~robot_root_link, and ~tools while mounted on ~tool_mount_link.
struct RobotPartsParams
{
  std::string root_link = "track_carriage";
  std::string mount_link = "tool_mount";
  std::vector<std::string> tools{ "spindle", "fluidjet_lance", "qa_head" };

  void read(const ros::NodeHandle& pnh)
  {
    pnh.param("robot_root_link", root_link, root_link);
    pnh.param("tool_mount_link", mount_link, mount_link);
    pnh.param("tools", tools, tools);
  }
};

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
