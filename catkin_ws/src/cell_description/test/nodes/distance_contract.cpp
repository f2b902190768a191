// rostest: the Distance and DistanceFusion nodelets' contract on synthetic frames (no
// simulator): a known geometry gives the expected distance, per frame and per joint state; no
// frame, a stale frame, bad labels, mismatched sizes and an unhealthy camera never read as clear.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/CellIO.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/RenderInfo.h>
#include <cell_msgs/SensorHealth.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include <cmath>
#include <cstring>
#include <mutex>

namespace
{

const std::string kCamera = "kinect_inner_left";
constexpr int kWidth = 512, kHeight = 424;
constexpr double kFx = 365.456;
const std::vector<std::string> kJointNames{ "track_joint",           "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6",
                                            "sliding_door_left_joint", "sliding_door_right_joint", "hinged_door_left_joint",
                                            "hinged_door_right_joint" };
const std::vector<double> kJointPositions{ 0.0, 1.5708, 0.3, -0.3, 0.0, 1.45, 0.0, 0.0, 0.0, 0.0, 0.0 };

struct FrameSpec
{
  std::uint16_t label = 8;  // a robot part (1 + its index)
  int labels_width = kWidth;
};

class Harness
{
public:
  Harness()
  {
    filtered_pub_ = nh_.advertise<sensor_msgs::Image>(kCamera + "/filtered_depth/image", 5);
    robot_pub_ = nh_.advertise<sensor_msgs::Image>(kCamera + "/robot_depth/image", 5);
    labels_pub_ = nh_.advertise<sensor_msgs::Image>(kCamera + "/robot_depth/labels", 5);
    info_pub_ = nh_.advertise<cell_msgs::RenderInfo>(kCamera + "/render_info", 5);
    joint_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 50);
    io_pub_ = nh_.advertise<cell_msgs::CellIO>("cell/io", 5);
    health_pub_ = nh_.advertise<cell_msgs::SensorHealth>(kCamera + "/health", 5);
    distance_sub_ = nh_.subscribe<cell_msgs::CameraDistance>(kCamera + "/distance", 100, [this](const cell_msgs::CameraDistanceConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      distances_.push_back(m);
    });
    fused_sub_ = nh_.subscribe<cell_msgs::FusedDistance>("depth_safety/distance", 100, [this](const cell_msgs::FusedDistanceConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      fused_ = m;
      all_fused_.push_back(m);
    });
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
    while ((filtered_pub_.getNumSubscribers() == 0 || joint_pub_.getNumSubscribers() == 0 || distance_sub_.getNumPublishers() == 0 ||
            fused_sub_.getNumPublishers() == 0) && ros::WallTime::now() < deadline)
      ros::WallDuration(0.1).sleep();
  }

  void joints(const ros::Time& stamp)
  {
    sensor_msgs::JointStatePtr js(new sensor_msgs::JointState);
    js->header.stamp = stamp;
    js->name = kJointNames;
    js->position = kJointPositions;
    joint_pub_.publish(js);
    cell_msgs::CellIOPtr io(new cell_msgs::CellIO);
    io->header.stamp = stamp;
    io->mounted_tool = "spindle";
    io_pub_.publish(io);
  }

  void health(bool ok)
  {
    cell_msgs::SensorHealthPtr h(new cell_msgs::SensorHealth);
    h->header.stamp = ros::Time::now();
    h->sensor = kCamera;
    h->ok = ok;
    if (!ok)
      h->reasons = { "frame rate 3 Hz below F_th" };
    health_pub_.publish(h);
  }

