// cell_sim/FramePlayer: a bag recorded with cell.launch record:= played into the manager it runs
// in, in place of the sensors and the simulator: every message at its stamp's time (real time
// times ~rate), in the order of the stamps (cell_sim::StampOrder), on /clock. Depth images,
// camera infos, joint states and scans are published as the typed messages the bag holds, so the
// nodelets of the same manager take them without a copy; other types pass as they were recorded.
//
// Parameters (unknown keys refuse to start, naming them):
//   ~bag (string, required)          the bag, an absolute path
//   ~rate (double, 1.0)              playback speed
//   ~start_delay_s (double, 4.0)     wall seconds from loading to the first message (the pipeline starts)
//   ~order_window_s (double, 0.3)    how far a stamp may lie behind its place in the bag
//   ~frame_delay_s (double, 0)       images and camera infos come this long after their stamps
//                                    (a camera's frame reaches the computer after its exposure;
//                                    the rest at their stamps)
//   ~recorded_topics (string list)   topics that are outputs of the recorded run: published under
//                                    ~recorded_prefix instead, beside what this run makes of them
//   ~recorded_prefix (string, /recorded)
//   ~exit_at_end (bool, true)        shut the manager down once everything has been played
// Publishes: the bag's topics, /clock.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <topic_tools/shape_shifter.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cell_sim/stamp_order.h"
#include "safety_channel/ros_node.h"
#include "safety_channel/ros_params.h"

namespace cell_sim
{

class FramePlayer : public nodelet::Nodelet
{
public:
  ~FramePlayer() override
  {
    running_ = false;
    if (thread_.joinable())
      thread_.join();
  }

private:
  /// One message to send: how to publish it (typed, so that it goes by pointer), and its stamp.
  using Send = std::function<void()>;

  void onInit() override
  {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try
    {
      cell_model::ConfigReader config = safety_channel::privateConfig(pnh, getName());
      config.require("bag", bag_path_);
      config.get("rate", rate_, cell_model::Range::positive());
      config.get("start_delay_s", start_delay_s_, cell_model::Range::closed(0.0, 600.0));
      config.get("order_window_s", window_s_, cell_model::Range::closed(0.0, 10.0));
      config.get("frame_delay_s", frame_delay_s_, cell_model::Range::closed(0.0, 1.0));
      config.get("recorded_topics", recorded_topics_);
      config.get("recorded_prefix", recorded_prefix_);
      config.get("exit_at_end", exit_at_end_);
      config.finish();
      bag_.open(bag_path_, rosbag::bagmode::Read);  // refuses a missing or broken file now
      view_ = std::make_unique<rosbag::View>(bag_);
      advertise();
    }
    catch (const std::exception& e)
    {
      safety_channel::failStartup(getName(), e.what());
    }
    thread_ = std::thread([this] { play(); });
  }

  std::string outputTopic(const std::string& topic) const
  {
    return std::find(recorded_topics_.begin(), recorded_topics_.end(), topic) != recorded_topics_.end()
               ? recorded_prefix_ + topic
               : topic;
  }

  void advertise()
  {
    ros::NodeHandle nh = getNodeHandle();
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    for (const rosbag::ConnectionInfo* c : view_->getConnections())
    {
      if (publishers_.count(c->topic) || c->topic == "/clock")
        continue;
      const std::string topic = outputTopic(c->topic);
      const bool latch = c->topic == "/tf_static";
      ros::Publisher pub;
      if (c->datatype == "sensor_msgs/Image")
        pub = nh.advertise<sensor_msgs::Image>(topic, 10, latch);
      else if (c->datatype == "sensor_msgs/CameraInfo")
        pub = nh.advertise<sensor_msgs::CameraInfo>(topic, 10, latch);
      else if (c->datatype == "sensor_msgs/JointState")
        pub = nh.advertise<sensor_msgs::JointState>(topic, 400, latch);
      else if (c->datatype == "sensor_msgs/LaserScan")
        pub = nh.advertise<sensor_msgs::LaserScan>(topic, 10, latch);
      else
      {
        ros::AdvertiseOptions options(topic, 100, c->md5sum, c->datatype, c->msg_def);
        options.latch = latch;
        pub = nh.advertise(options);
      }
      publishers_[c->topic] = pub;
    }
    NODELET_INFO("frame player: %s: %zu topics, %.1f s, at %.2fx real time from %.1f s after loading", bag_path_.c_str(),
                 publishers_.size(), (view_->getEndTime() - view_->getBeginTime()).toSec(), rate_, start_delay_s_);
  }

