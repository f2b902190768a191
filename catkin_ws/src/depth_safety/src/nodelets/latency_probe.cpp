// LatencyProbe (a measuring tool, not part of the safety path): the time from a depth frame's
// arrival in the manager to the first fused distance that uses it, in steady (wall) time, per
// camera, after ~warmup_s (1 s of data time) from the first frame. Load it into the same manager as the pipeline so that it sees the frame when the
// pipeline does (intra-process, zero-copy).
//
// Subscribes: <camera>/depth/image_raw for each of ~cameras, depth_safety/distance.
// Publishes:  nothing; logs median, p95, p99 and max every ~report_period_s and at shutdown, and
//             writes them to ~output_file (YAML) at shutdown when that is set.
// Times are steady (the wall clock can step); no exception leaves a callback.
#include <ros/ros.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/FusedDistance.h>
#include <sensor_msgs/Image.h>

#include "nodelet_common.h"
#include "safety_channel/ros_params.h"

#include <algorithm>
#include <cstring>
#include <boost/function.hpp>
#include <fstream>
#include <map>
#include <mutex>

namespace depth_safety
{

class LatencyProbe : public nodelet::Nodelet
{
public:
  ~LatencyProbe() override
  {
    std::lock_guard<std::mutex> lock(mutex_);
    report(true);
  }

private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try
    {
      safety_channel::refuseUnknownParameters(pnh, getName(), { "cameras", "output_file", "warmup_s", "report_period_s" });
    }
    catch (const std::invalid_argument& e)
    {
      failStartup(getName(), e.what());
    }
    cameras_ = { "kinect_inner_left", "kinect_inner_right" };
    pnh.param("cameras", cameras_, cameras_);
    pnh.param<std::string>("output_file", output_file_, "");
    pnh.param("warmup_s", warmup_s_, 1.0);
    double period = 5.0;
    pnh.param("report_period_s", period, period);
    for (std::size_t i = 0; i < cameras_.size(); ++i)
    {
      boost::function<void(const sensor_msgs::ImageConstPtr&)> cb = [this, i](const sensor_msgs::ImageConstPtr& m) {
        guarded("latency probe", "frame", [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          // The first frames meet cold caches, the first shader compilations and the first
          // background renders: they are not counted.
          if (first_stamp_s_ < 0.0)
            first_stamp_s_ = m->header.stamp.toSec();
          if (m->header.stamp.toSec() < first_stamp_s_ + warmup_s_)
            return;
          arrivals_[{ i, m->header.stamp.toNSec() }] = steadyNow();
          while (arrivals_.size() > 200)
            arrivals_.erase(arrivals_.begin());
        });
      };
      subs_.push_back(nh.subscribe<sensor_msgs::Image>(cameras_[i] + "/depth/image_raw", 5, cb));
      // Stage by stage, for the breakdown.
      for (const std::string stage : { "/robot_depth/image", "/filtered_depth/image" })
      {
        boost::function<void(const sensor_msgs::ImageConstPtr&)> scb = [this, i, stage](const sensor_msgs::ImageConstPtr& m) {
          guarded("latency probe", "stage", [&] { stage_(stage, i, m->header.stamp.toNSec()); });
        };
        subs_.push_back(nh.subscribe<sensor_msgs::Image>(cameras_[i] + stage, 5, scb));
      }
      boost::function<void(const cell_msgs::CameraDistanceConstPtr&)> dcb = [this, i](const cell_msgs::CameraDistanceConstPtr& m) {
        guarded("latency probe", "distance", [&] {
          if (m->source == cell_msgs::CameraDistance::SOURCE_FRAME)
            stage_("/distance", i, m->header.stamp.toNSec());
        });
      };
      subs_.push_back(nh.subscribe<cell_msgs::CameraDistance>(cameras_[i] + "/distance", 50, dcb));
    }
    boost::function<void(const cell_msgs::FusedDistanceConstPtr&)> fcb = [this](const cell_msgs::FusedDistanceConstPtr& m) {
      guarded("latency probe", "fused distance", [&] { onFused(m); });
    };
    subs_.push_back(nh.subscribe<cell_msgs::FusedDistance>("depth_safety/distance", 100, fcb));
    timer_ = nh.createSteadyTimer(ros::WallDuration(period), [this](const ros::SteadyTimerEvent&) {
      guarded("latency probe", "report", [&] {
        std::lock_guard<std::mutex> lock(mutex_);
        report(false);
      });
    });
  }

