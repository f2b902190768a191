// The process's one TF buffer (SharedTransforms): every user in a process gets the same buffer and
// listener, a transform published once is seen by all, it goes with its last user, and the next
// user gets a new one. Run by rostest (test/shared_tf.test): the listener needs a master.
#include <gtest/gtest.h>

#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>

#include <memory>

#include "safety_channel/checked_tf_listener.h"

TEST(SharedTransforms, OnePerProcessWhileHeld)
{
  std::shared_ptr<safety_channel::SharedTransforms> a = safety_channel::SharedTransforms::get();
  std::shared_ptr<safety_channel::SharedTransforms> b = safety_channel::SharedTransforms::get();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(&a->buffer(), &b->buffer());

  // A transform on /tf_static reaches the one buffer, so every holder can look it up.
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
  tf2_msgs::TFMessage m;
  geometry_msgs::TransformStamped t;
  t.header.frame_id = "cell";
  t.child_frame_id = "camera";
  t.transform.translation.x = 1.5;
  t.transform.rotation.w = 1.0;
  m.transforms.push_back(t);
  pub.publish(m);
  ASSERT_TRUE(b->buffer().canTransform("cell", "camera", ros::Time(0), ros::Duration(10.0)));
  EXPECT_EQ(a->buffer().lookupTransform("cell", "camera", ros::Time(0)).transform.translation.x, 1.5);

  // Let go by everyone, it goes (its listener thread with it); the next user gets a new one.
  const std::weak_ptr<safety_channel::SharedTransforms> old = a;
  a.reset();
  EXPECT_FALSE(old.expired()) << "b still holds it";
  b.reset();
  EXPECT_TRUE(old.expired());
  std::shared_ptr<safety_channel::SharedTransforms> c = safety_channel::SharedTransforms::get();
  ASSERT_TRUE(c);
  EXPECT_TRUE(c->buffer().canTransform("cell", "camera", ros::Time(0), ros::Duration(10.0))) << "the latched static transform again";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_shared_tf");
  return RUN_ALL_TESTS();
}
