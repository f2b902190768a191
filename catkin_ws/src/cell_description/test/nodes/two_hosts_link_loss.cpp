// rostest (issue 18 item 7): one inner camera's pipeline on a second host (camera_host.launch, its
// nodes at 127.0.0.2). Measures what crosses the network per simulated second each way, then cuts
// the link by freezing the camera host's manager (SIGSTOP: its connections stay open, nothing
// comes, as with a cable pulled), restores it (SIGCONT), and checks that the fusion and the safety
// manager saw a camera fault naming that camera, with the time it took (steady), and that the cell
// came back.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/CalibrationCheck.h>
#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/CellIO.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/SensorHealth.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>
#include <ros/network.h>
#include <xmlrpcpp/XmlRpc.h>

#include <signal.h>

#include <cstdio>
#include <map>
#include <mutex>
#include <string>

#include "sim_finished.h"

namespace
{

double steadyNow() { return ros::SteadyTime::now().toSec(); }

// The pid of a node, asked of the node itself (the ROS slave API's getPid).
int pidOf(const std::string& node)
{
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, true))
    return -1;
  const std::string uri = payload;
  std::string host;
  std::uint32_t port = 0;
  if (!ros::network::splitURI(uri, host, port))
    return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue a, r;
  a[0] = ros::this_node::getName();
  if (!client.execute("getPid", a, r) || r.getType() != XmlRpc::XmlRpcValue::TypeArray || r.size() < 3)
    return -1;
  return static_cast<int>(r[2]);
}

struct Traffic
{
  std::map<std::string, double> bytes;  // topic -> bytes while measuring (payload + 4-byte length)
  std::map<std::string, std::size_t> messages;
};

}  // namespace

