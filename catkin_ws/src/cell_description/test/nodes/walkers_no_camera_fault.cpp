// rostest (issue 18 item 6): people of the 5th-95th percentile walk in at 1.6 m/s through each
// door while the robot works (config/scenarios/walkers_all_doors.yaml, the whole stack with the
// safety manager). Their bodies hide the robot from the inner cameras as they cross their views:
// the occlusion rule is at work (its jumps are counted), and yet no camera fault comes of it: no
// discontinuity flag, no camera unhealthy, no failed calibration check, no camera-side fault in the
// safety manager and no emergency stop. The calibration check runs all the while and decides.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/CalibrationCheck.h>
#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/PersonArray.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/SensorHealth.h>
#include <diagnostic_msgs/DiagnosticArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>

#include "sim_finished.h"
#include <string>
#include <vector>

TEST(Walkers, FastWalkersCrossingTheCamerasViewsRaiseNoCameraFault)
{
  ros::NodeHandle nh;
  std::mutex mutex;
  const std::vector<std::string> cameras{ "kinect_inner_left", "kinect_inner_right" };
  std::size_t fused = 0, discontinuities = 0, invalid = 0, estops = 0, camera_fault_states = 0, inside_samples = 0;
  double min_fused = std::numeric_limits<double>::infinity();
  std::string first_discontinuity, first_invalid, first_camera_fault;
  std::map<std::string, std::size_t> unhealthy, checks, decided, failed;
  std::map<std::string, std::string> first_unhealthy, first_failed;
  std::map<std::string, double> max_mm, max_deg, max_check_ms;
  std::map<std::string, unsigned long> occlusion_jumps;
  std::map<std::string, std::size_t> hidden;  // samples whose closest robot point is hidden behind an obstacle 0.5 m or more in front of it
  std::map<std::string, double> max_hidden_m;
  std::map<std::string, std::size_t> states;
    const double settle_s = 1001.0;  // the clock starts at 1000 s; the first second is the start-up
  // The scenario ends at 1015 s (walkers_all_doors.yaml, duration_s 15): the simulator then stops
  // publishing and every input goes stale, as it should; that end is not the walkers' doing.
  const double end_s = 1014.95;
  const auto inRun = [&](const ros::Time& stamp) { return stamp.toSec() >= settle_s && stamp.toSec() < end_s; };

  ros::Subscriber fused_sub = nh.subscribe<cell_msgs::FusedDistance>("depth_safety/distance", 5000, [&](const cell_msgs::FusedDistanceConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!inRun(m->header.stamp))
      return;
    ++fused;
    if (m->discontinuity && discontinuities++ == 0)
      first_discontinuity = m->discontinuity_reason;
    if (!m->valid && invalid++ == 0)
      for (const auto& r : m->reasons)
        first_invalid += r + "; ";
    if (m->valid)
      min_fused = std::min(min_fused, m->distance_m);
  });
  std::vector<ros::Subscriber> subs;
  for (const std::string& camera : cameras)
  {
    subs.push_back(nh.subscribe<cell_msgs::SensorHealth>(camera + "/health", 1000, [&, camera](const cell_msgs::SensorHealthConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!inRun(m->header.stamp) || m->ok)
        return;
      if (unhealthy[camera]++ == 0)
        for (const auto& r : m->reasons)
          first_unhealthy[camera] += r + "; ";
    }));
    subs.push_back(nh.subscribe<cell_msgs::CameraDistance>(camera + "/distance", 5000, [&, camera](const cell_msgs::CameraDistanceConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!m->valid || !m->occluded)
        return;
      const double dx = m->occluded_point_camera.x - m->obstacle_point_camera.x, dy = m->occluded_point_camera.y - m->obstacle_point_camera.y,
                   dz = m->occluded_point_camera.z - m->obstacle_point_camera.z;
      const double behind = std::sqrt(dx * dx + dy * dy + dz * dz);
      max_hidden_m[camera] = std::max(max_hidden_m[camera], behind);
      hidden[camera] += behind >= 0.5 ? 1 : 0;
    }));
    subs.push_back(nh.subscribe<cell_msgs::CalibrationCheck>(camera + "/calibration", 100, [&, camera](const cell_msgs::CalibrationCheckConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      ++checks[camera];
      max_check_ms[camera] = std::max(max_check_ms[camera], m->duration_ms);
      if (!m->decided)
        return;
      ++decided[camera];
      max_mm[camera] = std::max(max_mm[camera], m->translation_mm);
      max_deg[camera] = std::max(max_deg[camera], m->rotation_deg);
      if ((!m->ok || m->faulted) && failed[camera]++ == 0)
        first_failed[camera] = m->reason;
    }));
  }
  ros::Subscriber state_sub = nh.subscribe<cell_msgs::SafetyState>("safety/state", 5000, [&](const cell_msgs::SafetyStateConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!inRun(m->header.stamp))
      return;
    ++states[m->state];
    estops += m->state == "EMERGENCY_STOP" ? 1 : 0;
    for (const auto& r : m->reasons)
      if (r.find("camera") != std::string::npos && r.find("fault") != std::string::npos && camera_fault_states++ == 0)
        first_camera_fault = r;
  });
  ros::Subscriber people_sub = nh.subscribe<cell_msgs::PersonArray>("ground_truth/people", 100, [&](const cell_msgs::PersonArrayConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& p : m->people)
      inside_samples += p.inside_cabin ? 1 : 0;
  });
  ros::Subscriber diag_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 1000, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& status : m->status)
      for (const auto& kv : status.values)
        for (const std::string& camera : cameras)
          if (kv.key == camera + ": jumps explained by occlusion")
            occlusion_jumps[camera] = std::max(occlusion_jumps[camera], std::stoul(kv.value));
  });
  cell_test::SimFinished sim_finished(nh);
  const bool finished = sim_finished.wait(240.0);
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_TRUE(finished);
  std::string state_counts;
  for (const auto& [s, n] : states)
    state_counts += s + " " + std::to_string(n) + " ";
  std::printf("walkers: %zu fused distances (min valid %.3f m), %zu discontinuity, %zu invalid; states: %s; %zu people samples inside\n",
              fused, min_fused, discontinuities, invalid, state_counts.c_str(), inside_samples);
  for (const std::string& camera : cameras)
    std::printf("walkers %s: robot hidden behind a person in %zu distances (up to %.2f m behind), occlusion jumps %lu, unhealthy %zu, calibration checks %zu (decided %zu, failed %zu, pose error up "
                "to %.1f mm, %.3f deg, check up to %.1f ms)\n",
                camera.c_str(), hidden[camera], max_hidden_m[camera], occlusion_jumps[camera], unhealthy[camera], checks[camera], decided[camera], failed[camera],
                max_mm[camera], max_deg[camera], max_check_ms[camera]);
  // The scenario did what it is for: people inside, the robot hidden from the cameras.
  EXPECT_GT(fused, 500u);
  EXPECT_GT(inside_samples, 50u);
  for (const std::string& camera : cameras)
    EXPECT_GT(hidden[camera], 30u) << camera << ": nobody crossed its view of the robot: the scenario tests nothing there";
  // And no camera fault came of it.
  EXPECT_EQ(discontinuities, 0u) << first_discontinuity;
  EXPECT_EQ(invalid, 0u) << first_invalid;
  EXPECT_EQ(camera_fault_states, 0u) << first_camera_fault;
  EXPECT_EQ(estops, 0u);
  for (const std::string& camera : cameras)
  {
    EXPECT_EQ(unhealthy[camera], 0u) << camera << ": " << first_unhealthy[camera];
    EXPECT_GE(decided[camera], 20u) << camera << ": the calibration check decided all the while";
    EXPECT_EQ(failed[camera], 0u) << camera << ": " << first_failed[camera];
  }
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "walkers_no_camera_fault");
  ros::AsyncSpinner spinner(3);
  spinner.start();
  return RUN_ALL_TESTS();
}
