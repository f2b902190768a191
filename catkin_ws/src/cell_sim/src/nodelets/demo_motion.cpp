// DemoMotion: a stand-in joint-state source that moves the robot, the track and the doors along
// a looping demo path (config/demo_path.yaml) until the cell simulator replaces it.
//
// Publishes: /joint_states (sensor_msgs/JointState, every joint of the path, at `rate_hz`),
//            /tf_static: each tool frame under its depot slot, or under tool_mount if mounted.
// Parameters (private): path_file (YAML, required), rate_hz (200).
// Reads: /robot_description for the joints' speed limits.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <memory>

#include "cell_model/cell_model.h"
#include "cell_sim/joint_path.h"

namespace cell_sim
{

class DemoMotion : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string path_file, description;
    double rate_hz = 200.0;
    pnh.param("rate_hz", rate_hz, rate_hz);
    if (!pnh.getParam("path_file", path_file))
      fail("parameter ~path_file is required");
    if (!(rate_hz > 0.0 && rate_hz <= 1000.0))
      fail("parameter ~rate_hz must be in (0, 1000]");
    if (!nh.getParam("robot_description", description))
      fail("parameter /robot_description is missing");

    std::vector<std::string> tools;
    std::string mounted_tool;
    try
    {
      const cell_model::CellModel model = cell_model::CellModel::fromString(description);
      const YAML::Node config = YAML::LoadFile(path_file);
      const auto required = [](const YAML::Node& node, const char* key) {
        if (!node[key])
          throw std::invalid_argument(std::string("missing key '") + key + "'");
        return node[key];
      };
      const auto joints = required(config, "joints").as<std::vector<std::string>>();
      std::vector<double> limits;
      for (const auto& j : joints)
        limits.push_back(model.joint(j).max_velocity);
      std::vector<JointWaypoint> waypoints;
      for (const auto& w : required(config, "waypoints"))
        waypoints.push_back({ required(w, "positions").as<std::vector<double>>(), w["dwell_s"].as<double>(0.0) });
      path_ = std::make_unique<JointPath>(joints, limits, waypoints,
                                          required(config, "speed_fraction").as<double>());
      tools = config["tools"].as<std::vector<std::string>>(std::vector<std::string>{});
      mounted_tool = config["mounted_tool"].as<std::string>("");
      for (const auto& t : tools)
        if (!model.hasLink(t))
          throw std::invalid_argument("tool '" + t + "' is not a link of the description");
      if (!mounted_tool.empty() && std::find(tools.begin(), tools.end(), mounted_tool) == tools.end())
        throw std::invalid_argument("mounted_tool '" + mounted_tool + "' is not in tools");
    }
    catch (const std::exception& e)
    {
      fail("cannot load the demo path '" + path_file + "': " + e.what());
    }

    publishToolFrames(tools, mounted_tool);
    joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
    start_ = ros::Time::now();
    timer_ = nh.createTimer(ros::Duration(1.0 / rate_hz), &DemoMotion::publishJointStates, this);
    NODELET_INFO("demo motion: %zu joints, loop of %.1f s at %.0f Hz", path_->jointNames().size(),
                 path_->loopDuration(), rate_hz);
  }

  [[noreturn]] void fail(const std::string& why)
  {
    NODELET_FATAL("%s", why.c_str());
    throw std::runtime_error(why);
  }

  void publishToolFrames(const std::vector<std::string>& tools, const std::string& mounted_tool)
  {
    std::vector<geometry_msgs::TransformStamped> frames;
    for (const auto& tool : tools)
    {
      geometry_msgs::TransformStamped t;
      t.header.stamp = ros::Time::now();
      t.header.frame_id = tool == mounted_tool ? "tool_mount" : "depot_slot_" + tool;
      t.child_frame_id = tool;
      t.transform.rotation.w = 1.0;
      frames.push_back(t);
    }
    if (!frames.empty())
      static_broadcaster_.sendTransform(frames);
  }

  void publishJointStates(const ros::TimerEvent&)
  {
    const ros::Time now = ros::Time::now();
    sensor_msgs::JointStatePtr msg(new sensor_msgs::JointState);
    msg->header.stamp = now;
    msg->name = path_->jointNames();
    msg->position = path_->positionsAt((now - start_).toSec());
    joint_pub_.publish(msg);  // last touch: the message belongs to the subscribers now
  }

  std::unique_ptr<JointPath> path_;
  ros::Publisher joint_pub_;
  ros::Timer timer_;
  ros::Time start_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
};

}  // namespace cell_sim

PLUGINLIB_EXPORT_CLASS(cell_sim::DemoMotion, nodelet::Nodelet)
