// A TF listener for the safety pipeline that no /tf message can crash: tf2_ros::TransformListener
// hands every transform to tf2::BufferCore, whose cache computes stamp + cache time and throws
// std::runtime_error ("Time is out of dual 32-bit range") for a stamp near the end of ros::Time,
// on the listener's own thread, where nothing catches it: one such message from anyone on the
// master aborts the whole nodelet manager (test/fuzz_inputs.test found it). This one takes /tf and
// /tf_static the same way (a dedicated callback thread, the buffer cleared when the clock jumps
// back) but drops a transform stamped more than max_future_s ahead of the clock or with a
// non-finite value, and catches whatever the buffer throws; each drop is counted and logged
// (throttled). A dropped transform is missing data: the consumers' TF look-ups then fail, which
// they treat as a fault.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

namespace safety_channel
{

class CheckedTransformListener
{
public:
  explicit CheckedTransformListener(tf2_ros::Buffer& buffer, double max_future_s = 10.0)
    : buffer_(buffer), max_future_s_(max_future_s), nh_()
  {
    nh_.setCallbackQueue(&queue_);
    tf_sub_ = nh_.subscribe<tf2_msgs::TFMessage>(
        "/tf", 100, boost::function<void(const ros::MessageEvent<tf2_msgs::TFMessage const>&)>(
                        [this](const ros::MessageEvent<tf2_msgs::TFMessage const>& e) { onTf(e, false); }));
    static_sub_ = nh_.subscribe<tf2_msgs::TFMessage>(
        "/tf_static", 100, boost::function<void(const ros::MessageEvent<tf2_msgs::TFMessage const>&)>(
                               [this](const ros::MessageEvent<tf2_msgs::TFMessage const>& e) { onTf(e, true); }));
    spinner_ = std::make_unique<ros::AsyncSpinner>(1, &queue_);
    spinner_->start();
    // As tf2_ros::TransformListener does with its thread: without it the buffer refuses every
    // look-up with a timeout at once ("Do not call canTransform or lookupTransform with a
    // timeout unless you are using another thread", logged at each call).
    buffer_.setUsingDedicatedThread(true);
  }
  ~CheckedTransformListener()
  {
    spinner_->stop();
    tf_sub_.shutdown();
    static_sub_.shutdown();
  }

  /// Transforms dropped so far (out of range, not finite, or refused by the buffer).
  std::uint64_t dropped() const { return dropped_; }

  /// Why a transform would be dropped ("" when it would be taken): a stamp the cache could not
  /// add its storage time to, one more than max_future_s ahead of `now` (not for static
  /// transforms, and not before the clock has started: `now` zero), or a translation or rotation
  /// that is not finite.
  static std::string problem(const geometry_msgs::TransformStamped& t, const ros::Time& now, double max_future_s, bool is_static)
  {
    const double stamp = t.header.stamp.toSec();
    if (t.header.stamp.sec > 0xffffffffu - 3600u)
      return "stamp " + std::to_string(stamp) + " s is at the end of the time range";
    if (!is_static && !now.isZero() && stamp > now.toSec() + max_future_s)
      return "stamp " + std::to_string(stamp) + " s is more than " + std::to_string(max_future_s) + " s ahead of the clock";
    const auto& p = t.transform.translation;
    const auto& q = t.transform.rotation;
    for (const double v : { p.x, p.y, p.z, q.x, q.y, q.z, q.w })
      if (!std::isfinite(v))
        return "a value is not finite";
    return "";
  }

private:
  void onTf(const ros::MessageEvent<tf2_msgs::TFMessage const>& event, bool is_static)
  {
    try
    {
      const ros::Time now = ros::Time::now();
      if (!is_static && last_update_ > ros::Time(1.0) && now < last_update_ - ros::Duration(0.5))
      {
        ROS_WARN("TF: the clock jumped back by %.3f s: the TF buffer is cleared", (last_update_ - now).toSec());
        buffer_.clear();
      }
      last_update_ = now;
      const std::string authority = event.getPublisherName();
      for (const auto& t : event.getMessage()->transforms)
      {
        const std::string why = problem(t, now, max_future_s_, is_static);
        if (!why.empty())
        {
          ++dropped_;
          ROS_ERROR_THROTTLE(1.0, "TF: transform %s -> %s from %s dropped: %s", t.header.frame_id.c_str(), t.child_frame_id.c_str(),
                             authority.c_str(), why.c_str());
          continue;
        }
        try
        {
          buffer_.setTransform(t, authority, is_static);
        }
        catch (const std::exception& e)
        {
          ++dropped_;
          ROS_ERROR_THROTTLE(1.0, "TF: transform %s -> %s from %s dropped: %s", t.header.frame_id.c_str(), t.child_frame_id.c_str(),
                             authority.c_str(), e.what());
        }
      }
    }
    catch (const std::exception& e)
    {
      ROS_ERROR_THROTTLE(1.0, "TF: message dropped: %s", e.what());
    }
  }

  tf2_ros::Buffer& buffer_;
  const double max_future_s_;
  ros::CallbackQueue queue_;
  ros::NodeHandle nh_;
  ros::Subscriber tf_sub_, static_sub_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::Time last_update_;
  std::atomic<std::uint64_t> dropped_{ 0 };
};

/// The process's one TF buffer with its checked listener: every nodelet of a manager that takes
/// it shares one /tf subscription, one listener thread and one cache instead of one each.
class SharedTransforms
{
public:
  /// The process's instance, made by the first caller; it lasts while someone holds it (the
  /// nodelets keep it as a member) and is made anew after the last one let it go. Lives in
  /// libsafety_channel_ros, so that there is one per process whichever plugin library asks.
  static std::shared_ptr<SharedTransforms> get();

  tf2_ros::Buffer& buffer() { return buffer_; }
  /// Transforms the listener dropped so far.
  std::uint64_t dropped() const { return listener_.dropped(); }

  SharedTransforms() : listener_(buffer_) {}
  SharedTransforms(const SharedTransforms&) = delete;
  SharedTransforms& operator=(const SharedTransforms&) = delete;

private:
  tf2_ros::Buffer buffer_;
  CheckedTransformListener listener_;  // declared after the buffer: stopped before it goes
};

}  // namespace safety_channel
