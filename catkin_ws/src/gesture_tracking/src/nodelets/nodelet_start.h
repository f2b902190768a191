// Start-up of the gesture nodelets: the configuration from ~config_file, or refusing to start
// (safety_channel::failStartup) with a message naming the parameter or key.
#pragma once

#include <ros/ros.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "gesture_tracking/config.h"
#include "safety_channel/ros_node.h"

namespace gesture_tracking
{

using safety_channel::failStartup;

/// config/gesture_tracking.yaml from the private parameter ~config_file.
inline GestureTrackingConfig loadConfigParam(const ros::NodeHandle& pnh, const std::string& nodelet)
{
  std::string config_file;
  if (!pnh.getParam("config_file", config_file))
    failStartup(nodelet, "parameter ~config_file is required");
  std::ifstream in(config_file);
  if (!in)
    failStartup(nodelet, "parameter ~config_file: cannot read '" + config_file + "'");
  std::stringstream text;
  text << in.rdbuf();
  try
  {
    return parseGestureTrackingConfig(text.str());
  }
  catch (const std::invalid_argument& e)
  {
    failStartup(nodelet, "parameter ~config_file (" + config_file + "): " + e.what());
  }
}

}  // namespace gesture_tracking
