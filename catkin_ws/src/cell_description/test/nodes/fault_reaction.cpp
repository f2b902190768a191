// rostest: one simulator fault (config/faults/) in one cell (empty, or a person near the robot),
// with the whole stack in the one manager. Before the fault the cell runs at full speed; after
// it the safety state goes to the documented reaction within ~max_reaction_s, stays in the
// documented safe states up to ~check_until, ends in ~final_state, and the simulated robot obeys
// it (the controller's status comes over the safety I/O, so it is seen also while the joint
// states are faulty). Prints the time from the fault's onset to the reacting speed command, and
// appends it to ~results_file when set (FAULT_REACTION_LOG=<file> in the environment).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/RobotStatus.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/SpeedCommand.h>

#include <fstream>
#include <mutex>
#include <sstream>
#include <set>
#include <string>
#include <vector>

namespace
{

struct Params
{
  std::string name, first_state, final_state, results_file;
  double fault_at = 0.0, check_until = 0.0, max_reaction_s = 0.5;
};

Params params()
{
  ros::NodeHandle pnh("~");
  Params p;
  pnh.getParam("name", p.name);
  pnh.getParam("final_state", p.final_state);
  p.first_state = p.final_state;
  pnh.getParam("first_state", p.first_state);
  pnh.getParam("fault_at", p.fault_at);
  pnh.getParam("check_until", p.check_until);
  pnh.getParam("max_reaction_s", p.max_reaction_s);
  pnh.getParam("results_file", p.results_file);
  return p;
}

struct StateSample
{
  double stamp;
  std::string state, rule;
  std::uint8_t mode;
};

}  // namespace

TEST(FaultReaction, EndsInTheDocumentedSafeStateAndTheRobotObeys)
{
  const Params p = params();
  ASSERT_FALSE(p.final_state.empty()) << "~final_state is required";
  ASSERT_GT(p.check_until, p.fault_at + p.max_reaction_s) << "~fault_at / ~check_until";
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<StateSample> states;  // on change
  std::vector<cell_msgs::SpeedCommandConstPtr> commands;
  std::vector<cell_msgs::RobotStatusConstPtr> robot;
  auto on_state = [&](const cell_msgs::SafetyStateConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (states.empty() || states.back().state != m->state)
      states.push_back({ m->header.stamp.toSec(), m->state, m->rule, m->mode });
  };
  auto on_command = [&](const cell_msgs::SpeedCommandConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m->header.stamp.toSec() >= p.fault_at - 0.1)
      commands.push_back(m);
  };
  auto on_robot = [&](const cell_msgs::RobotStatusConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    robot.push_back(m);
  };
  ros::Subscriber a = nh.subscribe<cell_msgs::SafetyState>("safety/state", 200, on_state);
  ros::Subscriber b = nh.subscribe<cell_msgs::SpeedCommand>("safety/speed_command", 2000, on_command);
  ros::Subscriber c = nh.subscribe<cell_msgs::RobotStatus>("robot/status", 4000, on_robot);
  // Generous, event-based: wait (wall time) until the simulated time has passed check_until.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(100.0);
  while (ros::WallTime::now() < deadline)
  {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!robot.empty() && robot.back()->header.stamp.toSec() > p.check_until)
        break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_FALSE(robot.empty());
  ASSERT_GT(robot.back()->header.stamp.toSec(), p.check_until) << "the scenario did not run";
  std::string sequence;
  for (const auto& s : states)
    sequence += s.state + "@" + std::to_string(s.stamp - 1000.0).substr(0, 6) + " ";

  // Before the fault: full speed.
  const StateSample* before = nullptr;
  const StateSample* reaction = nullptr;
  for (const auto& s : states)
  {
    if (s.stamp < p.fault_at)
      before = &s;
    else if (!reaction && s.stamp <= p.check_until)
      reaction = &s;
  }
  ASSERT_NE(before, nullptr) << sequence;
  ASSERT_EQ(before->state, "FULL_SPEED") << "the cell was not at full speed when the fault came: " << sequence;
  ASSERT_NE(reaction, nullptr) << "no reaction to the fault: " << sequence;
  EXPECT_EQ(reaction->state, p.first_state) << sequence;
  const double reaction_s = reaction->stamp - p.fault_at;
  EXPECT_LE(reaction_s, p.max_reaction_s) << sequence;
  // The speed command of the same decision (stamped alike; several decisions may share a stamp
  // of the 1 kHz clock), saying the same.
  bool command_seen = false;
  for (const auto& m : commands)
    command_seen = command_seen || (m->header.stamp.toSec() == reaction->stamp && m->mode == reaction->mode);
  EXPECT_TRUE(command_seen) << "no speed command with the reacting decision's stamp and mode";

  // From the reaction to check_until only the documented states, ending in final_state.
  const std::set<std::string> allowed{ p.first_state, p.final_state };
  std::string last;
  for (const auto& s : states)
    if (s.stamp >= reaction->stamp && s.stamp <= p.check_until)
    {
      EXPECT_TRUE(allowed.count(s.state)) << s.state << " after the fault: " << sequence;
      last = s.state;
    }
  EXPECT_EQ(last, p.final_state) << sequence;

  // The robot obeyed: at check_until (its reaction delays and ramps are long over), and at any
  // time after the reaction for the speed cap.
  cell_msgs::RobotStatusConstPtr end;
  double max_speed_after = 0.0;
  for (const auto& m : robot)
  {
    const double t = m->header.stamp.toSec();
    if (t <= p.check_until)
      end = m;
    if (t > reaction->stamp + 0.3 && t <= p.check_until)
      max_speed_after = std::max(max_speed_after, m->tcp_speed_mm_s);
  }
  ASSERT_TRUE(end);
  if (p.final_state == "EMERGENCY_STOP")
  {
    EXPECT_EQ(end->state, cell_msgs::RobotStatus::STATE_EMERGENCY_STOP);
    EXPECT_TRUE(end->brakes_engaged);
    EXPECT_FALSE(end->motors_on);
    EXPECT_EQ(end->tcp_speed_mm_s, 0.0);
  }
  else if (p.final_state == "PROTECTIVE_STOP")
  {
    EXPECT_EQ(end->state, cell_msgs::RobotStatus::STATE_PROTECTIVE_STOP);
    EXPECT_TRUE(end->motors_on) << "Safe Tool Zone: power stays on";
    EXPECT_EQ(end->tcp_speed_mm_s, 0.0);
  }
  else if (p.final_state == "COLLABORATIVE_CAP")
  {
    EXPECT_EQ(end->state, cell_msgs::RobotStatus::STATE_RUNNING) << "work goes on";
    EXPECT_GT(end->tcp_speed_mm_s, 50.0) << "work goes on at the programmed 100 mm/s";
    EXPECT_LE(max_speed_after, 250.0 + 1.0) << "under the collaborative cap";
  }
  else
    ADD_FAILURE() << "unknown final_state " << p.final_state;

  RecordProperty("reaction_ms", std::to_string(1e3 * reaction_s));
  RecordProperty("sequence", sequence);
  std::ostringstream line;
  line << p.name << " | " << reaction->state << " | " << 1e3 * reaction_s << " ms | " << last << " | " << sequence;
  std::cout << "FAULT_REACTION " << line.str() << std::endl;
  if (!p.results_file.empty())
    std::ofstream(p.results_file, std::ios::app) << line.str() << "\n";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fault_reaction");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
