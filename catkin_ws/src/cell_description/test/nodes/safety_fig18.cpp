// rostest: paper fig. 18 with the safety manager in the loop. The operator reaches towards the
// tool and leaves: the safety states go FULL_SPEED -> REDUCED_SPEED -> PROTECTIVE_STOP and back
// up to FULL_SPEED, never to an emergency stop; the simulated robot obeys: it runs at its 50 mm/s,
// reaches a standstill in the Safe Tool Zone, and runs at 50 mm/s again after the person left.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/RobotStatus.h>
#include <cell_msgs/SafetyState.h>

#include <iostream>
#include <mutex>
#include <string>
#include <vector>

TEST(SafetyFig18, SlowStopAndResumeAndTheRobotObeys)
{
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<std::pair<double, std::string>> states;  // decision time, state (on change)
  std::vector<cell_msgs::RobotStatusConstPtr> robot;
  double max_speed_in_stz = 0.0, last_speed = -1.0, last_stamp = 0.0;
  bool robot_stz = false;
  auto on_state = [&](const cell_msgs::SafetyStateConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (states.empty() || states.back().second != m->state)
      states.emplace_back(m->header.stamp.toSec(), m->state);
  };
  auto on_status = [&](const cell_msgs::RobotStatusConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    robot.push_back(m);
    last_speed = m->tcp_speed_mm_s;
    last_stamp = m->header.stamp.toSec();
    if (m->state == cell_msgs::RobotStatus::STATE_PROTECTIVE_STOP)
    {
      robot_stz = true;
      max_speed_in_stz = std::max(max_speed_in_stz, m->tcp_speed_mm_s);
    }
  };
  ros::Subscriber a = nh.subscribe<cell_msgs::SafetyState>("safety/state", 200, on_state);
  ros::Subscriber b = nh.subscribe<cell_msgs::RobotStatus>("robot/status", 400, on_status);
  // The scenario: the reach from 3.5 s, the person leaves from 9 s; by 15 s the robot is back at speed.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(120.0);
  while (ros::WallTime::now() < deadline)
  {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (last_stamp > 1015.0)
        break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GT(last_stamp, 1015.0) << "the scenario did not run";
  std::string sequence;
  for (const auto& s : states)
    sequence += s.second + " ";
  // In order: full speed, reduced, the stop, and full speed again.
  std::size_t at = 0;
  for (const std::string want : { "FULL_SPEED", "REDUCED_SPEED", "PROTECTIVE_STOP", "FULL_SPEED" })
  {
    const std::size_t found = sequence.find(want, at);
    ASSERT_NE(found, std::string::npos) << "no " << want << " after position " << at << " in: " << sequence;
    at = found + want.size();
  }
  EXPECT_EQ(sequence.find("EMERGENCY_STOP"), std::string::npos) << sequence;
  EXPECT_TRUE(robot_stz) << "the robot never entered the Safe Tool Zone";
  EXPECT_NEAR(last_speed, 50.0, 1.0) << "back at the programmed 50 mm/s";

  // The simulated TCP speed obeyed each state, once the controller's reaction is over (table 1:
  // 50 -> 20 mm/s in 0.537 s, 20 -> 0 in 0.339 s; 0.6 and 0.4 s allowed).
  std::size_t reduced_checked = 0, stopped_checked = 0;
  double max_speed = 0.0;
  for (std::size_t i = 0; i < states.size(); ++i)
  {
    const double from = states[i].first;
    const double to = i + 1 < states.size() ? states[i + 1].first : last_stamp;
    for (const auto& m : robot)
    {
      const double t = m->header.stamp.toSec();
      max_speed = std::max(max_speed, m->tcp_speed_mm_s);
      if (states[i].second == "REDUCED_SPEED" && t >= from + 0.6 && t < to)
      {
        ++reduced_checked;
        EXPECT_LE(m->tcp_speed_mm_s, 20.0 + 0.5) << "v_slow at " << t;
      }
      if (states[i].second == "PROTECTIVE_STOP" && i > 0 && t >= from + 0.4 && t < to)
      {
        ++stopped_checked;
        EXPECT_EQ(m->tcp_speed_mm_s, 0.0) << "Safe Tool Zone at " << t;
        EXPECT_TRUE(m->motors_on) << "Safe Tool Zone keeps the power on, at " << t;
      }
    }
  }
  EXPECT_LE(max_speed, 50.0 + 0.5) << "never above the programmed speed";

  // The paper's table 1, measured from the run: from the safety manager's decision to the new
  // speed (so the command's delivery counts too): 50 -> 20 mm/s in 0.537 s, 20 -> 0 (Safe Tool
  // Zone) in 0.339 s.
  double reduced_at = -1.0, stop_at = -1.0;
  for (std::size_t i = 1; i + 1 < states.size(); ++i)
  {
    if (reduced_at < 0.0 && states[i - 1].second == "FULL_SPEED" && states[i].second == "REDUCED_SPEED" &&
        states[i + 1].first - states[i].first > 1.0)
      reduced_at = states[i].first;
    if (reduced_at > 0.0 && stop_at < 0.0 && states[i].second == "PROTECTIVE_STOP" && states[i].first > reduced_at)
      stop_at = states[i].first;
  }
  ASSERT_GT(reduced_at, 0.0) << "no reduced speed lasting 1 s: " << sequence;
  ASSERT_GT(stop_at, 0.0) << "no stop after the reduced speed: " << sequence;
  double speed_at_stop = -1.0;
  for (const auto& m : robot)
    if (m->header.stamp.toSec() <= stop_at)
      speed_at_stop = m->tcp_speed_mm_s;
  ASSERT_LE(speed_at_stop, 20.5) << "the robot was not at v_slow when the stop came";
  double at_20 = -1.0, at_0 = -1.0;
  for (const auto& m : robot)
  {
    const double t = m->header.stamp.toSec();
    if (at_20 < 0.0 && t >= reduced_at && m->tcp_speed_mm_s <= 20.0 + 1e-6)
      at_20 = t;
    if (at_0 < 0.0 && t >= stop_at && m->tcp_speed_mm_s == 0.0)
      at_0 = t;
  }
  ASSERT_GT(at_20, 0.0);
  ASSERT_GT(at_0, 0.0);
  std::cout << "DELAY 50->20 mm/s: " << at_20 - reduced_at << " s (paper 0.537 s); STZ 20->0 mm/s: " << at_0 - stop_at
            << " s (paper 0.339 s)" << std::endl;
  RecordProperty("reduce_50_20_s", std::to_string(at_20 - reduced_at));
  RecordProperty("stz_20_0_s", std::to_string(at_0 - stop_at));
  EXPECT_NEAR(at_20 - reduced_at, 0.537, 0.05);
  EXPECT_NEAR(at_0 - stop_at, 0.339, 0.05);
  EXPECT_GT(reduced_checked, 20u) << "the reduced speed lasted too short to be checked: " << sequence;
  EXPECT_GT(stopped_checked, 100u) << "the stop lasted too short to be checked: " << sequence;
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "safety_fig18");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
