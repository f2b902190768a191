// GestureCommander: the gesture state machine over the outer cameras' people, a thin layer over
// gesture_tracking::GestureMachine; its commands go to the safety manager.
//
// Receives:   the people only as telegrams of the black channel (safety_channel) on
//             /gestures/<camera>/people_telegram (cell_msgs/PersonArray) for each of ~cameras,
//             from that camera's tracker (~tracker_senders): a PersonArray published by anyone
//             else, on the plain /gestures/<camera>/people too, never becomes a command.
// Publishes:  safety/command (cell_msgs/SafetyCommand, the stamp of the frame that completed the
//             gesture, source "<camera>/<person id>: <reason>") for display and logs, and the same
//             as a telegram on safety/command_telegram to ~telegram_receiver (/safety_manager),
//             which is what the safety manager acts on; /gestures/state (std_msgs/String, latched:
//             "communication off" or "communication on: <camera>/<id>"); /diagnostics.
// Parameters: ~config_file (config/gesture_tracking.yaml, required), ~cameras (list, required),
//             ~tracker_senders (the trackers' nodelet names, aligned with ~cameras; default
//             /gesture_tracker_left, /gesture_tracker_right for kinect_outer_left, _right),
//             ~key_file (the cell's key, required), ~telegram_receiver, ~telegram_max_age_s (0.1),
//             ~max_future_stamp_s (0.1), ~max_age_s (0.5): a camera whose people have not come
//             for this long (steady time) is lost, and communication through it ends.
// Every accepted PersonArray is checked (person_checks.h: frame `cell`, names "<camera>/<id>",
// joint counts, finite numbers, hand states and confidences) and its stamp too (not more than
// ~max_future_stamp_s ahead of the clock, not going back): a future stamp would complete a hold
// early. A malformed one is the camera's fault: its people are lost at once (communication
// through it ends), never "nobody there". Rejections are counted per camera in /diagnostics with
// the last reason and a throttled error. No exception leaves a callback.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <cell_msgs/PersonArray.h>
#include <cell_msgs/SafetyCommand.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <safety_channel/ros_channel.h>
#include <std_msgs/String.h>

#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "cell_model/input_checks.h"
#include "gesture_tracking/person_checks.h"
#include "nodelet_start.h"
#include "safety_channel/ros_node.h"
#include "safety_channel/ros_params.h"