  void stage_(const std::string& stage, std::size_t camera, std::uint64_t stamp)
  {
    const double now = steadyNow();
    std::lock_guard<std::mutex> lock(mutex_);
    const auto a = arrivals_.find({ camera, stamp });
    if (a != arrivals_.end())
      stages_ms_[stage].push_back((now - a->second) * 1e3);
  }

  void onFused(const cell_msgs::FusedDistanceConstPtr& m)
  {
    const double now = steadyNow();
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t c = 0; c < m->cameras.size() && c < m->camera_frame_stamps.size() && c < m->camera_used.size(); ++c)
    {
      const auto it = std::find(cameras_.begin(), cameras_.end(), m->cameras[c]);
      if (it == cameras_.end() || !m->camera_used[c])
        continue;
      const auto key = std::make_pair(static_cast<std::size_t>(it - cameras_.begin()), m->camera_frame_stamps[c].toNSec());
      const auto a = arrivals_.find(key);
      if (a == arrivals_.end())
        continue;  // already counted, or never seen
      latencies_ms_.push_back((now - a->second) * 1e3);
      arrivals_.erase(a);
    }
  }

  /// Median, p95, p99 and max of `values` (ms), nearest rank.
  struct Figures
  {
    std::size_t n = 0;
    double median = 0, p95 = 0, p99 = 0, max = 0;
  };
  static Figures figures(std::vector<double> v)
  {
    Figures f;
    if (v.empty())
      return f;
    std::sort(v.begin(), v.end());
    const auto q = [&](double p) { return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))]; };
    f.n = v.size();
    f.median = q(0.5);
    f.p95 = q(0.95);
    f.p99 = q(0.99);
    f.max = v.back();
    return f;
  }

  void report(bool final)
  {
    if (latencies_ms_.empty())
      return;
    const Figures total = figures(latencies_ms_);
    char line[256];
    std::snprintf(line, sizeof(line), "frame arrival -> fused distance: %zu frames, median %.2f ms, p95 %.2f ms, p99 %.2f ms, max %.2f ms",
                  total.n, total.median, total.p95, total.p99, total.max);
    std::string breakdown;
    for (const auto& [stage, values] : stages_ms_)
    {
      const Figures f = figures(values);
      char b[160];
      std::snprintf(b, sizeof(b), "; %s median %.2f p95 %.2f p99 %.2f max %.2f", stage.c_str(), f.median, f.p95, f.p99, f.max);
      breakdown += b;
    }
    if (final)
      std::fprintf(stderr, "latency_probe: %s (stages after arrival%s)\n", line, breakdown.c_str());
    else
      NODELET_INFO("%s", line);
    if (final && !output_file_.empty())
    {
      std::ofstream out(output_file_);
      out << "frames: " << total.n << "\nmedian_ms: " << total.median << "\np95_ms: " << total.p95 << "\np99_ms: " << total.p99
          << "\nmax_ms: " << total.max << "\nstages:\n";
      for (const auto& [stage, values] : stages_ms_)
      {
        const Figures f = figures(values);
        out << "  " << stage << ": {frames: " << f.n << ", median_ms: " << f.median << ", p95_ms: " << f.p95
            << ", p99_ms: " << f.p99 << ", max_ms: " << f.max << "}\n";
      }
    }
  }

  std::vector<std::string> cameras_;
  std::string output_file_;
  double warmup_s_ = 1.0, first_stamp_s_ = -1.0;  // data time (s)
  std::vector<ros::Subscriber> subs_;
  ros::SteadyTimer timer_;
  std::mutex mutex_;
  std::map<std::pair<std::size_t, std::uint64_t>, double> arrivals_;
  std::vector<double> latencies_ms_;
  std::map<std::string, std::vector<double>> stages_ms_;
};

}  // namespace depth_safety

PLUGINLIB_EXPORT_CLASS(depth_safety::LatencyProbe, nodelet::Nodelet)