TEST(TwoHosts, ALostLinkIsACameraFaultWithinTheWatchdogsAndTheCellRecovers)
{
  ros::NodeHandle nh, pnh("~");
  std::string camera = "kinect_inner_left", manager = "/camera_host_manager";
  pnh.param("camera", camera, camera);
  pnh.param("camera_host_manager", manager, manager);
  std::mutex mutex;
  bool measuring = false;
  Traffic out, in;  // from the camera host / to it
  double measure_from = 0, measure_to = 0;
  bool cut = false;
  double cut_steady = -1, fused_fault_steady = -1, state_fault_steady = -1, restored_steady = -1, recovered_steady = -1;
  std::string fused_reason, state_reason, state_at_fault;
  std::size_t valid_before = 0, used_before = 0, invalid_before = 0;

  auto count = [&](Traffic& t, const std::string& topic, std::uint32_t bytes) {
    if (!measuring)
      return;
    t.bytes[topic] += bytes + 4.0;
    ++t.messages[topic];
  };
  std::vector<ros::Subscriber> subs;
  auto outbound = [&](const std::string& topic, auto tag) {
    using M = typename decltype(tag)::type;
    // The event form: it carries the connection header, and so the publisher's name.
    ros::SubscribeOptions ops;
    ops.initByFullCallbackType<const ros::MessageEvent<M const>&>(topic, 2000, [&, topic](const ros::MessageEvent<M const>& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if (e.getPublisherName() == manager)
        count(out, topic, ros::serialization::serializationLength(*e.getMessage()));
    });
    subs.push_back(nh.subscribe(ops));
  };
  auto inbound = [&](const std::string& topic, auto tag) {
    using M = typename decltype(tag)::type;
    subs.push_back(nh.subscribe<M>(topic, 2000, [&, topic](const boost::shared_ptr<M const>& m) {
      std::lock_guard<std::mutex> lock(mutex);
      count(in, topic, ros::serialization::serializationLength(*m));
    }));
  };
  struct TagDistance { using type = cell_msgs::CameraDistance; };
  struct TagHealth { using type = cell_msgs::SensorHealth; };
  struct TagCalibration { using type = cell_msgs::CalibrationCheck; };
  struct TagDiagnostics { using type = diagnostic_msgs::DiagnosticArray; };
  struct TagJoints { using type = sensor_msgs::JointState; };
  struct TagTF { using type = tf2_msgs::TFMessage; };
  struct TagIO { using type = cell_msgs::CellIO; };
  struct TagImage { using type = sensor_msgs::Image; };
  struct TagInfo { using type = sensor_msgs::CameraInfo; };
  outbound("/" + camera + "/distance", TagDistance());
  outbound("/" + camera + "/health", TagHealth());
  outbound("/" + camera + "/calibration", TagCalibration());
  outbound("/diagnostics", TagDiagnostics());
  inbound("/joint_states", TagJoints());
  inbound("/tf", TagTF());
  inbound("/cell/io", TagIO());
  inbound("/" + camera + "/depth/image_raw", TagImage());
  inbound("/" + camera + "/depth/camera_info", TagInfo());

  subs.push_back(nh.subscribe<cell_msgs::FusedDistance>("depth_safety/distance", 2000, [&](const cell_msgs::FusedDistanceConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    const double t = m->header.stamp.toSec();
    if (!cut && t > 1002.0)
    {
      valid_before += m->valid ? 1 : 0;
      invalid_before += m->valid ? 0 : 1;
      used_before += m->valid ? 1 : 0;
    }
    if (cut && fused_fault_steady < 0 && !m->valid)
    {
      fused_fault_steady = steadyNow();
      for (const auto& r : m->reasons)
        fused_reason += r + "; ";
    }
    if (restored_steady > 0 && m->valid && recovered_steady < 0)
      recovered_steady = steadyNow();
  }));
  subs.push_back(nh.subscribe<cell_msgs::SafetyState>("safety/state", 2000, [&](const cell_msgs::SafetyStateConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!cut || state_fault_steady >= 0)
      return;
    for (const auto& r : m->reasons)
      if (r.find(camera) != std::string::npos)
      {
        state_fault_steady = steadyNow();
        state_reason = r;
        state_at_fault = m->state;
        return;
      }
  }));
  cell_test::SimFinished finished(nh);

  // Wait for the cell to settle (data time 1002 s), then measure for 2 simulated seconds.
  auto waitSim = [&](double t) {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(60.0);
    while (ros::Time::now().toSec() < t && ros::WallTime::now() < deadline)
      ros::WallDuration(0.01).sleep();
    return ros::Time::now().toSec() >= t;
  };
  ASSERT_TRUE(waitSim(1002.0));
  {
    std::lock_guard<std::mutex> lock(mutex);
    measuring = true;
    measure_from = ros::Time::now().toSec();
  }
  ASSERT_TRUE(waitSim(1004.0));
  {
    std::lock_guard<std::mutex> lock(mutex);
    measuring = false;
    measure_to = ros::Time::now().toSec();
  }
  const int pid = pidOf(manager);
  ASSERT_GT(pid, 0) << "cannot find " << manager << "'s pid";
  {
    std::lock_guard<std::mutex> lock(mutex);
    cut = true;
    cut_steady = steadyNow();
  }
  ASSERT_EQ(kill(pid, SIGSTOP), 0);
  ros::WallDuration(1.0).sleep();
  ASSERT_EQ(kill(pid, SIGCONT), 0);
  {
    std::lock_guard<std::mutex> lock(mutex);
    restored_steady = steadyNow();
  }
  finished.wait(90.0);

  std::lock_guard<std::mutex> lock(mutex);
  const double span = measure_to - measure_from;
  double out_total = 0, in_total = 0, in_without_images = 0;
  for (const auto& [topic, b] : out.bytes)
  {
    out_total += b;
    std::printf("two_hosts: camera host -> cell %-36s %8.0f B/s %6.1f msg/s\n", topic.c_str(), b / span, out.messages[topic] / span);
  }
  for (const auto& [topic, b] : in.bytes)
  {
    in_total += b;
    in_without_images += topic.find("/depth/") == std::string::npos ? b : 0.0;
    std::printf("two_hosts: cell -> camera host %-36s %8.0f B/s %6.1f msg/s\n", topic.c_str(), b / span, in.messages[topic] / span);
  }
  std::printf("two_hosts: per simulated second: camera host -> cell %.0f B/s; cell -> camera host %.0f B/s (%.0f B/s without "
              "the camera's images, which a real camera host takes from its own driver)\n",
              out_total / span, in_total / span, in_without_images / span);
  std::printf("two_hosts: link cut -> fused distance invalid after %.3f s (%s); -> the safety manager's camera fault after "
              "%.3f s (%s: %s); link restored -> fused distance valid again after %.3f s\n",
              fused_fault_steady - cut_steady, fused_reason.c_str(), state_fault_steady - cut_steady, state_at_fault.c_str(),
              state_reason.c_str(), recovered_steady - restored_steady);
  EXPECT_GT(valid_before, 100u) << "both hosts working: the fused distance is valid";
  EXPECT_EQ(invalid_before, 0u);
  EXPECT_GT(out.messages["/" + camera + "/distance"], 100u) << "the camera's distance comes from the camera host";
  EXPECT_GT(out.messages["/" + camera + "/health"], 10u);
  ASSERT_GT(fused_fault_steady, 0) << "the lost link was never a fault";
  // Within the watchdogs (the fusion's max_sample_age_s, 0.1 s): while the link is still down,
  // and well inside the 1 s cut, not only once the frozen host came back and said so itself.
  EXPECT_LT(fused_fault_steady, restored_steady) << "the fault came only when the link was back";
  EXPECT_LT(fused_fault_steady - cut_steady, 0.5 * (restored_steady - cut_steady));
  EXPECT_NE(fused_reason.find(camera), std::string::npos) << fused_reason;
  ASSERT_GT(state_fault_steady, 0) << "the safety manager never named the camera";
  EXPECT_NE(state_at_fault, "FULL_SPEED");
  EXPECT_LT(state_fault_steady - cut_steady, 0.5 * (restored_steady - cut_steady));
  EXPECT_GT(recovered_steady, 0) << "the cell did not come back when the link did";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "two_hosts_link_loss");
  ros::AsyncSpinner spinner(3);
  spinner.start();
  return RUN_ALL_TESTS();
}
