// GestureTracker: the people in front of one outer camera's door, a thin layer over
// gesture_tracking::PeopleTracker.
//
// Subscribes: <camera>/depth/image_raw (16UC1 or 32FC1, REP 118), <camera>/depth/camera_info,
//             TF from `cell` to the image's frame.
// Publishes:  /gestures/<camera>/people (cell_msgs/PersonArray, frame `cell`, the image's stamp)
//             for every frame, also when nobody is there, so that a silent camera shows;
//             /gestures/<camera>/markers (visualization_msgs/MarkerArray: joints, bones, hands
//             green open / red closed / grey unknown).
// Parameters: ~camera (required), ~config_file (config/gesture_tracking.yaml, required).
// A bad configuration refuses to start, naming the parameter or key; a malformed image is
// dropped with a throttled error (the commander's watchdog then sees the camera as lost).
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <cell_msgs/PersonArray.h>
#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <memory>
#include <mutex>
#include <optional>

#include "nodelet_start.h"

namespace gesture_tracking
{

namespace
{

std::uint8_t handMessage(HandState s)
{
  return s == HandState::Open     ? cell_msgs::PersonState::HAND_OPEN
         : s == HandState::Closed ? cell_msgs::PersonState::HAND_CLOSED
                                  : cell_msgs::PersonState::HAND_UNKNOWN;
}

}  // namespace

class GestureTrackerNodelet : public nodelet::Nodelet
{
  [[noreturn]] void fail(const std::string& why) { refuseToStart(getName(), why); }

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    if (!pnh.getParam("camera", camera_) || camera_.empty())
      fail("parameter ~camera is required");
    try
    {
      config_ = loadConfigParam(pnh, getName()).forCamera(camera_);
    }
    catch (const std::invalid_argument& e)
    {
      fail(std::string("parameter ~camera: ") + e.what());
    }
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
    people_pub_ = nh.advertise<cell_msgs::PersonArray>("/gestures/" + camera_ + "/people", 5);
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/gestures/" + camera_ + "/markers", 2);
    info_sub_ = nh.subscribe(camera_ + "/depth/camera_info", 2, &GestureTrackerNodelet::onInfo, this);
    image_sub_ = nh.subscribe(camera_ + "/depth/image_raw", 2, &GestureTrackerNodelet::onImage, this);
    NODELET_INFO("gesture tracker on %s", camera_.c_str());
  }

  void onInfo(const sensor_msgs::CameraInfoConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (tracker_ || m->width == 0 || m->height == 0 || !(m->K[0] > 0.0) || !(m->K[4] > 0.0))
      return;
    camera_model_.width = static_cast<int>(m->width);
    camera_model_.height = static_cast<int>(m->height);
    camera_model_.fx = m->K[0];
    camera_model_.fy = m->K[4];
    camera_model_.cx = m->K[2];
    camera_model_.cy = m->K[5];
    have_info_ = true;
  }

  void onImage(const sensor_msgs::ImageConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!have_info_)
    {
      NODELET_WARN_THROTTLE(2.0, "%s: no camera_info yet: frames dropped", camera_.c_str());
      return;
    }
    geometry_msgs::TransformStamped pose;
    try
    {
      pose = tf_buffer_->lookupTransform("cell", m->header.frame_id, m->header.stamp, ros::Duration(0.05));
    }
    catch (const tf2::TransformException& e)
    {
      NODELET_ERROR_THROTTLE(2.0, "%s: no pose for frame '%s': %s", camera_.c_str(), m->header.frame_id.c_str(), e.what());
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
      NODELET_ERROR_THROTTLE(2.0, "%s: frame dropped: %s", camera_.c_str(), e.what());
      return;
    }
    publish(m->header.stamp, people);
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

  std::string camera_;
  TrackerConfig config_;
  std::mutex mutex_;
  DepthCamera camera_model_;
  bool have_info_ = false;
  std::optional<PeopleTracker> tracker_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher people_pub_, markers_pub_;
  ros::Subscriber info_sub_, image_sub_;
};

}  // namespace gesture_tracking

PLUGINLIB_EXPORT_CLASS(gesture_tracking::GestureTrackerNodelet, nodelet::Nodelet)