  // A robot block at columns [200, 260) and an obstacle block at [270, 290), rows [150, 210),
  // both at 2 m: the nearest pair is 11 pixels apart at 2 m.
  void frame(const ros::Time& stamp, const FrameSpec& spec = FrameSpec())
  {
    std_msgs::Header header;
    header.stamp = stamp;
    header.frame_id = kCamera + "_depth_optical_frame";
    auto image = [&](const std::string& encoding, int width, int bytes) {
      sensor_msgs::ImagePtr m(new sensor_msgs::Image);
      m->header = header;
      m->width = static_cast<std::uint32_t>(width);
      m->height = kHeight;
      m->encoding = encoding;
      m->step = m->width * bytes;
      m->data.assign(static_cast<std::size_t>(m->step) * m->height, 0);
      return m;
    };
    auto filtered = image("16UC1", kWidth, 2), robot = image("32FC1", kWidth, 4), labels = image("16UC1", spec.labels_width, 2);
    for (int v = 0; v < kHeight; ++v)
      for (int u = 0; u < kWidth; ++u)
      {
        const bool on_robot = u >= 200 && u < 260 && v >= 150 && v < 210;
        const bool obstacle = u >= 270 && u < 290 && v >= 150 && v < 210;
        const std::uint16_t mm = obstacle ? 2000 : 4500;
        std::memcpy(&filtered->data[(static_cast<std::size_t>(v) * kWidth + u) * 2], &mm, 2);
        const float d = on_robot ? 2.0f : std::numeric_limits<float>::quiet_NaN();
        std::memcpy(&robot->data[(static_cast<std::size_t>(v) * kWidth + u) * 4], &d, 4);
        if (u < spec.labels_width)
        {
          const std::uint16_t l = on_robot ? spec.label : 0;
          std::memcpy(&labels->data[(static_cast<std::size_t>(v) * spec.labels_width + u) * 2], &l, 2);
        }
      }
    // What RobotRender would say it rendered the frame from: the camera model, the camera at the
    // cell's origin, the joint positions of joints() and the spindle.
    cell_msgs::RenderInfoPtr info(new cell_msgs::RenderInfo);
    info->header = header;
    info->width = kWidth;
    info->height = kHeight;
    info->fx = info->fy = kFx;
    info->cx = 254.878;
    info->cy = 205.395;
    info->root_frame = info->fixed_frame = "cell";
    info->root_T_optical.rotation.w = info->fixed_T_optical.rotation.w = 1.0;
    info->joint_names = kJointNames;
    info->joint_positions = kJointPositions;
    info->tool = "spindle";
    filtered_pub_.publish(filtered);
    robot_pub_.publish(robot);
    labels_pub_.publish(labels);
    info_pub_.publish(info);
  }

  void clear()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    distances_.clear();
    fused_.reset();
    all_fused_.clear();
  }

  std::vector<cell_msgs::FusedDistanceConstPtr> allFused()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return all_fused_;
  }

  std::vector<cell_msgs::CameraDistanceConstPtr> distances()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return distances_;
  }

  cell_msgs::FusedDistanceConstPtr fused()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return fused_;
  }

  // Joint states at 200 Hz for `seconds`, starting from `start`, with health reports.
  ros::Time run(ros::Time start, double seconds, bool healthy = true)
  {
    for (int i = 0; i < static_cast<int>(seconds * 200); ++i)
    {
      joints(start + ros::Duration(0.005 * i));
      if (i % 10 == 0)
        health(healthy);
      ros::WallDuration(0.005).sleep();
    }
    return start + ros::Duration(seconds);
  }

private:
  ros::NodeHandle nh_;
  ros::Publisher filtered_pub_, robot_pub_, labels_pub_, info_pub_, joint_pub_, io_pub_, health_pub_;
  ros::Subscriber distance_sub_, fused_sub_;
  std::mutex mutex_;
  std::vector<cell_msgs::CameraDistanceConstPtr> distances_;
  cell_msgs::FusedDistanceConstPtr fused_;
  std::vector<cell_msgs::FusedDistanceConstPtr> all_fused_;
};

Harness& harness()
{
  static Harness h;
  return h;
}

const double kExpected = 11.0 * 2.0 / kFx;  // u 270 vs 259 at 2 m

}  // namespace

TEST(DistanceContract, WithoutAFrameEveryJointStateIsInvalid)
{
  Harness& h = harness();
  h.clear();
  h.run(ros::Time::now(), 0.3);
  const auto d = h.distances();
  ASSERT_GT(d.size(), 20u);
  for (const auto& m : d)
  {
    EXPECT_FALSE(m->valid);
    EXPECT_FALSE(m->reason.empty());
  }
  ASSERT_TRUE(h.fused());
  EXPECT_FALSE(h.fused()->valid);
}

