// rostest: paper fig. 19 with the safety manager in the loop. The cameras are silent: the robot
// works at its 100 mm/s under the collaborative cap while the scanners see an empty cell; the
// person entering triggers the emergency stop (Safe Stand Still: brakes on, motors off), latched:
// the robot stays still to the end. A reset, sent as a signed request on the black channel
// (cell_test::SafetyRequestClient, safety/request_telegram) while the person is inside (the
// ground truth says so), is refused for that reason: the manager's answer names the person in
// the cabin (safety_logic.cpp requestReset: "the scanners see a person in the cabin"), not the
// cameras' fault, which comes later in its order. The person stays inside to the scenario's end,
// so no reset with the cell clear can be tried here.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/PersonArray.h>
#include <cell_msgs/RobotStatus.h>
#include <cell_msgs/SafetyState.h>

#include <iostream>
#include <mutex>
#include <vector>
#include <string>

#include "safety_request_client.h"

TEST(SafetyFig19, CamerasFailedThePersonEntersEmergencyStopLatched)
{
  ros::NodeHandle nh;
  cell_test::SafetyRequestClient requests(nh);
  std::mutex mutex;
  std::string sequence;
  double cap_speed = 0.0, sst_at = -1.0, moved_after_sst = 0.0, last_stamp = 0.0;
  double sst_decided = -1.0, standstill_at = -1.0;  // table 2: the SST decision to speed 0
  bool brakes = false, person_inside = false;
  std::string last_state;
  auto on_state = [&](const cell_msgs::SafetyStateConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m->state != last_state)
      sequence += m->state + " ";
    if (m->state == "EMERGENCY_STOP" && sst_decided < 0.0)
      sst_decided = m->header.stamp.toSec();
    last_state = m->state;
  };
  auto on_status = [&](const cell_msgs::RobotStatusConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    last_stamp = m->header.stamp.toSec();
    if (last_state == "COLLABORATIVE_CAP")
      cap_speed = std::max(cap_speed, m->tcp_speed_mm_s);
    if (m->state == cell_msgs::RobotStatus::STATE_EMERGENCY_STOP)
    {
      if (sst_at < 0.0)
        sst_at = last_stamp;
      brakes = m->brakes_engaged && !m->motors_on;
    }
    if (sst_decided > 0.0 && standstill_at < 0.0 && last_stamp >= sst_decided && m->tcp_speed_mm_s == 0.0)
      standstill_at = last_stamp;
    if (sst_at > 0.0 && last_stamp > sst_at + 0.2)  // once the stop has taken hold
      moved_after_sst = std::max(moved_after_sst, m->tcp_speed_mm_s);
  };
  auto on_people = [&](const cell_msgs::PersonArrayConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    bool inside = false;
    for (const auto& p : m->people)
      inside = inside || p.inside_cabin;
    person_inside = inside;
  };
  ros::Subscriber a = nh.subscribe<cell_msgs::SafetyState>("safety/state", 200, on_state);
  ros::Subscriber b = nh.subscribe<cell_msgs::RobotStatus>("robot/status", 400, on_status);
  ros::Subscriber c = nh.subscribe<cell_msgs::PersonArray>("ground_truth/people", 10, on_people);
  // The person enters through the left sliding door at about 3.3 s and stays; run to 8 s.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(120.0);
  // A reset refused because the scanners are not trusted just then (a scan late on a loaded
  // machine is a scanner fault, held for fault_clear_s) is a refusal too, but not the one this
  // test is about: it is asked again after that hold, up to 3 times in all.
  bool reset_tried = false, inside_at_reset = false;
  int attempts = 0;
  ros::WallTime last_try;  // fault_clear_s is steady time
  std::vector<std::string> answers;
  std::string answer, state_after_reset;
  while (ros::WallTime::now() < deadline)
  {
    bool try_reset = false;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (last_stamp > 1008.0)
        break;
      const bool again = reset_tried && attempts < 3 && answer.find("the scanners are not trusted") != std::string::npos &&
                         (ros::WallTime::now() - last_try).toSec() > 1.5;
      try_reset = (!reset_tried && sst_at > 0.0 && last_stamp > sst_at + 1.0) || again;
      if (try_reset)
      {
        inside_at_reset = person_inside;
        last_try = ros::WallTime::now();
      }
    }
    if (try_reset)
    {
      reset_tried = true;
      ++attempts;
      answer = requests.reset(5.0);  // blocks until the manager's answer (its event) or 5 s
      answers.push_back(answer);
      std::lock_guard<std::mutex> lock(mutex);
      inside_at_reset = inside_at_reset && person_inside;  // inside before and after the request
      state_after_reset = last_state;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GT(last_stamp, 1008.0) << "the scenario did not run";
  EXPECT_NE(sequence.find("COLLABORATIVE_CAP"), std::string::npos) << sequence;
  EXPECT_NEAR(cap_speed, 100.0, 2.0) << "the robot worked at its 100 mm/s while the cell was empty";
  EXPECT_NE(sequence.find("COLLABORATIVE_CAP EMERGENCY_STOP"), std::string::npos) << sequence;
  EXPECT_GT(sst_at, 1002.0) << "not before the person came";
  EXPECT_TRUE(brakes) << "Safe Stand Still: brakes on, motors off";
  EXPECT_LT(moved_after_sst, 1e-6) << "nothing moves until a reset";
  // The reset with the person inside: refused, and for that reason.
  ASSERT_TRUE(reset_tried) << "no emergency stop to reset: " << sequence;
  EXPECT_TRUE(inside_at_reset) << "the person was not inside the cabin when the reset was asked for";
  ASSERT_FALSE(answer.empty()) << "no answer from the safety manager to the reset request (safety/events)";
  const std::string tag = "request " + std::to_string(attempts) + " from " + ros::this_node::getName();
  EXPECT_EQ(answer.compare(0, tag.size(), tag), 0) << answer;
  for (const std::string& a : answers)
  {
    EXPECT_NE(a.find(": reset refused: "), std::string::npos) << "a reset with the person inside: " << a;
    EXPECT_EQ(a.find("accepted"), std::string::npos) << a;
  }
  EXPECT_NE(answer.find("the scanners see a person in the cabin"), std::string::npos)
      << "the refusal must name the person in the cabin (the cell not clear): " << answer;
  EXPECT_EQ(state_after_reset, "EMERGENCY_STOP") << "after the refused reset";
  EXPECT_EQ(last_state, "EMERGENCY_STOP");
  RecordProperty("reset_answer", answer);
  RecordProperty("reset_attempts", attempts);
  std::cout << "RESET " << answer << std::endl;
  // The paper's table 2: Safe Stand Still from 100 mm/s, the signal to speed 0 in 0.081 s
  // (measured from the safety manager's decision, so the command's delivery counts too).
  ASSERT_GT(standstill_at, 0.0);
  const double delay = standstill_at - sst_decided;
  std::cout << "DELAY SST 100->0 mm/s: " << delay << " s (paper 0.081 s)" << std::endl;
  RecordProperty("sst_100_0_s", std::to_string(delay));
  EXPECT_NEAR(delay, 0.081, 0.03);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "safety_fig19");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
