// rostest: one simulator fault (config/faults/) in one cell (empty, or a person near the robot),
// with the whole stack in the one manager. Before the fault the cell runs at full speed; after
// it the safety state goes to the documented reaction within ~max_reaction_s, stays in the
// documented safe states up to ~check_until, ends in ~final_state, and the simulated robot obeys
// each of those states once the controller's delay and ramp for it are over (the controller's
// status comes over the safety I/O, so it is seen also while the joint states are faulty):
//   COLLABORATIVE_CAP: at the cap (collaborative_cap_mm_s of config/safety_manager.yaml), work
//     going on. Only meaningful where the program is faster than the cap: for these faults the
//     test runs config/scenarios/fault_empty_cell_fast.yaml (400 mm/s) and first switches the
//     speed limitation off (a command telegram, as the gesture commander sends it), so that the
//     robot is at its programmed speed before the fault and the cap has to slow it down.
//   PROTECTIVE_STOP: speed 0, motors on.  EMERGENCY_STOP: speed 0, brakes on, motors off.
// The bounds come from the controller's timing (cell_sim ControllerTiming defaults, README
// "Measured figures"; parameters of the .test): a lower speed limit takes effect
// speed_change_delay_s after the signal and ramps at deceleration_mm_s2; a protective stop after
// protective_stop_delay_s at deceleration_mm_s2; an emergency stop after emergency_stop_delay_s at
// emergency_deceleration_mm_s2; plus ~margin_s for the telegram's delivery and the controller's
// 200 Hz steps. Prints the time from the fault's onset to the reacting speed command, and
// appends it to ~results_file when set (FAULT_REACTION_LOG=<file> in the environment).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/RobotStatus.h>
#include <cell_msgs/SafetyCommand.h>
#include <cell_msgs/SafetyEvent.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/SpeedCommand.h>

#include <algorithm>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "safety_request_client.h"  // cell_test::testKey()
#include "safety_channel/ros_channel.h"

namespace
{

struct Params
{
  std::string name, first_state, final_state, results_file, expect_reason, unexpected_reason;
  double fault_at = 0.0, check_until = 0.0, max_reaction_s = 0.5;
  // The controller's timing (cell_sim::ControllerTiming defaults).
  double speed_change_delay_s = 0.527, protective_stop_delay_s = 0.333, emergency_stop_delay_s = 0.020;
  double deceleration_mm_s2 = 3125.0, emergency_deceleration_mm_s2 = 1639.0;
  double margin_s = 0.06;
  double speed_tolerance_mm_s = 1.0;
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
  pnh.getParam("expect_reason", p.expect_reason);
  pnh.getParam("unexpected_reason", p.unexpected_reason);
  pnh.getParam("speed_change_delay_s", p.speed_change_delay_s);
  pnh.getParam("protective_stop_delay_s", p.protective_stop_delay_s);
  pnh.getParam("emergency_stop_delay_s", p.emergency_stop_delay_s);
  pnh.getParam("deceleration_mm_s2", p.deceleration_mm_s2);
  pnh.getParam("emergency_deceleration_mm_s2", p.emergency_deceleration_mm_s2);
  pnh.getParam("margin_s", p.margin_s);
  pnh.getParam("speed_tolerance_mm_s", p.speed_tolerance_mm_s);
  return p;
}

struct StateSample
{
  double stamp;
  std::string state, rule;
  std::uint8_t mode;
  bool limit_active;
  double limit_mm_s;
};

}  // namespace