namespace gesture_tracking
{

namespace
{

using safety_channel::kRecentFaultS;
using safety_channel::steadyNow;

HandObservation hand(std::uint8_t state, double confidence)
{
  HandObservation h;
  h.state = state == cell_msgs::PersonState::HAND_OPEN     ? HandState::Open
            : state == cell_msgs::PersonState::HAND_CLOSED ? HandState::Closed
                                                           : HandState::Unknown;
  h.confidence = confidence;
  return h;
}

/// The trackers' nodelet names in launch/include/gesture_tracking.launch.
std::string defaultTracker(const std::string& camera)
{
  if (camera == "kinect_outer_left")
    return "/gesture_tracker_left";
  if (camera == "kinect_outer_right")
    return "/gesture_tracker_right";
  return "";
}

}  // namespace

class GestureCommanderNodelet : public nodelet::Nodelet
{
  [[noreturn]] void fail(const std::string& why) { failStartup(getName(), why); }

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    const GestureConfig gestures = loadConfigParam(pnh, getName()).gestures;
    std::vector<std::string> cameras, senders;
    std::string receiver = "/safety_manager";
    double telegram_max_age = 0.1, max_future = 0.1;
    try
    {
      // Every key strictly: a misspelt one refuses to start, naming it.
      cell_model::ConfigReader r = safety_channel::privateConfig(pnh, getName());
      r.allow("config_file");  // parsed strictly by parseGestureTrackingConfig
      r.allow("key_file");
      r.require("cameras", cameras);
      r.check(!cameras.empty(), "parameter ~cameras (a list of outer cameras) is required");
      r.check(std::set<std::string>(cameras.begin(), cameras.end()).size() == cameras.size(), "parameter ~cameras names a camera twice");
      if (r.has("tracker_senders"))
        r.get("tracker_senders", senders);
      else
        for (const std::string& camera : cameras)
        {
          senders.push_back(defaultTracker(camera));
          r.check(!senders.back().empty(),
                  "parameter ~tracker_senders (the trackers' nodelet names, one per camera of ~cameras) is required for camera '" +
                      camera + "'");
        }
      r.check(senders.size() == cameras.size(),
              "parameter ~tracker_senders must name one tracker per camera of ~cameras (" + std::to_string(cameras.size()) + ")");
      r.check(std::none_of(senders.begin(), senders.end(), [](const std::string& n) { return n.empty(); }),
              "parameter ~tracker_senders has an empty name");
      r.get("max_age_s", max_age_s_, cell_model::Range::leftOpen(0.0, 5.0));
      r.getNonEmpty("telegram_receiver", receiver);
      r.get("telegram_max_age_s", telegram_max_age, cell_model::Range::leftOpen(0.0, 10.0));
      r.get("max_future_stamp_s", max_future, cell_model::Range::leftOpen(0.0, 1.0));
      safety_channel::finishConfig(r);
    }
    catch (const std::invalid_argument& e)
    {
      fail(e.what());
    }
    safety_channel::Key key;
    try
    {
      key = safety_channel::loadKeyFromParam(pnh);
    }
    catch (const std::exception& e)
    {
      fail(e.what());
    }
    machine_ = std::make_unique<GestureMachine>(gestures);
    std::vector<std::string> inputs;
    for (const std::string& camera : cameras)
      inputs.push_back(input(camera));
    faults_ = cell_model::InputFaults(inputs);
    command_pub_ = nh.advertise<cell_msgs::SafetyCommand>("safety/command", 10);
    command_telegram_.start(nh, "safety/command_telegram", getName(), key, receiver);
    state_pub_ = nh.advertise<std_msgs::String>("/gestures/state", 1, true);
    publishState();
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());  // statuses under this nodelet's name, not the manager's
    updater_->setHardwareID("outer cameras");
    updater_->add("gesture commander", this, &GestureCommanderNodelet::diagnose);
    // Subscriptions last, under the lock: their callbacks may start at once on the workers.
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < cameras.size(); ++i)
    {
      const std::string camera = cameras[i];
      last_steady_[camera] = ros::SteadyTime::now();
      stamps_.emplace(camera, cell_model::StampCheck(max_future, 0.0));
      safety_channel::ReceiverConfig rc;
      rc.senders = { senders[i] };
      rc.max_age_s = telegram_max_age;
      people_rx_.push_back(std::make_unique<safety_channel::TelegramSubscriber<cell_msgs::PersonArray>>());
      people_rx_.back()->start(
          nh, "/gestures/" + camera + "/people_telegram", getName(), key, rc,
          [this, camera](const cell_msgs::PersonArrayConstPtr& m, const std::string&) { onPeople(camera, m); },
          [this, camera](safety_channel::Verdict, const std::string& why) {
            std::lock_guard<std::mutex> lock(mutex_);
            reject(camera, "telegram rejected: " + why);
          },
          5);
    }
    watchdog_ = nh.createSteadyTimer(ros::WallDuration(0.1), &GestureCommanderNodelet::onWatchdog, this);
    diagnostics_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
      guarded("diagnostics", [this] { updater_->force_update(); });
    });
    NODELET_INFO("gesture commander on %zu cameras", cameras.size());
  }

  static std::string input(const std::string& camera) { return "/gestures/" + camera + "/people_telegram"; }

  // Runs a callback's body; what it throws is logged (throttled), never passed to the manager.
  template <class F>
  static void guarded(const char* what, F&& body)
  {
    safety_channel::guarded("gesture commander", what, std::forward<F>(body));
  }

  // A rejected input of `camera`: counted and logged (throttled). Caller holds mutex_.
  void reject(const std::string& camera, const std::string& why)
  {
    faults_.reject(input(camera), why, steadyNow());
    NODELET_ERROR_THROTTLE(1.0, "gesture commander: people of %s rejected: %s", camera.c_str(), why.c_str());
  }

  // Its people are gone now: communication through the camera ends. Caller holds mutex_.
  void loseCamera(const std::string& camera, const std::string& why)
  {
    if (lost_.insert(camera).second)
    {
      NODELET_WARN("gesture commander: %s: camera lost", why.c_str());
      const ros::Time stamp = last_stamp_.count(camera) ? last_stamp_[camera] : ros::Time::now();
      send(machine_->cameraLost(camera, stamp.toSec()));
    }
  }

  // An accepted telegram (the channel has checked its sender, number, age and check value).
  void onPeople(const std::string& camera, const cell_msgs::PersonArrayConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      std::vector<int> ids;
      std::string problem = checkPeople(camera, *m, ids);
      if (problem.empty())
        problem = stamps_.at(camera).check(m->header.stamp.toSec(), ros::Time::now().toSec());
      if (!problem.empty())
      {
        reject(camera, problem);
        loseCamera(camera, "people of " + camera + " rejected");
        return;
      }
      faults_.accept(input(camera));
      last_steady_[camera] = ros::SteadyTime::now();
      last_stamp_[camera] = m->header.stamp;
      lost_.erase(camera);
      std::vector<PersonObservation> people;
      for (std::size_t i = 0; i < m->people.size(); ++i)
      {
        const cell_msgs::PersonState& p = m->people[i];
        PersonObservation o;
        o.id = ids[i];
        o.left = hand(p.left_hand, p.left_hand_confidence);
        o.right = hand(p.right_hand, p.right_hand_confidence);
        o.left.raised = p.left_hand_raised;
        o.right.raised = p.right_hand_raised;
        people.push_back(o);
      }
      send(machine_->update(camera, m->header.stamp.toSec(), people));
    }
    catch (const std::exception& e)
    {
      reject(camera, std::string("callback failed: ") + e.what());
      loseCamera(camera, "people of " + camera + " not handled");
    }
    catch (...)
    {
      reject(camera, "callback failed: unknown exception");
      loseCamera(camera, "people of " + camera + " not handled");
    }
  }

  void onWatchdog(const ros::SteadyTimerEvent&)
  {
    guarded("watchdog", [this] {
      std::lock_guard<std::mutex> lock(mutex_);
      const ros::SteadyTime now = ros::SteadyTime::now();
      for (const auto& [camera, last] : last_steady_)
        if ((now - last).toSec() > max_age_s_ && !lost_.count(camera))
        {
          char why[160];
          std::snprintf(why, sizeof(why), "no people from %s for %.2f s", camera.c_str(), (now - last).toSec());
          loseCamera(camera, why);
        }
    });
  }

  // Caller holds mutex_.
  void send(const std::vector<CommandEvent>& events)
  {
    for (const CommandEvent& e : events)
    {
      auto m = boost::make_shared<cell_msgs::SafetyCommand>();
      m->header.stamp = ros::Time(e.stamp_s);
      m->command = static_cast<std::uint8_t>(e.command);
      m->source = e.camera + "/" + std::to_string(e.person) + ": " + e.reason;
      NODELET_INFO("gesture commander: %s from %s", commandName(e.command), m->source.c_str());
      // The telegram first: publishing `m` hands it to the subscribers.
      if (!command_telegram_.publish(*m))
        NODELET_ERROR("gesture commander: %s not sent as a telegram: %s", commandName(e.command),
                      command_telegram_.status().c_str());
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

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string summary = faults_.recentSummary(steadyNow(), kRecentFaultS);
    if (!summary.empty())
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, summary);
    else if (!lost_.empty())
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "camera(s) lost: " + std::to_string(lost_.size()));
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, machine_->communicationActive() ? "communication on" : "communication off");
    status.add("communication", machine_->communicationActive() ? "on: " + machine_->engagedPerson() : "off");
    for (const auto& rx : people_rx_)
    {
      const auto c = rx->counts();
      status.add(rx->topic() + " telegrams accepted", std::to_string(c.accepted));
      status.add(rx->topic() + " telegrams rejected", std::to_string(c.rejected));
    }
    status.add("command telegrams (" + command_telegram_.topic() + ")", command_telegram_.status());
    cell_model::addInputFaults(status, faults_);
  }

  std::mutex mutex_;  // guards everything below
  std::unique_ptr<GestureMachine> machine_;
  double max_age_s_ = 0.5;
  std::map<std::string, ros::SteadyTime> last_steady_;
  std::map<std::string, ros::Time> last_stamp_;
  std::map<std::string, cell_model::StampCheck> stamps_;
  std::set<std::string> lost_;
  cell_model::InputFaults faults_;
  ros::Publisher command_pub_, state_pub_;
  safety_channel::TelegramPublisher<cell_msgs::SafetyCommand> command_telegram_;
  std::vector<std::unique_ptr<safety_channel::TelegramSubscriber<cell_msgs::PersonArray>>> people_rx_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::SteadyTimer watchdog_, diagnostics_timer_;
};

}  // namespace gesture_tracking

PLUGINLIB_EXPORT_CLASS(gesture_tracking::GestureCommanderNodelet, nodelet::Nodelet)
