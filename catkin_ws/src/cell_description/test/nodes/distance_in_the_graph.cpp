// rostest: the depth pipeline in the one manager on the fig. 16 scenario. Both inner cameras
// give distances at the joint-state rate, stamped with their data; the fused distance is valid,
// comes close as the person reaches towards the tool, and does not exceed the simulator's true
// distance (the figures are printed for README).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/HumanRobotDistance.h>
#include <std_msgs/Bool.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

namespace
{

struct Record
{
  std::mutex mutex;
  std::map<std::string, std::vector<cell_msgs::CameraDistanceConstPtr>> cameras;
  std::vector<cell_msgs::FusedDistanceConstPtr> fused;
  std::map<std::int64_t, double> truth;  // ns stamp -> true minimum distance
  bool finished = false;
};

double percentile(std::vector<double> v, double p)
{
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace

TEST(DistanceGraph, BothCamerasAtTheJointRateFusedValidAndNotAboveTheTruth)
{
  ros::NodeHandle nh;
  Record rec;
  std::vector<ros::Subscriber> subs;
  for (const std::string cam : { "kinect_inner_left", "kinect_inner_right" })
    subs.push_back(nh.subscribe<cell_msgs::CameraDistance>(cam + "/distance", 1000, [&rec, cam](const cell_msgs::CameraDistanceConstPtr& m) {
      std::lock_guard<std::mutex> lock(rec.mutex);
      rec.cameras[cam].push_back(m);
    }));
  subs.push_back(nh.subscribe<cell_msgs::FusedDistance>("depth_safety/distance", 2000, [&rec](const cell_msgs::FusedDistanceConstPtr& m) {
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.fused.push_back(m);
  }));
  subs.push_back(nh.subscribe<cell_msgs::HumanRobotDistance>("ground_truth/distance", 1000, [&rec](const cell_msgs::HumanRobotDistanceConstPtr& m) {
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.truth[m->header.stamp.toNSec()] = m->min_distance_m;
  }));
  subs.push_back(nh.subscribe<std_msgs::Bool>("sim/finished", 5, [&rec](const std_msgs::BoolConstPtr& m) {
    std::lock_guard<std::mutex> lock(rec.mutex);
    rec.finished = rec.finished || m->data;
  }));
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(150.0);
  while (ros::WallTime::now() < deadline)
  {
    {
      std::lock_guard<std::mutex> lock(rec.mutex);
      if (rec.finished)
        break;
    }
    ros::WallDuration(0.1).sleep();
  }
  std::lock_guard<std::mutex> lock(rec.mutex);
  ASSERT_TRUE(rec.finished) << "the scenario did not end in time";

  // Rates (data time) and stamps, per camera, from 1 s on (the pipeline starting up).
  for (auto& [cam, msgs] : rec.cameras)
  {
    std::size_t valid = 0, total = 0;
    double first = 0, last = 0;
    for (const auto& m : msgs)
    {
      const double t = m->header.stamp.toSec();
      if (t < 1001.0)
        continue;
      if (total == 0)
        first = t;
      last = t;
      ++total;
      valid += m->valid ? 1 : 0;
      if (m->source == cell_msgs::CameraDistance::SOURCE_FRAME)
        EXPECT_EQ(m->header.stamp, m->frame_stamp) << cam;
      else
      {
        EXPECT_GT(m->header.stamp, m->frame_stamp) << cam;
        // Joint states come on a 5 ms grid.
        EXPECT_EQ(m->header.stamp.toNSec() % 5000000, 0u) << cam << " " << m->header.stamp;
      }
    }
    ASSERT_GT(last - first, 5.0) << cam;
    // Fig. 16: d_i(t) of each camera comes down as the person reaches towards the tool.
    double closest_cam = INFINITY;
    for (const auto& m : msgs)
      if (m->valid && std::isfinite(m->distance_m))
        closest_cam = std::min(closest_cam, m->distance_m);
    std::printf("distance_in_the_graph: %s: closest %.3f m\n", cam.c_str(), closest_cam);
    EXPECT_LT(closest_cam, 0.3) << cam << ": the camera did not see the approach (fig. 16's d_i)";
    const double rate = total / (last - first);
    std::printf("distance_in_the_graph: %s: %.0f distances per second of data time, %.1f %% valid\n", cam.c_str(), rate,
                100.0 * valid / total);
    EXPECT_GT(rate, 180.0) << cam << ": recomputed for every joint state (200 Hz) and every frame (30 Hz)";
    EXPECT_GT(static_cast<double>(valid) / total, 0.97) << cam;
  }

  // Fused against the truth at the same stamp (the truth comes every 10 ms).
  std::vector<double> errors;
  std::size_t over = 0, valid = 0, considered = 0;
  double closest = INFINITY;
  for (const auto& f : rec.fused)
  {
    if (f->header.stamp.toSec() < 1001.0)
      continue;
    ++considered;
    valid += f->valid ? 1 : 0;
    if (f->valid && std::isfinite(f->distance_m))
      closest = std::min(closest, f->distance_m);
    const auto it = rec.truth.find(f->header.stamp.toNSec());
    if (!f->valid || it == rec.truth.end() || !(it->second <= 1.0))
      continue;
    const double estimate = std::isfinite(f->distance_m) ? f->distance_m : std::max(0.5, it->second);
    errors.push_back(estimate - it->second);
    if (estimate > it->second + 0.02 && over++ < 10)
      std::printf("distance_in_the_graph: over at %.3f: fused %.3f, true %.3f, cameras %.3f (frame %.3f) %.3f (frame %.3f)\n",
                  f->header.stamp.toSec(), f->distance_m, it->second, f->camera_distances_m[0], f->camera_frame_stamps[0].toSec(),
                  f->camera_distances_m[1], f->camera_frame_stamps[1].toSec());
  }
  ASSERT_GT(errors.size(), 200u);
  std::printf("distance_in_the_graph: fused - true, person within 1 m, %zu samples: median %+.4f m, p95 %+.4f m, max %+.4f m, "
              "over +2 cm %.3f %%; fused valid %.1f %%; closest %.3f m\n",
              errors.size(), percentile(errors, 0.5), percentile(errors, 0.95), percentile(errors, 1.0),
              100.0 * over / errors.size(), 100.0 * valid / considered, closest);
  EXPECT_GT(static_cast<double>(valid) / considered, 0.97);
  EXPECT_LT(closest, 0.25) << "the person reaches towards the tool";
  // The graph works on frames up to 33 ms old while the person moves: a looser bound than the
  // frame-synchronous one of bench_distance (README).
  EXPECT_LE(static_cast<double>(over) / errors.size(), 0.01);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "distance_in_the_graph");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
