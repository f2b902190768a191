// GestureCommander: the gesture state machine over the outer cameras' people, a thin layer over
// gesture_tracking::GestureMachine; its commands go to the safety manager.
//
// Subscribes: /gestures/<camera>/people (cell_msgs/PersonArray) for each of ~cameras.
// Publishes:  safety/command (cell_msgs/SafetyCommand, the stamp of the frame that completed the
//             gesture, source "<camera>/<person id>: <reason>"); /gestures/state (std_msgs/String,
//             latched: "communication off" or "communication on: <camera>/<id>").
// Parameters: ~config_file (config/gesture_tracking.yaml, required), ~cameras (list, required),
//             ~max_age_s (0.5): a camera whose people have not come for this long (steady time)
//             is lost, and communication through it ends.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <cell_msgs/PersonArray.h>
#include <cell_msgs/SafetyCommand.h>
#include <std_msgs/String.h>

#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "nodelet_start.h"

namespace gesture_tracking
{

namespace
{

HandObservation hand(std::uint8_t state, double confidence)
{
  HandObservation h;
  h.state = state == cell_msgs::PersonState::HAND_OPEN     ? HandState::Open
            : state == cell_msgs::PersonState::HAND_CLOSED ? HandState::Closed
                                                           : HandState::Unknown;
  h.confidence = confidence;
  return h;
}

/// "kinect_outer_left/3" -> 3 (0 when malformed).
int personId(const std::string& name)
{
  const std::size_t slash = name.rfind('/');
  try
  {
    return std::stoi(slash == std::string::npos ? name : name.substr(slash + 1));
  }
  catch (const std::exception&)
  {
    return 0;
  }
}

}  // namespace

class GestureCommanderNodelet : public nodelet::Nodelet
{
  [[noreturn]] void fail(const std::string& why) { refuseToStart(getName(), why); }

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    const GestureConfig gestures = loadConfigParam(pnh, getName()).gestures;
    std::vector<std::string> cameras;
    if (!pnh.getParam("cameras", cameras) || cameras.empty())
      fail("parameter ~cameras (a list of outer cameras) is required");
    pnh.param("max_age_s", max_age_s_, max_age_s_);
    if (!(max_age_s_ > 0.0 && max_age_s_ <= 5.0))
      fail("parameter ~max_age_s must be in (0, 5]");
    machine_ = std::make_unique<GestureMachine>(gestures);
    command_pub_ = nh.advertise<cell_msgs::SafetyCommand>("safety/command", 10);
    state_pub_ = nh.advertise<std_msgs::String>("/gestures/state", 1, true);
    publishState();
    for (const std::string& camera : cameras)
    {
      last_steady_[camera] = ros::SteadyTime::now();
      subs_.push_back(nh.subscribe<cell_msgs::PersonArray>(
          "/gestures/" + camera + "/people", 5, [this, camera](const cell_msgs::PersonArrayConstPtr& m) { onPeople(camera, m); }));
    }
    watchdog_ = nh.createSteadyTimer(ros::WallDuration(0.1), &GestureCommanderNodelet::onWatchdog, this);
    NODELET_INFO("gesture commander on %zu cameras", cameras.size());
  }

  void onPeople(const std::string& camera, const cell_msgs::PersonArrayConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_steady_[camera] = ros::SteadyTime::now();
    last_stamp_[camera] = m->header.stamp;
    lost_.erase(camera);
    std::vector<PersonObservation> people;
    for (const cell_msgs::PersonState& p : m->people)
    {
      PersonObservation o;
      o.id = personId(p.name);
      o.left = hand(p.left_hand, p.left_hand_confidence);
      o.right = hand(p.right_hand, p.right_hand_confidence);
      o.left.raised = p.left_hand_raised;
      o.right.raised = p.right_hand_raised;
      people.push_back(o);
    }
    send(machine_->update(camera, m->header.stamp.toSec(), people));
  }

  void onWatchdog(const ros::SteadyTimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::SteadyTime now = ros::SteadyTime::now();
    for (const auto& [camera, last] : last_steady_)
      if ((now - last).toSec() > max_age_s_ && !lost_.count(camera))
      {
        lost_.insert(camera);
        NODELET_WARN("gesture commander: no people from %s for %.2f s: camera lost", camera.c_str(), (now - last).toSec());
        const ros::Time stamp = last_stamp_.count(camera) ? last_stamp_[camera] : ros::Time::now();
        send(machine_->cameraLost(camera, stamp.toSec()));
      }
  }

  void send(const std::vector<CommandEvent>& events)
  {
    for (const CommandEvent& e : events)
    {
      auto m = boost::make_shared<cell_msgs::SafetyCommand>();
      m->header.stamp = ros::Time(e.stamp_s);
      m->command = static_cast<std::uint8_t>(e.command);
      m->source = e.camera + "/" + std::to_string(e.person) + ": " + e.reason;
      NODELET_INFO("gesture commander: %s from %s", commandName(e.command), m->source.c_str());
      command_pub_.publish(m);  // the last use of m
    }
    if (!events.empty())
      publishState();
  }

  void publishState()
  {
    auto m = boost::make_shared<std_msgs::String>();
    m->data = machine_->communicationActive() ? "communication on: " + machine_->engagedPerson() : "communication off";
    state_pub_.publish(m);
  }

  std::mutex mutex_;
  std::unique_ptr<GestureMachine> machine_;
  double max_age_s_ = 0.5;
  std::map<std::string, ros::SteadyTime> last_steady_;
  std::map<std::string, ros::Time> last_stamp_;
  std::set<std::string> lost_;
  ros::Publisher command_pub_, state_pub_;
  std::vector<ros::Subscriber> subs_;
  ros::SteadyTimer watchdog_;
};

}  // namespace gesture_tracking

PLUGINLIB_EXPORT_CLASS(gesture_tracking::GestureCommanderNodelet, nodelet::Nodelet)
