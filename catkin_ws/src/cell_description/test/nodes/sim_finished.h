// Test helper: waits (wall time) until the simulator says its scenario is over (sim/finished).
#pragma once

#include <ros/ros.h>
#include <std_msgs/Bool.h>

#include <atomic>

namespace cell_test
{

class SimFinished
{
public:
  explicit SimFinished(ros::NodeHandle& nh)
  {
    sub_ = nh.subscribe<std_msgs::Bool>("sim/finished", 5, [this](const std_msgs::BoolConstPtr& m) {
      if (m->data)
        finished_ = true;
    });
  }
  /// True once the scenario is over; false when wall_timeout_s passed first.
  bool wait(double wall_timeout_s) const
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_timeout_s);
    while (!finished_ && ros::WallTime::now() < deadline)
      ros::WallDuration(0.1).sleep();
    return finished_;
  }

private:
  ros::Subscriber sub_;
  std::atomic<bool> finished_{ false };
};

}  // namespace cell_test
