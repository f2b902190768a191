// rostest: ScannerZones in the graph on the simulator: its state comes with every pair of scans
// (stamped with the scans' time, at the scan rate), trusted once running; the people the simulator has inside the
// cabin are reported there; both scanners' health is ok; markers are published.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/PersonArray.h>
#include <cell_msgs/ScannerZones.h>
#include <cell_msgs/SensorHealth.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <map>
#include <mutex>

namespace
{

struct Recorder
{
  std::mutex mutex;
  std::vector<cell_msgs::ScannerZonesConstPtr> states;
  std::map<std::uint64_t, cell_msgs::PersonArrayConstPtr> truth;  // by stamp
  std::map<std::string, int> health_ok, health_all;
  int markers = 0;
};

}  // namespace

TEST(ScannerZonesGraph, ReportsThePeopleInsideTrustedAndHealthy)
{
  ros::NodeHandle nh;
  Recorder r;
  auto on_state = [&](const cell_msgs::ScannerZonesConstPtr& m) {
    std::lock_guard<std::mutex> lock(r.mutex);
    r.states.push_back(m);
  };
  auto on_truth = [&](const cell_msgs::PersonArrayConstPtr& m) {
    std::lock_guard<std::mutex> lock(r.mutex);
    r.truth[m->header.stamp.toNSec()] = m;
  };
  auto on_health = [&](const cell_msgs::SensorHealthConstPtr& m) {
    std::lock_guard<std::mutex> lock(r.mutex);
    if (m->header.stamp.toSec() < 1001.0)
      return;  // starting up: no TF, no scan rate yet
    ++r.health_all[m->sensor];
    r.health_ok[m->sensor] += m->ok ? 1 : 0;
  };
  auto on_markers = [&](const visualization_msgs::MarkerArrayConstPtr&) {
    std::lock_guard<std::mutex> lock(r.mutex);
    ++r.markers;
  };
  ros::Subscriber a = nh.subscribe<cell_msgs::ScannerZones>("scanner_zones/state", 200, on_state);
  ros::Subscriber b = nh.subscribe<cell_msgs::PersonArray>("ground_truth/people", 50, on_truth);
  ros::Subscriber c1 = nh.subscribe<cell_msgs::SensorHealth>("scanner_1/health", 50, on_health);
  ros::Subscriber c2 = nh.subscribe<cell_msgs::SensorHealth>("scanner_2/health", 50, on_health);
  ros::Subscriber d = nh.subscribe<visualization_msgs::MarkerArray>("scanner_zones/markers", 5, on_markers);
  // Until 14 s of the scenario: everyone has come in by then (README: scanner_people).
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(100.0);
  while (ros::WallTime::now() < deadline)
  {
    {
      std::lock_guard<std::mutex> lock(r.mutex);
      if (!r.states.empty() && r.states.back()->header.stamp.toSec() > 1014.0)
        break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(r.mutex);
  ASSERT_FALSE(r.states.empty());
  std::size_t trusted = 0, counted = 0, compared = 0, matched = 0;
  double first = 0, last = 0;
  for (const auto& s : r.states)
  {
    const double t = s->header.stamp.toSec();
    if (t < 1001.0)
      continue;  // starting up
    if (counted == 0)
      first = t;
    last = t;
    ++counted;
    trusted += s->ok ? 1 : 0;
    EXPECT_EQ(s->header.frame_id, "cell");
    // The truth at (about) the same time: everyone inside is reported inside within 0.5 m.
    const auto it = r.truth.lower_bound(s->header.stamp.toNSec());
    if (it == r.truth.end() || std::abs(it->second->header.stamp.toSec() - t) > 0.02)
      continue;
    for (const auto& p : it->second->people)
    {
      if (!p.inside_cabin)
        continue;
      ++compared;
      for (const auto& q : s->persons)
        if (q.inside_cabin && std::hypot(q.position.x - p.position.x, q.position.y - p.position.y) < 0.5)
        {
          ++matched;
          break;
        }
    }
  }
  ASSERT_GT(counted, 100u);
  EXPECT_GE((counted - 1) / std::max(last - first, 1e-9), 30.0) << "evaluations per second of data time";
  EXPECT_GE(trusted, counted - 2) << trusted << " of " << counted << " states trusted";
  ASSERT_GT(compared, 50u) << "person-states inside the cabin compared with the truth";
  EXPECT_GE(static_cast<double>(matched) / compared, 0.99) << matched << " of " << compared;
  for (const std::string s : { "scanner_1", "scanner_2" })
    EXPECT_GE(r.health_ok[s], r.health_all[s] - 5) << s;
  EXPECT_GT(r.markers, 0);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "scanner_zones_in_the_graph");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
