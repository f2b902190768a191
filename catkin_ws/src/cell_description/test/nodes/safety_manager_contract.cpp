// rostest: the SafetyManager nodelet's graph contract on synthetic inputs (no simulator, wall
// time). Commands count only from the configured publishers (an intruder's are rejected and
// logged), a stale input is a fault at once, every state change reaches safety/events and the
// event log file, and a bad configuration refuses to load naming the parameter.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/CellIO.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/SafetyCommand.h>
#include <cell_msgs/SafetyEvent.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/ScannerZones.h>
#include <nodelet/NodeletLoad.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>

#include <atomic>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace
{

// Feeds the safety manager a healthy, empty cell at the inputs' rates until stopped; each input
// can be switched off.
class Feeder
{
public:
  std::atomic<bool> distance{ true }, scanners{ true }, io{ true }, joints{ true };

  Feeder()
  {
    ros::NodeHandle nh;
    distance_pub_ = nh.advertise<cell_msgs::FusedDistance>("depth_safety/distance", 10);
    scanners_pub_ = nh.advertise<cell_msgs::ScannerZones>("scanner_zones/state", 10);
    io_pub_ = nh.advertise<cell_msgs::CellIO>("cell/io", 10);
    joints_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
    thread_ = std::thread([this] { run(); });
  }
  ~Feeder()
  {
    running_ = false;
    thread_.join();
  }

private:
  void run()
  {
    for (int tick = 0; running_ && ros::ok(); ++tick)  // 200 Hz
    {
      const ros::Time now = ros::Time::now();
      if (joints)
      {
        sensor_msgs::JointStatePtr j(new sensor_msgs::JointState);
        j->header.stamp = now;
        j->name = { "axis_1" };
        j->position = { 0.0 };
        joints_pub_.publish(j);
      }
      if (distance && tick % 4 == 0)
      {
        cell_msgs::FusedDistancePtr d(new cell_msgs::FusedDistance);
        d->header.stamp = now;
        d->valid = true;
        d->distance_m = 1.0;
        d->alpha = 1.0;
        distance_pub_.publish(d);
      }
      if (scanners && tick % 6 == 0)
      {
        cell_msgs::ScannerZonesPtr s(new cell_msgs::ScannerZones);
        s->header.stamp = now;
        s->ok = true;
        s->min_robot_distance_m = -1.0;
        scanners_pub_.publish(s);
      }
      if (io && tick % 10 == 0)
      {
        cell_msgs::CellIOPtr c(new cell_msgs::CellIO);
        c->header.stamp = now;
        c->door_names = { "sliding_door_left" };
        c->door_positions = { 0.0 };
        c->door_closed = { true };
        io_pub_.publish(c);
      }
      ros::WallDuration(0.005).sleep();
    }
  }

  ros::Publisher distance_pub_, scanners_pub_, io_pub_, joints_pub_;
  std::atomic<bool> running_{ true };
  std::thread thread_;
};

struct Recorder
{
  std::mutex mutex;
  std::vector<std::string> states;  // on change
  std::vector<cell_msgs::SafetyEvent> events;
  std::vector<std::string> log_lines;
  ros::Subscriber state_sub, event_sub, rosout_sub;

  Recorder()
  {
    ros::NodeHandle nh;
    state_sub = nh.subscribe<cell_msgs::SafetyState>("safety/state", 100, [this](const cell_msgs::SafetyStateConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      if (states.empty() || states.back() != m->state)
        states.push_back(m->state);
    });
    event_sub = nh.subscribe<cell_msgs::SafetyEvent>("safety/events", 100, [this](const cell_msgs::SafetyEventConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      events.push_back(*m);
    });
    rosout_sub = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [this](const rosgraph_msgs::LogConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      log_lines.push_back(m->msg);
    });
  }

  std::string state()
  {
    std::lock_guard<std::mutex> lock(mutex);
    return states.empty() ? "" : states.back();
  }

  // Waits (wall time) until `done` holds or `seconds` pass.
  bool waitFor(const std::function<bool()>& done, double seconds)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end)
    {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (done())
          return true;
      }
      ros::WallDuration(0.01).sleep();
    }
    std::lock_guard<std::mutex> lock(mutex);
    return done();
  }

  std::string sequence()
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::string s;
    for (const auto& x : states)
      s += x + " ";
    return s;
  }
};

Feeder* feeder = nullptr;
Recorder* recorder = nullptr;

void command(ros::Publisher& pub, std::uint8_t c)
{
  cell_msgs::SafetyCommandPtr m(new cell_msgs::SafetyCommand);
  m->header.stamp = ros::Time::now();
  m->command = c;
  m->source = "safety_manager_contract";
  pub.publish(m);
}

}  // namespace

