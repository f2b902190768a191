// rostest: every link of /robot_description is connected to `cell` through TF, the mounted tool
// hangs on the flange, and the robot moves.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/transform_listener.h>

#include "cell_model/cell_model.h"

namespace
{
// Generous: CI shares two cores between this test, the manager and robot_state_publisher.
const ros::WallDuration kTimeout(30.0);
}

TEST(CellGraph, TfReachesEveryLink)
{
  ros::NodeHandle nh;
  std::string description;
  ASSERT_TRUE(nh.getParam("robot_description", description));
  const auto model = cell_model::CellModel::fromString(description);

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  std::vector<std::string> missing = model.linkNames();
  const ros::WallTime deadline = ros::WallTime::now() + kTimeout;
  while (!missing.empty() && ros::WallTime::now() < deadline)
  {
    std::vector<std::string> still;
    for (const auto& link : missing)
      if (!buffer.canTransform("cell", link, ros::Time(0)))
        still.push_back(link);
    missing.swap(still);
    ros::WallDuration(0.1).sleep();
  }
  std::string names;
  for (const auto& link : missing)
    names += " " + link;
  EXPECT_TRUE(missing.empty()) << "no TF from cell to:" << names;

  // The mounted tool (config/demo_path.yaml: spindle) sits on the tool mount.
  const auto spindle = buffer.lookupTransform("tool_mount", "spindle", ros::Time(0));
  EXPECT_NEAR(spindle.transform.translation.x, 0.0, 1e-9);
  EXPECT_NEAR(spindle.transform.translation.z, 0.0, 1e-9);
  EXPECT_TRUE(buffer.canTransform("depot_slot_qa_head", "qa_head", ros::Time(0)));
}

TEST(CellGraph, JointStatesMoveTheRobot)
{
  ros::NodeHandle nh;
  std::vector<sensor_msgs::JointStateConstPtr> received;
  ros::Subscriber sub = nh.subscribe<sensor_msgs::JointState>(
      "joint_states", 100, [&](const sensor_msgs::JointStateConstPtr& m) { received.push_back(m); });
  // Collect 2.5 s of data: longer than any dwell of the demo path, so some joint must move.
  const ros::WallTime deadline = ros::WallTime::now() + kTimeout;
  auto span = [&] { return received.size() < 2 ? 0.0 : (received.back()->header.stamp - received.front()->header.stamp).toSec(); };
  while (span() < 2.5 && ros::WallTime::now() < deadline)
    ros::WallDuration(0.01).sleep();
  sub.shutdown();
  ASSERT_GE(span(), 2.5) << "joint states did not cover 2.5 s within " << kTimeout.toSec() << " s";
  EXPECT_GE(received.size(), 250u) << "the demo source publishes at 200 Hz";
  const auto& first = *received.front();
  const auto& last = *received.back();
  ASSERT_EQ(first.name.size(), 11u);
  EXPECT_EQ(first.name[0], "track_joint");
  double moved = 0.0;
  for (std::size_t j = 0; j < first.position.size(); ++j)
    moved = std::max(moved, std::abs(last.position[j] - first.position[j]));
  EXPECT_GT(moved, 1e-3) << "the demo path should move some joint within 2.5 s";
  EXPECT_GT(last.header.stamp, first.header.stamp);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "tf_reaches_every_link");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
