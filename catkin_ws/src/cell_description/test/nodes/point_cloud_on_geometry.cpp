// rostest: the cloud that depth_image_proc makes of a simulated depth image lies on the
// simulated geometry: each point within a few sigma of the noise model of the noise-free depth
// the simulator rendered for the same frame.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <boost/bind/bind.hpp>
#include <algorithm>
#include <cmath>
#include <mutex>

namespace
{
double sigma(double z) { return (1.5 - 0.5 * z + 0.3 * z * z) * 1e-3; }  // Kinect V2 axial noise at normal incidence
}

// Counts, over synchronised pairs of cloud and noise-free depth, how many points lie on the surface.
struct Collector
{
  std::mutex mutex;
  int frames = 0;
  long points = 0, on_surface = 0, pixels = 0;
  std::string frame_id;
  bool size_mismatch = false;

  void onPair(const sensor_msgs::PointCloud2ConstPtr& cloud, const sensor_msgs::ImageConstPtr& ideal)
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (cloud->width != ideal->width || cloud->height != ideal->height)
    {
      size_mismatch = true;
      return;
    }
    frame_id = cloud->header.frame_id;
    const float* z_ideal = reinterpret_cast<const float*>(ideal->data.data());
    sensor_msgs::PointCloud2ConstIterator<float> z(*cloud, "z");
    const int w = static_cast<int>(cloud->width), h = static_cast<int>(cloud->height);
    for (int i = 0; i < w * h; ++i, ++z)
    {
      ++pixels;
      if (!std::isfinite(*z) || !(z_ideal[i] > 0.0f))
        continue;
      ++points;
      // On the surface: near the noise-free depth of this pixel or of a neighbour within the
      // lateral noise (about 1.6 px, at silhouettes), within the axial noise.
      const int u = i % w, v = i / w;
      bool near = false;
      for (int dv = -3; dv <= 3 && !near; ++dv)
        for (int du = -3; du <= 3 && !near; ++du)
        {
          const int uu = std::clamp(u + du, 0, w - 1), vv = std::clamp(v + dv, 0, h - 1);
          const float zi = z_ideal[vv * w + uu];
          near = zi > 0.0f && std::abs(*z - zi) < 6.0 * sigma(zi) + 0.002;  // + the 1 mm steps of 16UC1
        }
      on_surface += near ? 1 : 0;
    }
    ++frames;
  }
};

TEST(PointCloudXyz, CloudLiesOnTheSimulatedGeometry)
{
  ros::NodeHandle nh;
  message_filters::Subscriber<sensor_msgs::PointCloud2> cloud_sub(nh, "kinect_inner_left/depth/points", 5);
  message_filters::Subscriber<sensor_msgs::Image> ideal_sub(nh, "ground_truth/kinect_inner_left/depth", 5);
  message_filters::TimeSynchronizer<sensor_msgs::PointCloud2, sensor_msgs::Image> sync(cloud_sub, ideal_sub, 20);
  Collector c;
  sync.registerCallback(boost::bind(&Collector::onPair, &c, boost::placeholders::_1, boost::placeholders::_2));
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(60.0);
  while (ros::WallTime::now() < deadline)
  {
    {
      std::lock_guard<std::mutex> lock(c.mutex);
      if (c.frames >= 10)
        break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(c.mutex);
  EXPECT_FALSE(c.size_mismatch);
  ASSERT_GE(c.frames, 10) << "no matching cloud and ground-truth frames";
  EXPECT_EQ(c.frame_id, "kinect_inner_left_depth_optical_frame");
  EXPECT_GT(static_cast<double>(c.points) / c.pixels, 0.5) << "most of the view is valid";
  EXPECT_GT(static_cast<double>(c.on_surface) / c.points, 0.99) << c.on_surface << " of " << c.points << " points on the geometry";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "point_cloud_on_geometry");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