TEST(SafetyManagerContract, OnlyTheConfiguredPublishersCommand)
{
  Recorder& r = *recorder;
  ASSERT_TRUE(r.waitFor([&] { return !r.states.empty() && r.states.back() == "STOPPED"; }, 15.0))
      << "no STOPPED after the start (motion_at_start false): " << r.sequence();
  // The intruder (rostopic pub, not in command_publishers) sends START_MOTION at 5 Hz.
  ASSERT_TRUE(r.waitFor(
      [&] {
        for (const auto& e : r.events)
          if (e.cause.find("from '/intruder' rejected: not a configured publisher") != std::string::npos)
            return true;
        return false;
      },
      5.0))
      << "the intruder's commands were not rejected in the event log";
  EXPECT_EQ(r.state(), "STOPPED") << "an intruder's start moved the robot: " << r.sequence();
  // This node is a configured publisher: activate communication, then start.
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<cell_msgs::SafetyCommand>("safety/command", 10);
  ASSERT_TRUE(r.waitFor([&] { return pub.getNumSubscribers() > 0; }, 5.0));
  command(pub, cell_msgs::SafetyCommand::START_MOTION);  // without communication: refused
  ros::WallDuration(0.3).sleep();
  EXPECT_EQ(r.state(), "STOPPED") << "a start without communication counted";
  command(pub, cell_msgs::SafetyCommand::ACTIVATE_COMMUNICATION);
  ros::WallDuration(0.1).sleep();
  command(pub, cell_msgs::SafetyCommand::START_MOTION);
  EXPECT_TRUE(r.waitFor([&] { return !r.states.empty() && r.states.back() == "FULL_SPEED"; }, 5.0)) << r.sequence();
}

TEST(SafetyManagerContract, AStaleInputIsAFaultAtOnce)
{
  Recorder& r = *recorder;
  ASSERT_TRUE(r.waitFor([&] { return !r.states.empty() && r.states.back() == "FULL_SPEED"; }, 10.0)) << r.sequence();
  // The fused distance stops: a camera-side fault within its max_age_s (0.15 s steady); nobody
  // inside, so the collaborative cap.
  const ros::WallTime stopped = ros::WallTime::now();
  feeder->distance = false;
  ASSERT_TRUE(r.waitFor([&] { return r.states.back() == "COLLABORATIVE_CAP"; }, 2.0)) << r.sequence();
  EXPECT_LT((ros::WallTime::now() - stopped).toSec(), 0.5);
  feeder->distance = true;
  // Back to full speed once the fault has been gone for fault_clear_s and the climb is done.
  EXPECT_TRUE(r.waitFor([&] { return r.states.back() == "FULL_SPEED"; }, 6.0)) << r.sequence();
  // The scanners stop with the cameras working: a protective stop.
  feeder->scanners = false;
  EXPECT_TRUE(r.waitFor([&] { return r.states.back() == "PROTECTIVE_STOP"; }, 2.0)) << r.sequence();
  feeder->scanners = true;
  EXPECT_TRUE(r.waitFor([&] { return r.states.back() == "FULL_SPEED"; }, 6.0)) << r.sequence();
}

TEST(SafetyManagerContract, EveryStateChangeIsInTheEventLogFile)
{
  std::string path;
  ASSERT_TRUE(ros::param::get("/safety_manager/event_log_file", path));
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  for (const std::string change : { "STARTING -> STOPPED", "-> FULL_SPEED", "FULL_SPEED -> COLLABORATIVE_CAP",
                                    "FULL_SPEED -> PROTECTIVE_STOP", "rejected: not a configured publisher" })
    EXPECT_NE(text.str().find(change), std::string::npos) << "'" << change << "' not in " << path << ":\n" << text.str();
}

TEST(SafetyManagerContract, ABadConfigurationRefusesToLoadNamingTheParameter)
{
  ros::param::set("/bad_safety_manager/d_min_m", 0.3);
  ros::param::set("/bad_safety_manager/d_max_m", 0.25);
  nodelet::NodeletLoad load;
  load.request.name = "/bad_safety_manager";
  load.request.type = "safety_manager/SafetyManager";
  ASSERT_TRUE(ros::service::waitForService("/safety_manager_host/load_nodelet", ros::Duration(10.0)));
  // The manager answers a failed load with a failed call.
  const bool called = ros::service::call("/safety_manager_host/load_nodelet", load);
  EXPECT_FALSE(called && load.response.success) << "a d_min above d_max was accepted";
  Recorder& r = *recorder;
  EXPECT_TRUE(r.waitFor(
      [&] {
        for (const auto& l : r.log_lines)
          if (l.find("d_min_m") != std::string::npos)
            return true;
        return false;
      },
      5.0))
      << "no log message names d_min_m";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "safety_manager_contract");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  Recorder r;
  Feeder f;
  recorder = &r;
  feeder = &f;
  const int result = RUN_ALL_TESTS();
  feeder = nullptr;
  recorder = nullptr;
  return result;
}
