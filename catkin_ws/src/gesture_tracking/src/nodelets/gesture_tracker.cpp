// GestureTracker: the people in front of one outer camera's door, a thin layer over
// gesture_tracking::PeopleTracker.
//
// Subscribes: <camera>/depth/image_raw (16UC1 or 32FC1, REP 118), <camera>/depth/camera_info,
//             TF from `cell` to the image's frame.
// Publishes:  /gestures/<camera>/people (cell_msgs/PersonArray, frame `cell`, the image's stamp)
//             for every frame, also when nobody is there, so that a silent camera shows; each
//             also as a telegram of the black channel (safety_channel) on
//             /gestures/<camera>/people_telegram to ~telegram_receiver (/gesture_commander): only
//             those become commands, the plain topic is for display and tests;
//             /gestures/<camera>/markers (visualization_msgs/MarkerArray: joints, bones, hands
//             green open / red closed / grey unknown); /diagnostics.
// Parameters: ~camera (required), ~config_file (config/gesture_tracking.yaml, required), ~key_file
//             (the cell's key, required), ~telegram_receiver, ~optical_frame
//             (<camera>_depth_optical_frame), ~max_future_stamp_s (0.1).
// A bad configuration refuses to start, naming the parameter or key. Every input is checked
// first (cell_model/input_checks.h): camera_info a usable pinhole camera in the optical frame
// (and the one the tracker was made with), the image readable, of that size, in that frame, its
// stamp not more than ~max_future_stamp_s ahead of the clock and not going back. A rejected
// input is counted in /diagnostics with its reason and a throttled error; nothing is published
// for a rejected frame (never "nobody there": the commander's watchdog loses the camera). No
// exception leaves a callback.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <cell_msgs/PersonArray.h>
#include <cv_bridge/cv_bridge.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <safety_channel/ros_channel.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include "safety_channel/ros_node.h"
#include "safety_channel/ros_camera.h"
#include "safety_channel/checked_tf_listener.h"
#include <visualization_msgs/MarkerArray.h>

#include <memory>
#include <mutex>
#include <optional>

#include "cell_model/input_checks.h"
#include "nodelet_start.h"
#include "safety_channel/ros_params.h"

namespace gesture_tracking
{

namespace
{

using safety_channel::kRecentFaultS;
using safety_channel::steadyNow;

std::uint8_t handMessage(HandState s)
{
  return s == HandState::Open     ? cell_msgs::PersonState::HAND_OPEN
         : s == HandState::Closed ? cell_msgs::PersonState::HAND_CLOSED
                                  : cell_msgs::PersonState::HAND_UNKNOWN;
}

}  // namespace

class GestureTrackerNodelet : public nodelet::Nodelet
{
  [[noreturn]] void fail(const std::string& why) { failStartup(getName(), why); }

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    std::string receiver = "/gesture_commander";
    double max_future = 0.1;
    try
    {
      // Every key strictly: a misspelt one refuses to start, naming it.
      cell_model::ConfigReader r = safety_channel::privateConfig(pnh, getName());
      r.allow("config_file");  // parsed strictly by parseGestureTrackingConfig
      r.allow("key_file");
      r.require("camera", camera_);
      r.check(!camera_.empty(), "parameter ~camera is required");
      optical_frame_ = camera_ + "_depth_optical_frame";
      r.getNonEmpty("optical_frame", optical_frame_);
      r.getNonEmpty("telegram_receiver", receiver);
      r.get("max_future_stamp_s", max_future, cell_model::Range::leftOpen(0.0, 1.0));
      safety_channel::finishConfig(r);
    }
    catch (const std::invalid_argument& e)
    {
      fail(e.what());
    }
    try
    {
      config_ = loadConfigParam(pnh, getName()).forCamera(camera_);
    }
    catch (const std::invalid_argument& e)
    {
      fail(std::string("parameter ~camera: ") + e.what());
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
    // A frame older than the one before is a fault (the next one is taken afresh).
    image_stamps_ = cell_model::StampCheck(max_future, 0.0);
    info_stamps_ = cell_model::StampCheck(max_future);
    faults_ = cell_model::InputFaults({ kImage, kInfo });
    tf_ = safety_channel::SharedTransforms::get();
    people_pub_ = nh.advertise<cell_msgs::PersonArray>("/gestures/" + camera_ + "/people", 5);
    people_telegram_.start(nh, "/gestures/" + camera_ + "/people_telegram", getName(), key, receiver);
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/gestures/" + camera_ + "/markers", 2);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());  // statuses under this nodelet's name, not the manager's
    updater_->setHardwareID(camera_);
    updater_->add(camera_ + " gesture tracker", this, &GestureTrackerNodelet::diagnose);
    diagnostics_timer_ = nh.createSteadyTimer(ros::WallDuration(1.0), [this](const ros::SteadyTimerEvent&) {
      guarded("diagnostics", [this] { updater_->force_update(); });
    });
    info_sub_ = nh.subscribe(camera_ + "/depth/camera_info", 2, &GestureTrackerNodelet::onInfo, this);
    image_sub_ = nh.subscribe(camera_ + "/depth/image_raw", 2, &GestureTrackerNodelet::onImage, this);
    NODELET_INFO("gesture tracker on %s", camera_.c_str());
  }