TEST(DistanceContract, KnownGeometryPerFrameAndPerJointState)
{
  Harness& h = harness();
  const ros::Time t0 = ros::Time::now();
  h.run(t0, 0.1);
  h.clear();
  const ros::Time tf = t0 + ros::Duration(0.1);
  h.frame(tf);
  ros::WallDuration(0.2).sleep();
  h.run(tf + ros::Duration(0.005), 0.05);
  ros::WallDuration(0.1).sleep();
  const auto d = h.distances();
  const cell_msgs::CameraDistanceConstPtr* from_frame = nullptr;
  int from_joints = 0;
  for (const auto& m : d)
  {
    if (m->source == cell_msgs::CameraDistance::SOURCE_FRAME)
      from_frame = &m;
    else if (m->valid)
    {
      ++from_joints;
      EXPECT_NEAR(m->distance_m, kExpected, 1e-6) << "the robot did not move";
      EXPECT_EQ(m->frame_stamp, tf);
      EXPECT_GT(m->header.stamp, tf) << "stamped with the joint state";
    }
  }
  ASSERT_NE(from_frame, nullptr);
  const auto& f = **from_frame;
  ASSERT_TRUE(f.valid) << f.reason;
  EXPECT_TRUE(f.obstacle_in_region);
  EXPECT_NEAR(f.distance_m, kExpected, 1e-6);
  EXPECT_EQ(f.header.stamp, tf);
  EXPECT_EQ(f.header.frame_id, "cell");
  EXPECT_EQ(f.frame_id, kCamera + "_depth_optical_frame");
  // In the optical frame: the robot's edge column 259 and the obstacle's column 270 at 2 m.
  EXPECT_NEAR(f.robot_point_camera.z, 2.0, 1e-6);
  EXPECT_NEAR(f.obstacle_point_camera.x - f.robot_point_camera.x, kExpected, 1e-6);
  EXPECT_FALSE(f.robot_link.empty());
  EXPECT_EQ(f.obstacle_pixels, 20u * 60u);
  EXPECT_EQ(f.robot_points, 60u * 60u);
  EXPECT_GT(from_joints, 5);
  // The fused distance while the camera's distances keep coming (the fusion's own timer later
  // reports them stale: that is the next test's business).
  cell_msgs::FusedDistanceConstPtr fused;
  for (const auto& m : h.allFused())
    if (m->valid)
      fused = m;
  ASSERT_TRUE(fused) << "no valid fused distance";
  EXPECT_NEAR(fused->distance_m, kExpected, 1e-6);
  EXPECT_EQ(fused->camera, kCamera);
  EXPECT_DOUBLE_EQ(fused->rho_m, 0.5) << "the configuration's rho, for the safety manager's check";
  EXPECT_EQ(fused->config_hash.size(), 32u) << "the depth pipeline's configuration hash";
  // Once the camera's distances stop, the fused distance goes invalid by itself (steady time).
  ros::WallDuration(0.3).sleep();
  ASSERT_TRUE(h.fused());
  EXPECT_FALSE(h.fused()->valid);
}

TEST(DistanceContract, StaleFrameUnhealthyCameraBadLabelsAreNeverClear)
{
  Harness& h = harness();
  ros::Time t = ros::Time::now();
  h.run(t, 0.05);
  h.frame(t + ros::Duration(0.05));
  ros::WallDuration(0.2).sleep();
  h.clear();
  // Joint states 0.2 s after the frame: the frame is too old to stand for the scene.
  h.run(t + ros::Duration(0.25), 0.1);
  auto d = h.distances();
  ASSERT_FALSE(d.empty());
  EXPECT_FALSE(d.back()->valid);
  EXPECT_NE(d.back()->reason.find("older"), std::string::npos) << d.back()->reason;

  // An unhealthy camera: the fusion does not use it, whatever its distance.
  t = ros::Time::now();
  h.frame(t);
  ros::WallDuration(0.1).sleep();
  h.run(t + ros::Duration(0.005), 0.05, false);
  ros::WallDuration(0.1).sleep();
  ASSERT_TRUE(h.fused());
  EXPECT_FALSE(h.fused()->valid);
  bool named = false;
  for (const auto& r : h.fused()->reasons)
    named = named || r.find("frame rate") != std::string::npos;
  EXPECT_TRUE(named);

  // Labels that name no robot part, and images of different sizes.
  for (const FrameSpec spec : { FrameSpec{ 999, kWidth }, FrameSpec{ 8, 256 } })
  {
    h.clear();
    t = ros::Time::now();
    h.run(t - ros::Duration(0.05), 0.05);
    h.frame(t, spec);
    ros::WallDuration(0.2).sleep();
    d = h.distances();
    bool invalid_frame = false;
    for (const auto& m : d)
      if (m->source == cell_msgs::CameraDistance::SOURCE_FRAME)
        invalid_frame = !m->valid && !m->reason.empty();
    EXPECT_TRUE(invalid_frame) << "label " << spec.label << ", labels width " << spec.labels_width;
    h.run(t + ros::Duration(0.005), 0.03);
    d = h.distances();
    ASSERT_FALSE(d.empty());
    EXPECT_FALSE(d.back()->valid) << "the bad frame must not leave the previous one in use";
  }
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "distance_contract");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
