// Start-up of the gesture nodelets: the configuration from ~config_file, and refusing to start
// with a message naming the parameter or key.
#pragma once

#include <ros/ros.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "gesture_tracking/config.h"

namespace gesture_tracking
{

/// Logs "<nodelet>: <why>" as fatal and throws: the manager then refuses to load the nodelet.
[[noreturn]] inline void refuseToStart(const std::string& nodelet, const std::string& why)
{
  ROS_FATAL("%s: %s", nodelet.c_str(), why.c_str());
  throw std::runtime_error(why);
}

/// config/gesture_tracking.yaml from the private parameter ~config_file.
inline GestureTrackingConfig loadConfigParam(const ros::NodeHandle& pnh, const std::string& nodelet)
{
  std::string config_file;
  if (!pnh.getParam("config_file", config_file))
    refuseToStart(nodelet, "parameter ~config_file is required");
  std::ifstream in(config_file);
  if (!in)
    refuseToStart(nodelet, "parameter ~config_file: cannot read '" + config_file + "'");
  std::stringstream text;
  text << in.rdbuf();
  try
  {
    return parseGestureTrackingConfig(text.str());
  }
  catch (const std::invalid_argument& e)
  {
    refuseToStart(nodelet, "parameter ~config_file (" + config_file + "): " + e.what());
  }
}

}  // namespace gesture_tracking
