// What every node and nodelet of the cell shares at its ROS boundary: steady time for ages and
// watchdogs, how long a rejected input stays in the diagnostics, callbacks that no exception
// leaves, and refusing to start with a message naming why.
#pragma once

#include <ros/ros.h>

#include <stdexcept>
#include <string>

namespace safety_channel
{

/// Now in steady time (s): the ages and watchdogs of the nodes (the wall clock can step back and
/// make stale data look fresh; data time is the data's).
inline double steadyNow() { return ros::SteadyTime::now().toSec(); }

/// Rejected inputs stay in a node's diagnostics summary this long (steady s).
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

/// Logs why the node or nodelet `name` cannot start and throws (a nodelet manager then refuses
/// to load it; a node's main() ends with an error).
[[noreturn]] inline void failStartup(const std::string& name, const std::string& why)
{
  ROS_FATAL("%s: %s", name.c_str(), why.c_str());
  throw std::runtime_error(why);
}

}  // namespace safety_channel