  /// The message as its typed self when it is one of the sensors' (stamped by its header), else
  /// as recorded (stamped by the time it was recorded at).
  template <class M>
  bool typed(const rosbag::MessageInstance& m, const ros::Publisher& pub, double& stamp, Send& send, double delay_s = 0.0)
  {
    if (m.getDataType() != ros::message_traits::DataType<M>::value())
      return false;
    boost::shared_ptr<const M> msg = m.instantiate<M>();
    if (!msg)
      return false;
    if (!msg->header.stamp.isZero())
      stamp = msg->header.stamp.toSec() + delay_s;
    send = [pub, msg] { pub.publish(msg); };  // the pointer, never touched again
    return true;
  }

  void play()
  {
    using Clock = std::chrono::steady_clock;
    StampOrder<Send> order(window_s_);
    const auto wall_start = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(start_delay_s_));
    double first_stamp = 0.0, last_clock = -1e300;
    bool started = false;
    std::size_t sent = 0;
    const auto release = [&](bool ended) {
      while (running_ && order.ready(ended))
      {
        auto [stamp, send] = order.pop();
        if (!started)
        {
          first_stamp = stamp;
          started = true;
        }
        std::this_thread::sleep_until(wall_start + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>((stamp - first_stamp) / rate_)));
        if (stamp > last_clock)
        {
          rosgraph_msgs::ClockPtr clock(new rosgraph_msgs::Clock);
          clock->clock.fromSec(stamp);
          clock_pub_.publish(clock);
          last_clock = stamp;
        }
        send();
        ++sent;
      }
    };
    try
    {
      for (const rosbag::MessageInstance& m : *view_)
      {
        if (!running_ || !ros::ok())
          return;
        const auto it = publishers_.find(m.getTopic());
        if (it == publishers_.end())
          continue;  // /clock: this player makes its own
        const ros::Publisher& pub = it->second;
        double stamp = m.getTime().toSec();
        Send send;
        if (!typed<sensor_msgs::Image>(m, pub, stamp, send, frame_delay_s_) &&
            !typed<sensor_msgs::CameraInfo>(m, pub, stamp, send, frame_delay_s_) &&
            !typed<sensor_msgs::JointState>(m, pub, stamp, send) && !typed<sensor_msgs::LaserScan>(m, pub, stamp, send))
        {
          topic_tools::ShapeShifter::ConstPtr raw = m.instantiate<topic_tools::ShapeShifter>();
          send = [pub, raw] { pub.publish(*raw); };
        }
        order.push(m.getTime().toSec(), stamp, std::move(send));
        release(false);
      }
      release(true);
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR("frame player: %s: %s", bag_path_.c_str(), e.what());
    }
    NODELET_INFO("frame player: %zu messages played, %zu out of stamp order (beyond ~order_window_s %.2f s)", sent,
                 order.late(), window_s_);
    if (exit_at_end_ && running_)
    {
      ros::WallDuration(1.0).sleep();  // the last messages' answers
      ros::requestShutdown();
    }
  }

  std::string bag_path_;
  double rate_ = 1.0, start_delay_s_ = 4.0, window_s_ = 0.3, frame_delay_s_ = 0.0;
  std::vector<std::string> recorded_topics_;
  std::string recorded_prefix_ = "/recorded";
  bool exit_at_end_ = true;
  rosbag::Bag bag_;
  std::unique_ptr<rosbag::View> view_;
  std::map<std::string, ros::Publisher> publishers_;
  ros::Publisher clock_pub_;
  std::atomic<bool> running_{ true };
  std::thread thread_;
};

}  // namespace cell_sim

PLUGINLIB_EXPORT_CLASS(cell_sim::FramePlayer, nodelet::Nodelet)
