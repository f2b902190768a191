// rostest: a knocked camera (the simulator's camera_drift fault at 3 s, nobody in the cell) is
// flagged as a discontinuity (section 6.3) by the fused distance soon after, and not before.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/FusedDistance.h>
#include <std_msgs/Bool.h>

#include <mutex>

TEST(DistanceDiscontinuity, AKnockedCameraIsFlagged)
{
  ros::NodeHandle nh;
  std::mutex mutex;
  bool finished = false, flagged_before = false;
  double first_flag = -1.0;
  std::string reason;
  std::size_t valid_before = 0;
  const double fault_s = 1003.0;  // the scenario's 3 s on a clock starting at 1000 s
  ros::Subscriber fused = nh.subscribe<cell_msgs::FusedDistance>("depth_safety/distance", 2000, [&](const cell_msgs::FusedDistanceConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    const double t = m->header.stamp.toSec();
    if (t > 1001.0 && t < fault_s)
    {
      flagged_before = flagged_before || m->discontinuity;
      valid_before += m->valid ? 1 : 0;
    }
    if (t >= fault_s && m->discontinuity && first_flag < 0.0)
    {
      first_flag = t;
      reason = m->discontinuity_reason;
    }
  });
  ros::Subscriber done = nh.subscribe<std_msgs::Bool>("sim/finished", 5, [&](const std_msgs::BoolConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    finished = finished || m->data;
  });
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(120.0);
  while (ros::WallTime::now() < deadline)
  {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (finished)
        break;
    }
    ros::WallDuration(0.1).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_TRUE(finished);
  EXPECT_GT(valid_before, 100u);
  EXPECT_FALSE(flagged_before) << "no discontinuity while the calibration holds";
  ASSERT_GE(first_flag, fault_s) << "the knocked camera was not flagged";
  EXPECT_LT(first_flag - fault_s, 0.1) << "flagged at " << first_flag;
  EXPECT_NE(reason.find("kinect_inner_left"), std::string::npos) << reason;
  std::printf("distance_discontinuity: flagged %.3f s after the fault: %s\n", first_flag - fault_s, reason.c_str());
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "distance_discontinuity");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