TEST(FaultReaction, EndsInTheDocumentedSafeStateAndTheRobotObeys)
{
  const Params p = params();
  ASSERT_FALSE(p.final_state.empty()) << "~final_state is required";
  ASSERT_GT(p.check_until, p.fault_at + p.max_reaction_s) << "~fault_at / ~check_until";
  const bool cap_case = p.first_state == "COLLABORATIVE_CAP" || p.final_state == "COLLABORATIVE_CAP";
  double cap = 0.0;
  ASSERT_TRUE(ros::param::get("/safety_manager/collaborative_cap_mm_s", cap) && cap > 0.0)
      << "the safety manager's collaborative_cap_mm_s (config/safety_manager.yaml)";
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<StateSample> states;  // on change
  std::set<std::string> reasons_after;  // every rule and reason after the fault
  std::vector<cell_msgs::SpeedCommandConstPtr> commands;
  std::vector<cell_msgs::RobotStatusConstPtr> robot;
  std::vector<std::string> events;
  auto on_state = [&](const cell_msgs::SafetyStateConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    // On a change of the state or of its speed limit (the speed limitation switched off keeps
    // FULL_SPEED).
    if (states.empty() || states.back().state != m->state || states.back().limit_active != (m->speed_limit_active != 0) ||
        states.back().limit_mm_s != m->speed_limit_mm_s)
      states.push_back({ m->header.stamp.toSec(), m->state, m->rule, m->mode, m->speed_limit_active != 0, m->speed_limit_mm_s });
    if (m->header.stamp.toSec() >= p.fault_at && m->header.stamp.toSec() <= p.check_until)
    {
      reasons_after.insert(m->rule);
      reasons_after.insert(m->reasons.begin(), m->reasons.end());
    }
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
  auto on_event = [&](const cell_msgs::SafetyEventConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back(m->cause);
  };
  ros::Subscriber a = nh.subscribe<cell_msgs::SafetyState>("safety/state", 200, on_state);
  ros::Subscriber b = nh.subscribe<cell_msgs::SpeedCommand>("safety/speed_command", 2000, on_command);
  ros::Subscriber c = nh.subscribe<cell_msgs::RobotStatus>("robot/status", 4000, on_robot);
  ros::Subscriber d = nh.subscribe<cell_msgs::SafetyEvent>("safety/events", 200, on_event);

  // For the cap: the speed limitation (on from the start) off, as the gesture commander would
  // switch it: communication on, then "speed limitation off" (accepted with the doors closed and
  // the cell verified empty), on the command channel, before the fault.
  safety_channel::TelegramPublisher<cell_msgs::SafetyCommand> commander;
  bool limit_off = false;
  std::string limit_answer;
  if (cap_case)
  {
    commander.start(nh, "safety/command_telegram", ros::this_node::getName(), cell_test::testKey(), "/safety_manager");
    auto send = [&](std::uint8_t command, const std::string& accepted) -> std::string {
      {
        std::lock_guard<std::mutex> lock(mutex);
        events.clear();
      }
      const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(3.0);
      bool sent = false;
      while (ros::ok() && ros::WallTime::now() < until)
      {
        if (!sent && commander.ready())
        {
          cell_msgs::SafetyCommand m;
          m.header.stamp = ros::Time::now();
          m.command = command;
          m.source = "fault_reaction";
          sent = commander.publish(m);
        }
        {
          std::lock_guard<std::mutex> lock(mutex);
          for (const auto& e : events)
            if (e.compare(0, accepted.size(), accepted) == 0)
              return e;
        }
        ros::WallDuration(0.01).sleep();
      }
      return sent ? "no answer" : "not sent: " + commander.status();
    };
    // Once the cell has started (STARTING over), and well before the fault.
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(60.0);
    while (ros::ok() && ros::WallTime::now() < until && !limit_off)
    {
      bool started = false, late = false;
      {
        std::lock_guard<std::mutex> lock(mutex);
        started = !states.empty() && states.back().state == "FULL_SPEED";
        late = !robot.empty() && robot.back()->header.stamp.toSec() > p.fault_at - 1.5;
      }
      if (late)
        break;
      if (!started)
      {
        ros::WallDuration(0.05).sleep();
        continue;
      }
      const std::string on = send(cell_msgs::SafetyCommand::ACTIVATE_COMMUNICATION, "command 'activate communication'");
      limit_answer = send(cell_msgs::SafetyCommand::SPEED_LIMIT_OFF, "command 'speed limitation off'");
      limit_off = limit_answer == "command 'speed limitation off'";
      if (!limit_off)
      {
        limit_answer = on + " / " + limit_answer;
        ros::WallDuration(0.3).sleep();
      }
    }
  }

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
  if (cap_case)
    ASSERT_TRUE(limit_off) << "the speed limitation could not be switched off before the fault: " << limit_answer << "; " << sequence;

  // Before the fault: full speed, and the robot at its programmed speed (for the cap cases above
  // the cap: the cap must slow it down).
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
  double programmed = 0.0;
  for (const auto& m : robot)
    if (m->header.stamp.toSec() < p.fault_at)
      programmed = std::max(programmed, m->programmed_speed_mm_s);
  ASSERT_GT(programmed, 0.0);
  const double full = before->limit_active ? std::min(programmed, before->limit_mm_s) : programmed;
  if (cap_case)
  {
    ASSERT_GT(programmed, cap + 10.0) << "the program must be faster than the cap for the cap to be tested (fault_empty_cell_fast.yaml)";
    ASSERT_FALSE(before->limit_active) << "a speed limit (" << before->limit_mm_s << " mm/s) before the fault: " << before->rule;
  }
  std::size_t before_checked = 0;
  for (const auto& m : robot)
  {
    const double t = m->header.stamp.toSec();
    if (t >= p.fault_at - 0.3 && t < p.fault_at)
    {
      ++before_checked;
      EXPECT_NEAR(m->tcp_speed_mm_s, full, p.speed_tolerance_mm_s) << "at full speed before the fault, at " << t - 1000.0;
    }
  }
  EXPECT_GT(before_checked, 20u);

  ASSERT_NE(reaction, nullptr) << "no reaction to the fault: " << sequence;
  {
    std::string all;
    for (const auto& r : reasons_after)
      all += "\n  " + r;
    if (!p.expect_reason.empty())
      EXPECT_NE(all.find(p.expect_reason), std::string::npos) << "no rule or reason after the fault names '" << p.expect_reason << "':" << all;
    if (!p.unexpected_reason.empty())
      EXPECT_EQ(all.find(p.unexpected_reason), std::string::npos) << "a rule or reason after the fault names '" << p.unexpected_reason << "':" << all;
  }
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

  // The robot obeyed each state from the reaction on, once the controller's delay and ramp for it
  // (from the speed it had at the decision) are over, up to the next state change.
  std::size_t final_checked = 0, last_index = 0;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (states[i].stamp <= p.check_until)
      last_index = i;
  std::string obeyed;
  for (std::size_t i = 0; i < states.size(); ++i)
  {
    const StateSample& s = states[i];
    if (s.stamp < reaction->stamp || s.stamp > p.check_until)
      continue;
    const double end = i + 1 < states.size() ? std::min(states[i + 1].stamp, p.check_until) : p.check_until;
    double delay = 0.0, rate = 1.0, target = 0.0;
    if (s.state == "COLLABORATIVE_CAP")
      delay = p.speed_change_delay_s, rate = p.deceleration_mm_s2, target = std::min(programmed, cap);
    else if (s.state == "PROTECTIVE_STOP")
      delay = p.protective_stop_delay_s, rate = p.deceleration_mm_s2;
    else if (s.state == "EMERGENCY_STOP")
      delay = p.emergency_stop_delay_s, rate = p.emergency_deceleration_mm_s2;
    else
      continue;  // not a documented reaction: reported above
    double v0 = 0.0;  // the speed the ramp can start from: the fastest from the decision to the ramp's start
    for (const auto& m : robot)
    {
      const double t = m->header.stamp.toSec();
      if (t >= s.stamp - 0.05 && t <= s.stamp + delay + p.margin_s)
        v0 = std::max(v0, m->tcp_speed_mm_s);
    }
    const double settle = delay + std::max(0.0, v0 - target) / rate;
    const double from = s.stamp + settle + p.margin_s;
    std::size_t checked = 0;
    std::string violation;
    for (const auto& m : robot)
    {
      const double t = m->header.stamp.toSec();
      if (t < from || t >= end)
        continue;
      ++checked;
      std::string wrong;
      if (s.state == "COLLABORATIVE_CAP")
      {
        if (m->state != cell_msgs::RobotStatus::STATE_RUNNING)
          wrong = "not running (work goes on under the cap)";
        else if (std::abs(m->tcp_speed_mm_s - target) > p.speed_tolerance_mm_s)
          wrong = "TCP " + std::to_string(m->tcp_speed_mm_s) + " mm/s, not at the cap " + std::to_string(target) + " mm/s";
      }
      else if (s.state == "PROTECTIVE_STOP")
      {
        if (m->state != cell_msgs::RobotStatus::STATE_PROTECTIVE_STOP || m->tcp_speed_mm_s != 0.0 || !m->motors_on)
          wrong = "not in the Safe Tool Zone (state " + std::to_string(m->state) + ", TCP " + std::to_string(m->tcp_speed_mm_s) +
                  " mm/s, motors " + (m->motors_on ? "on" : "off") + ")";
      }
      else if (m->state != cell_msgs::RobotStatus::STATE_EMERGENCY_STOP || m->tcp_speed_mm_s != 0.0 || !m->brakes_engaged || m->motors_on)
        wrong = "not in Safe Stand Still (state " + std::to_string(m->state) + ", TCP " + std::to_string(m->tcp_speed_mm_s) + " mm/s, brakes " +
                (m->brakes_engaged ? "on" : "off") + ", motors " + (m->motors_on ? "on" : "off") + ")";
      if (!wrong.empty() && violation.empty())
        violation = "robot at " + std::to_string(t - 1000.0) + " s: " + wrong;
    }
    EXPECT_TRUE(violation.empty()) << s.state << " decided at " << s.stamp - 1000.0 << " s (the robot at up to " << v0
                                   << " mm/s), settled by " << from - 1000.0 << " s (delay " << delay << " s + ramp + margin " << p.margin_s
                                   << " s): " << violation << "; " << sequence;
    if (s.state == p.final_state && i == last_index)
      final_checked = checked;
    obeyed += s.state + " from +" + std::to_string(settle + p.margin_s).substr(0, 5) + " s: " + std::to_string(checked) + " samples; ";
  }
  EXPECT_GT(final_checked, 50u) << "the final state was not checked long enough: " << obeyed << sequence;

  RecordProperty("reaction_ms", std::to_string(1e3 * reaction_s));
  RecordProperty("sequence", sequence);
  RecordProperty("obeyed", obeyed);
  std::ostringstream line;
  line << p.name << " | " << reaction->state << " | " << 1e3 * reaction_s << " ms | " << last << " | " << sequence << "| " << obeyed;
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
