// Relay: the topics of a real cell's devices under the names the stack reads
// (launch/hardware.launch). Subscribes every topic of ~inputs (never lazily) and publishes each
// message, as it came, on ~output: the robot driver's and the door PLC's joint states (each with
// its own joints, stamps and rate) become the one /joint_states every consumer merges per joint
// name (cell_model::JointStateMerger); the driver's status and the PLC's cell I/O and safe I/O
// get the names the stack, the recorder and the status line use.
//
// Any message type (topic_tools::ShapeShifter): the output is advertised with the first
// message's type; a message of another type on any input is refused (throttled error, counted in
// /diagnostics), never passed on. Parameters (strict): inputs (a list of at least one topic),
// output, latch (false; true for a state published once, e.g. a latched cell I/O).
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <diagnostic_updater/diagnostic_updater.h>
#include <topic_tools/shape_shifter.h>

#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "safety_channel/ros_node.h"
#include "safety_channel/ros_params.h"

namespace robot_interface
{

class Relay : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::vector<std::string> inputs;
    try
    {
      cell_model::ConfigReader r = safety_channel::privateConfig(pnh, getName());
      r.require("inputs", inputs);
      r.require("output", output_);
      r.get("latch", latch_);
      r.check(!inputs.empty(), "parameter ~inputs must name at least one topic");
      for (const auto& in : inputs)
        r.check(nh.resolveName(in) != nh.resolveName(output_), "parameter ~inputs: '" + in + "' is the output itself");
      safety_channel::finishConfig(r);
    }
    catch (const std::invalid_argument& e)
    {
      safety_channel::failStartup(getName(), e.what());
    }
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID(output_);
    updater_->add("relay to " + output_, this, &Relay::diagnose);
    for (const auto& in : inputs)
    {
      const std::string topic = nh.resolveName(in);
      counts_[topic] = 0;
      boost::function<void(const topic_tools::ShapeShifter::ConstPtr&)> cb = [this, topic](const topic_tools::ShapeShifter::ConstPtr& m) {
        onMessage(topic, m);
      };
      subs_.push_back(nh.subscribe<topic_tools::ShapeShifter>(in, 50, cb, ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    }
    timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
      try
      {
        updater_->force_update();
      }
      catch (const std::exception& e)
      {
        NODELET_ERROR_THROTTLE(1.0, "relay to %s: diagnostics: %s", output_.c_str(), e.what());
      }
    });
    NODELET_INFO("relay: %zu topics to %s", inputs.size(), nh.resolveName(output_).c_str());
  }

  void onMessage(const std::string& topic, const topic_tools::ShapeShifter::ConstPtr& m)
  {
    try
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!advertised_)
      {
        md5_ = m->getMD5Sum();
        type_ = m->getDataType();
        pub_ = m->advertise(getNodeHandle(), output_, 50, latch_);
        advertised_ = true;
      }
      if (m->getMD5Sum() != md5_)
      {
        ++refused_;
        NODELET_ERROR_THROTTLE(1.0, "relay to %s: a %s on %s refused: the output carries %s", output_.c_str(), m->getDataType().c_str(),
                               topic.c_str(), type_.c_str());
        return;
      }
      ++counts_[topic];
      pub_.publish(m);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR_THROTTLE(1.0, "relay to %s: %s", output_.c_str(), e.what());
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (refused_ > 0)
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "messages of another type refused");
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, advertised_ ? "relaying " + type_ : "no message yet");
    for (const auto& c : counts_)
      status.add("from " + c.first, c.second);
    status.add("refused (another type)", refused_);
  }

  std::string output_, md5_, type_;
  bool latch_ = false, advertised_ = false;
  std::mutex mutex_;
  std::map<std::string, unsigned long long> counts_;
  unsigned long long refused_ = 0;
  ros::Publisher pub_;
  std::vector<ros::Subscriber> subs_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::SteadyTimer timer_;
};

}  // namespace robot_interface

PLUGINLIB_EXPORT_CLASS(robot_interface::Relay, nodelet::Nodelet)
