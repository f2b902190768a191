// rostest: a knocked camera (the simulator's camera_drift fault at 3 s, nobody in the cell) is
// flagged as a discontinuity (section 6.3) by the fused distance soon after, and not before; and
// the calibration check (issue 18 item 6) finds it moved by the drift applied (5 cm, 2 degrees),
// faulting its health with that figure, while the other camera and the time before pass.
#include <cell_msgs/CalibrationCheck.h>
#include <cell_msgs/SensorHealth.h>
#include <map>
#include <vector>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/FusedDistance.h>

#include <mutex>

#include "sim_finished.h"

TEST(DistanceDiscontinuity, AKnockedCameraIsFlagged)
{
  ros::NodeHandle nh;
  std::mutex mutex;
  bool flagged_before = false;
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
  // The calibration checks of both cameras.
  struct Checks
  {
    std::size_t before = 0, before_failed = 0, after = 0;
    double before_max_mm = 0.0, before_max_deg = 0.0, first_fault = -1.0, fault_mm = 0.0, fault_deg = 0.0;
    bool ever_faulted = false;
  };
  std::map<std::string, Checks> checks;
  std::string health_reason;
  std::vector<ros::Subscriber> calibration_subs;
  for (const std::string camera : { "kinect_inner_left", "kinect_inner_right" })
  {
    calibration_subs.push_back(nh.subscribe<cell_msgs::CalibrationCheck>(camera + "/calibration", 100,
                                                                         [&, camera](const cell_msgs::CalibrationCheckConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      Checks& c = checks[camera];
      const double t = m->header.stamp.toSec();
      if (t < fault_s && m->decided)
      {
        ++c.before;
        c.before_failed += m->ok ? 0 : 1;
        c.before_max_mm = std::max(c.before_max_mm, m->translation_mm);
        c.before_max_deg = std::max(c.before_max_deg, m->rotation_deg);
      }
      if (t >= fault_s)
        ++c.after;
      c.ever_faulted = c.ever_faulted || m->faulted;
      if (t >= fault_s && m->faulted && c.first_fault < 0.0)
      {
        c.first_fault = t;
        c.fault_mm = m->translation_mm;
        c.fault_deg = m->rotation_deg;
      }
    }));
  }
  ros::Subscriber health = nh.subscribe<cell_msgs::SensorHealth>("kinect_inner_left/health", 100, [&](const cell_msgs::SensorHealthConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& r : m->reasons)
      if (health_reason.empty() && r.find("calibration check") != std::string::npos)
        health_reason = r;
  });
  cell_test::SimFinished sim_finished(nh);
  const bool finished = sim_finished.wait(120.0);
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_TRUE(finished);
  EXPECT_GT(valid_before, 100u);
  EXPECT_FALSE(flagged_before) << "no discontinuity while the calibration holds";
  ASSERT_GE(first_flag, fault_s) << "the knocked camera was not flagged";
  EXPECT_LT(first_flag - fault_s, 0.1) << "flagged at " << first_flag;
  EXPECT_NE(reason.find("kinect_inner_left"), std::string::npos) << reason;
  std::printf("distance_discontinuity: flagged %.3f s after the fault: %s\n", first_flag - fault_s, reason.c_str());

  const Checks& left = checks["kinect_inner_left"];
  const Checks& right = checks["kinect_inner_right"];
  for (const auto& [camera, c] : checks)
    std::printf("calibration %s: %zu checks before the fault (%zu failed, pose error up to %.1f mm, %.3f deg), %zu after; "
                "faulted %.3f s after it with %.1f mm, %.2f deg\n",
                camera.c_str(), c.before, c.before_failed, c.before_max_mm, c.before_max_deg, c.after,
                c.first_fault < 0 ? -1.0 : c.first_fault - fault_s, c.fault_mm, c.fault_deg);
  EXPECT_GT(left.before, 3u);
  EXPECT_EQ(left.before_failed, 0u);
  EXPECT_LT(left.before_max_mm, 5.0);
  EXPECT_GT(right.before + right.after, 8u);
  EXPECT_FALSE(right.ever_faulted) << "the untouched camera passes";
  ASSERT_GE(left.first_fault, fault_s) << "the calibration check did not find the knocked camera";
  // Two checks 0.5 s apart confirm it; the first may come up to a period after the fault.
  EXPECT_LT(left.first_fault - fault_s, 1.1);
  EXPECT_NEAR(left.fault_mm, 50.0, 6.0) << "the drift applied is 5 cm";
  EXPECT_NEAR(left.fault_deg, 2.005, 0.2) << "the drift applied is 0.035 rad";
  EXPECT_NE(health_reason.find("calibration check"), std::string::npos) << "the health names it: " << health_reason;
  std::printf("kinect_inner_left health: %s\n", health_reason.c_str());
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "distance_discontinuity");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
