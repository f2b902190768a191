// Joint states merged per name: a robot driver and a door PLC publishing separately.
#include <gtest/gtest.h>

#include "cell_model/joint_states.h"

using cell_model::JointAges;
using cell_model::JointStateMerger;

namespace
{
const std::vector<std::string> kRobot{ "joint_1", "joint_2" };
const std::vector<std::string> kDoors{ "door_a", "door_b" };
std::vector<std::string> all() { return { "joint_1", "joint_2", "door_a", "door_b" }; }
}  // namespace

TEST(JointStateMerger, ADoorsOnlyMessageDoesNotHideTheRobot)
{
  JointStateMerger m;
  EXPECT_EQ(m.add(kRobot, { 0.1, 0.2 }, 1.000, 10.000), "");
  EXPECT_EQ(m.add(kDoors, { 0.5, 0.0 }, 0.990, 10.001), "") << "an older stamp from another publisher is no fault";
  const auto q = m.positions();
  ASSERT_EQ(q.size(), 4u);
  EXPECT_EQ(q.at("joint_1"), 0.1);
  EXPECT_EQ(q.at("door_a"), 0.5);
  EXPECT_EQ(m.add(kRobot, { 0.3, 0.4 }, 1.005, 10.005), "");
  EXPECT_EQ(m.positions().at("joint_1"), 0.3);
  EXPECT_EQ(m.positions().at("door_a"), 0.5) << "the doors keep their last position";
  EXPECT_EQ(m.joints().at("door_a").stamp_s, 0.990) << "each joint keeps its own stamp";
}

TEST(JointStateMerger, MissingAndStaleJointsAreNamedPerAge)
{
  JointAges ages;
  ages.default_s = 0.1;
  ages.per_joint = { { "door_a", 0.3 }, { "door_b", 0.3 } };
  JointStateMerger m;
  EXPECT_EQ(m.stale(all(), 10.0, ages), "joint_1, joint_2, door_a, door_b: none yet");
  m.add(kRobot, { 0.0, 0.0 }, 1.0, 10.0);
  EXPECT_EQ(m.stale(all(), 10.05, ages), "door_a, door_b: none yet");
  m.add(kDoors, { 0.0, 0.0 }, 1.0, 10.0);
  EXPECT_EQ(m.stale(all(), 10.05, ages), "");
  // The robot driver stops; the PLC goes on at 10 Hz: only the robot's joints are named.
  for (double t = 10.1; t < 10.45; t += 0.1)
    m.add(kDoors, { 0.0, 0.0 }, t - 9.0, t);
  EXPECT_EQ(m.stale(all(), 10.45, ages), "joint_1, joint_2: none for 0.45 s (max 0.1 s)");
  // The PLC stops, the robot comes back: the doors are named once past their own age.
  for (double t = 10.5; t < 10.8; t += 0.005)
    m.add(kRobot, { 0.0, 0.0 }, t - 9.0, t);
  EXPECT_EQ(m.stale(all(), 10.65, ages), "") << "0.25 s since the doors: within their 0.3 s";
  EXPECT_EQ(m.stale(all(), 10.8, ages), "door_a, door_b: none for 0.4 s (max 0.3 s)");
}

TEST(JointStateMerger, AMalformedMessageIsRefusedWhole)
{
  JointStateMerger m;
  EXPECT_EQ(m.add({ "a", "b" }, { 1.0 }, 1.0, 1.0), "2 names but 1 positions");
  EXPECT_EQ(m.add({ "a", "a" }, { 1.0, 2.0 }, 1.0, 1.0), "joint 'a' twice");
  EXPECT_EQ(m.add({ "a", "b" }, { 1.0, NAN }, 1.0, 1.0), "joint 'b' position not finite");
  EXPECT_EQ(m.add({ "" }, { 1.0 }, 1.0, 1.0), "an empty joint name");
  EXPECT_TRUE(m.joints().empty()) << "nothing of a refused message is taken";
}

TEST(JointAges, EachAgeIsChecked)
{
  JointAges a;
  EXPECT_NO_THROW(a.validate());
  a.per_joint["door_a"] = 0.0;
  EXPECT_THROW(a.validate(), std::invalid_argument);
  EXPECT_EQ(JointAges{}.of("x"), 0.1);
  EXPECT_EQ((JointAges{ 0.5, { { "door_a", 0.3 } } }.of("door_a")), 0.5) << "a widened default widens every joint";
}