  // Runs a callback's body; what it throws is counted for `input` and logged, never passed to
  // the manager. Takes mutex_ only to count.
  template <class F>
  void guarded(const char* input, F&& body)
  {
    try
    {
      body();
    }
    catch (const std::exception& e)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(input, std::string("callback failed: ") + e.what());
    }
    catch (...)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reject(input, "callback failed: unknown exception");
    }
  }

  // A rejected input: counted and logged (throttled). Caller holds mutex_.
  void reject(const char* input, const std::string& why)
  {
    faults_.reject(input, why, steadyNow());
    NODELET_ERROR_THROTTLE(2.0, "%s: %s rejected: %s", camera_.c_str(), input, why.c_str());
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string summary = faults_.recentSummary(steadyNow(), kRecentFaultS);
    if (!summary.empty())
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, summary);
    else if (!people_telegram_.ready())
      status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "people telegrams: " + people_telegram_.status());
    else if (!tracker_)
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, have_info_ ? "no frame yet" : "no camera_info yet");
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "tracking");
    status.add("people telegrams (" + people_telegram_.topic() + ")", people_telegram_.status());
    cell_model::addInputFaults(status, faults_);
  }

  void onInfo(const sensor_msgs::CameraInfoConstPtr& m)
  {
    guarded(kInfo, [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      cell_model::PinholeIntrinsics camera;
      std::string problem = safety_channel::cameraModelOf(*m, camera);
      if (problem.empty())
        problem = cell_model::checkFrame(m->header.frame_id, optical_frame_);
      if (problem.empty())
        problem = info_stamps_.check(m->header.stamp.toSec(), ros::Time::now().toSec());
      // The tracker (its background model) is made for one camera: another one is a fault.
      if (problem.empty() && tracker_ && camera != static_cast<const cell_model::PinholeIntrinsics&>(camera_model_))
        problem = "camera_info differs from the one the tracker was made with";
      if (!problem.empty())
      {
        reject(kInfo, problem);
        return;
      }
      faults_.accept(kInfo);
      if (tracker_)
        return;
      camera_model_ = cell_model::withIntrinsics(camera, camera_model_);
      have_info_ = true;
    });
  }

  void onImage(const sensor_msgs::ImageConstPtr& m)
  {
    guarded(kImage, [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!have_info_)
      {
        reject(kImage, "no camera_info yet: frame dropped");
        return;
      }
      std::string problem = cell_model::checkImage(cell_model::imageLayout(*m));
      if (problem.empty() &&
          (static_cast<int>(m->width) != camera_model_.width || static_cast<int>(m->height) != camera_model_.height))
        problem = "image of " + std::to_string(m->width) + "x" + std::to_string(m->height) + ", camera_info " +
                  std::to_string(camera_model_.width) + "x" + std::to_string(camera_model_.height);
      if (problem.empty())
        problem = cell_model::checkFrame(m->header.frame_id, optical_frame_);
      if (problem.empty())
        problem = image_stamps_.check(m->header.stamp.toSec(), ros::Time::now().toSec());
      if (!problem.empty())
      {
        reject(kImage, problem);
        return;
      }
      geometry_msgs::TransformStamped pose;
      try
      {
        pose = tf_->buffer().lookupTransform("cell", optical_frame_, m->header.stamp, ros::Duration(0.05));
      }
      catch (const tf2::TransformException& e)
      {
        reject(kImage, "no pose for frame '" + optical_frame_ + "': " + e.what());
        return;
      }
      if (!tracker_)
      {
        camera_model_.cell_T_optical = tf2::transformToEigen(pose);
        tracker_.emplace(config_, camera_model_);
      }
      tracker_->setCameraPose(tf2::transformToEigen(pose));
      cv_bridge::CvImageConstPtr image;
      std::vector<TrackedPerson> people;
      try
      {
        image = cv_bridge::toCvShare(m);
        people = tracker_->update(image->image, m->header.stamp.toSec());
      }
      catch (const std::exception& e)
      {
        reject(kImage, std::string("frame dropped: ") + e.what());
        return;
      }
      faults_.accept(kImage);
      publish(m->header.stamp, people);
    });
  }

  void publish(const ros::Time& stamp, const std::vector<TrackedPerson>& people)
  {
    auto out = boost::make_shared<cell_msgs::PersonArray>();
    out->header.stamp = stamp;
    out->header.frame_id = "cell";
    auto markers = boost::make_shared<visualization_msgs::MarkerArray>();
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    markers->markers.push_back(clear);
    for (const TrackedPerson& p : people)
    {
      const SkeletonEstimate& s = p.skeleton;
      cell_msgs::PersonState m;
      m.name = camera_ + "/" + std::to_string(p.id);
      m.position.x = s.floor_xy.x();
      m.position.y = s.floor_xy.y();
      m.heading_rad = s.heading_rad;
      m.inside_cabin = false;
      const bool raised = s.left.raised || s.right.raised;
      m.activity = raised ? "hands_raised" : s.sitting ? "sitting" : "standing";
      for (std::size_t j = 0; j < s.joints.size(); ++j)
        if (s.estimated[j])
        {
          m.joint_names.push_back(human_model::jointName(static_cast<human_model::Joint>(j)));
          m.joints.push_back(tf2::toMsg(s.joints[j]));
          m.joint_confidences.push_back(s.confidence[j]);
        }
      m.left_hand = handMessage(s.left.state);
      m.right_hand = handMessage(s.right.state);
      m.left_hand_confidence = s.left.confidence;
      m.right_hand_confidence = s.right.confidence;
      m.left_hand_raised = s.left.raised;
      m.right_hand_raised = s.right.raised;
      out->people.push_back(m);
      addMarkers(*markers, stamp, p);
    }
    // The telegram first: publishing `out` hands it to the subscribers.
    if (!people_telegram_.publish(*out))
      NODELET_WARN_THROTTLE(10.0, "%s: people telegram not sent: %s", camera_.c_str(), people_telegram_.status().c_str());
    people_pub_.publish(out);  // the last use of out
    markers_pub_.publish(markers);
  }

  void addMarkers(visualization_msgs::MarkerArray& array, const ros::Time& stamp, const TrackedPerson& p) const
  {
    using human_model::Joint;
    const SkeletonEstimate& s = p.skeleton;
    auto at = [&](Joint j) { return tf2::toMsg(s.joints[static_cast<std::size_t>(j)]); };
    visualization_msgs::Marker bones;
    bones.header.stamp = stamp;
    bones.header.frame_id = "cell";
    bones.ns = camera_ + "/bones";
    bones.id = p.id;
    bones.type = visualization_msgs::Marker::LINE_LIST;
    bones.pose.orientation.w = 1.0;
    bones.scale.x = 0.02;
    bones.color.r = bones.color.g = bones.color.b = 0.9f;
    bones.color.a = 1.0f;
    const Joint pairs[][2] = { { Joint::Head, Joint::Neck },           { Joint::Neck, Joint::SpineMid },
                               { Joint::SpineMid, Joint::Pelvis },     { Joint::Pelvis, Joint::HipLeft },
                               { Joint::Pelvis, Joint::HipRight },     { Joint::Neck, Joint::ShoulderLeft },
                               { Joint::Neck, Joint::ShoulderRight },  { Joint::ShoulderLeft, Joint::ElbowLeft },
                               { Joint::ShoulderRight, Joint::ElbowRight }, { Joint::ElbowLeft, Joint::WristLeft },
                               { Joint::ElbowRight, Joint::WristRight },    { Joint::WristLeft, Joint::HandLeft },
                               { Joint::WristRight, Joint::HandRight } };
    for (const auto& pair : pairs)
    {
      bones.points.push_back(at(pair[0]));
      bones.points.push_back(at(pair[1]));
    }
    array.markers.push_back(bones);
    for (int side = 0; side < 2; ++side)
    {
      const HandEstimate& h = side == 0 ? s.left : s.right;
      visualization_msgs::Marker hand;
      hand.header = bones.header;
      hand.ns = camera_ + "/hands";
      hand.id = 2 * p.id + side;
      hand.type = visualization_msgs::Marker::SPHERE;
      hand.pose.position = at(side == 0 ? Joint::HandLeft : Joint::HandRight);
      hand.pose.orientation.w = 1.0;
      hand.scale.x = hand.scale.y = hand.scale.z = 0.12;
      hand.color.a = 0.9f;
      hand.color.r = h.state == HandState::Closed ? 1.0f : h.state == HandState::Open ? 0.0f : 0.5f;
      hand.color.g = h.state == HandState::Open ? 1.0f : 0.5f * (h.state == HandState::Unknown);
      hand.color.b = h.state == HandState::Unknown ? 0.5f : 0.0f;
      array.markers.push_back(hand);
    }
  }

  static constexpr const char* kImage = "depth/image_raw";
  static constexpr const char* kInfo = "depth/camera_info";

  std::string camera_, optical_frame_;
  TrackerConfig config_;
  std::mutex mutex_;  // guards everything below
  DepthCamera camera_model_;
  bool have_info_ = false;
  std::optional<PeopleTracker> tracker_;
  std::shared_ptr<safety_channel::SharedTransforms> tf_;  // the process's one (checked: no /tf message can crash the manager)
  ros::Publisher people_pub_, markers_pub_;
  safety_channel::TelegramPublisher<cell_msgs::PersonArray> people_telegram_;
  ros::Subscriber info_sub_, image_sub_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::SteadyTimer diagnostics_timer_;
  cell_model::StampCheck image_stamps_, info_stamps_;
  cell_model::InputFaults faults_;
};

}  // namespace gesture_tracking

PLUGINLIB_EXPORT_CLASS(gesture_tracking::GestureTrackerNodelet, nodelet::Nodelet)
