// rostest: the robot filter nodelets remove the robot's pixels and keep the person's (the
// simulator's labels as the reference), and report both inner cameras healthy.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/SensorHealth.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/Image.h>

#include <boost/bind/bind.hpp>
#include <mutex>

namespace
{

const std::uint16_t kRobot = 2, kFirstPerson = 3;  // cell_sim's ground-truth labels

struct Counter
{
  std::mutex mutex;
  long robot = 0, robot_left = 0, person = 0, person_left = 0;
  int frames = 0, health_ok = 0, health_all = 0;

  void onFrame(const sensor_msgs::ImageConstPtr& real, const sensor_msgs::ImageConstPtr& filtered,
               const sensor_msgs::ImageConstPtr& labels)
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto* r = reinterpret_cast<const std::uint16_t*>(real->data.data());
    const auto* f = reinterpret_cast<const std::uint16_t*>(filtered->data.data());
    const auto* l = reinterpret_cast<const std::uint16_t*>(labels->data.data());
    for (std::size_t i = 0; i < static_cast<std::size_t>(real->width) * real->height; ++i)
    {
      if (r[i] == 0)
        continue;
      if (l[i] == kRobot)
      {
        ++robot;
        robot_left += f[i] != 4500 ? 1 : 0;
      }
      else if (l[i] >= kFirstPerson)
      {
        ++person;
        person_left += f[i] == r[i] ? 1 : 0;
      }
    }
    ++frames;
  }

  void onHealth(const cell_msgs::SensorHealthConstPtr& h)
  {
    std::lock_guard<std::mutex> lock(mutex);
    ++health_all;
    health_ok += h->ok ? 1 : 0;
  }
};

}  // namespace

TEST(RobotFilterGraph, RemovesTheRobotKeepsThePersonAndIsHealthy)
{
  ros::NodeHandle nh;
  Counter c;
  using Sync = message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::Image>;
  std::vector<std::unique_ptr<message_filters::Subscriber<sensor_msgs::Image>>> subs;
  std::vector<std::unique_ptr<Sync>> syncs;
  std::vector<ros::Subscriber> health;
  for (const std::string cam : { "kinect_inner_left", "kinect_inner_right" })
  {
    subs.push_back(std::make_unique<message_filters::Subscriber<sensor_msgs::Image>>(nh, cam + "/depth/image_raw", 10));
    subs.push_back(std::make_unique<message_filters::Subscriber<sensor_msgs::Image>>(nh, cam + "/filtered_depth/image", 10));
    subs.push_back(std::make_unique<message_filters::Subscriber<sensor_msgs::Image>>(nh, "ground_truth/" + cam + "/labels", 10));
    const std::size_t n = subs.size();
    syncs.push_back(std::make_unique<Sync>(*subs[n - 3], *subs[n - 2], *subs[n - 1], 30));
    syncs.back()->registerCallback(boost::bind(&Counter::onFrame, &c, boost::placeholders::_1, boost::placeholders::_2,
                                               boost::placeholders::_3));
    health.push_back(nh.subscribe<cell_msgs::SensorHealth>(cam + "/health", 50,
                                                           boost::bind(&Counter::onHealth, &c, boost::placeholders::_1)));
  }
  // The person comes close from t = 0.5 s to 8 s of the scenario: count 6 s of frames.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(90.0);
  while (ros::WallTime::now() < deadline)
  {
    {
      std::lock_guard<std::mutex> lock(c.mutex);
      if (c.frames >= 300)
        break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(c.mutex);
  ASSERT_GE(c.frames, 100) << "too few filtered frames matched";
  ASSERT_GT(c.robot, 100000);
  ASSERT_GT(c.person, 10000);
  EXPECT_LE(static_cast<double>(c.robot_left) / c.robot, 0.005) << c.robot_left << " of " << c.robot << " robot pixels left";
  // The filter also removes the static cell, and with it what lies within background_margin_m of
  // the floor (feet): 31 % of the person's pixels below 0.2 m survive, 94-99 % above (README,
  // bench_distance with PERSON_PIXELS=1).
  EXPECT_GE(static_cast<double>(c.person_left) / c.person, 0.85) << c.person_left << " of " << c.person << " person pixels kept";
  EXPECT_GT(c.health_ok, 0.8 * c.health_all) << c.health_ok << " of " << c.health_all << " health reports ok";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "robot_filter_in_the_graph");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
