// rostest: the images RobotRender makes ahead of a frame are the ones it makes when the frame
// comes (a second RobotRender with ~render_ahead off is the reference), byte for byte, for the
// robot depth, its nearest-surface image, the labels and the background; and most frames of the
// cell's RobotRender were in fact rendered ahead (its diagnostics).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/Image.h>

#include <boost/bind/bind.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace
{

struct Comparison
{
  std::mutex mutex;
  std::map<std::string, int> same, different;
  long ahead = -1, on_arrival = -1;

  void onPair(const std::string& topic, const sensor_msgs::ImageConstPtr& ahead_image,
              const sensor_msgs::ImageConstPtr& reference)
  {
    const bool equal = ahead_image->encoding == reference->encoding && ahead_image->width == reference->width &&
                       ahead_image->height == reference->height && ahead_image->step == reference->step &&
                       ahead_image->data == reference->data && ahead_image->header.frame_id == reference->header.frame_id;
    std::lock_guard<std::mutex> lock(mutex);
    ++(equal ? same : different)[topic];
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArrayConstPtr& msg)
  {
    const std::string task = "kinect_inner_left robot render";
    for (const auto& status : msg->status)
    {
      if (status.name.size() < task.size() || status.name.compare(status.name.size() - task.size(), task.size(), task) != 0)
        continue;
      std::map<std::string, std::string> values;
      for (const auto& kv : status.values)
        values[kv.key] = kv.value;
      if (values["render ahead"] != "true")
        continue;  // the reference
      std::lock_guard<std::mutex> lock(mutex);
      ahead = std::stol(values.at("frames rendered ahead"));
      on_arrival = std::stol(values.at("frames rendered on arrival"));
    }
  }
};

}  // namespace

TEST(RenderAhead, SameImagesAsRenderingOnArrival)
{
  ros::NodeHandle nh;
  Comparison c;
  using Sub = message_filters::Subscriber<sensor_msgs::Image>;
  using Sync = message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::Image>;
  std::vector<std::unique_ptr<Sub>> subs;
  std::vector<std::unique_ptr<Sync>> syncs;
  const std::vector<std::string> topics{ "robot_depth/image", "robot_depth/nearest", "robot_depth/labels",
                                         "background_depth/image" };
  for (const std::string& topic : topics)
  {
    subs.push_back(std::make_unique<Sub>(nh, "kinect_inner_left/" + topic, 20));
    subs.push_back(std::make_unique<Sub>(nh, "on_arrival/" + topic, 20));
    syncs.push_back(std::make_unique<Sync>(*subs[subs.size() - 2], *subs.back(), 60));
    syncs.back()->registerCallback(boost::bind(&Comparison::onPair, &c, topic, boost::placeholders::_1, boost::placeholders::_2));
  }
  ros::Subscriber diagnostics = nh.subscribe("/diagnostics", 50, &Comparison::onDiagnostics, &c);
  // The scenario has about 300 frames a camera; 200 compared frames of every image is plenty.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(100.0);
  auto enough = [&] {
    std::lock_guard<std::mutex> lock(c.mutex);
    for (const std::string& topic : topics)
      if (c.same[topic] + c.different[topic] < 200)
        return false;
    return c.ahead >= 0;
  };
  while (ros::WallTime::now() < deadline && !enough())
    ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(c.mutex);
  for (const std::string& topic : topics)
  {
    EXPECT_GE(c.same[topic] + c.different[topic], 200) << topic << ": too few frames compared";
    EXPECT_EQ(c.different[topic], 0) << topic << ": " << c.different[topic] << " of " << c.same[topic] + c.different[topic]
                                     << " frames differ";
  }
  ASSERT_GE(c.ahead, 0) << "no diagnostics from kinect_inner_left_robot_render";
  EXPECT_GE(c.ahead, 9 * c.on_arrival) << c.ahead << " frames rendered ahead, " << c.on_arrival << " on arrival";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "render_ahead_matches");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
