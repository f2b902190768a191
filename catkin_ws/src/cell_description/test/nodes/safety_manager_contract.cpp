// rostest: the SafetyManager nodelet's graph contract on synthetic inputs (no simulator, wall
// time). This node plays the cell's senders on the black channel (the fused distance and the
// scanners' state as telegrams with the cell's key, the cell I/O and joint states plain) and is
// a configured command and request sender.
// - Commands count only from genuine telegrams. With communication active and the robot
//   STOPPED, three attacks that would each start it if they counted leave it STOPPED: (a) a plain
//   safety/command START published under the configured commander's name (rostopic pub as
//   /gesture_commander: a spoofed callerid), (b) START telegrams claiming /gesture_commander,
//   answering the manager's current challenge, fresh and numbered right, but sealed with a
//   random key (a forged check value), (c) replays of this node's own genuine START telegram
//   captured from the topic. The manager's "safety manager channels" diagnostics count the
//   rejected telegrams (and name why), and the event log reports them; the genuine sender still
//   commands afterwards.
// - A stale input is a fault at once.
// - The event log file (in this launch's own fresh data folder, ~data_dir) holds this run's
//   events: one start, no line older than this run, the state changes, the rejections, and the
//   answer to a request carrying a random id and token this test made up.
// - A bad configuration refuses to load naming the parameter.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/CellIO.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/SafetyCommand.h>
#include <cell_msgs/SafetyEvent.h>
#include <cell_msgs/SafetyRequest.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/SafetyTelegram.h>
#include <cell_msgs/ScannerZones.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nodelet/NodeletLoad.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>

#include <atomic>
#include <fstream>
#include <functional>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "safety_request_client.h"  // cell_test::testKey()
#include "safety_channel/ros_channel.h"

namespace
{

std::string firstSender(const std::string& param, const std::string& fallback)
{
  std::vector<std::string> names;
  if (ros::param::get("/safety_manager/" + param, names) && !names.empty())
    return names.front();
  return fallback;
}

// Feeds the safety manager a healthy, empty cell at the inputs' rates until stopped; each input
// can be switched off. The distance and the scanners' state go as telegrams, signed with the
// cell's key under the senders' names the manager is configured with.
class Feeder
{
public:
  std::atomic<bool> distance{ true }, scanners{ true }, io{ true }, joints{ true };

  explicit Feeder(const safety_channel::Key& key)
  {
    ros::NodeHandle nh;
    distance_tx_.start(nh, "depth_safety/distance_telegram", firstSender("distance_senders", "/distance_fusion"), key, "/safety_manager");
    scanners_tx_.start(nh, "scanner_zones/state_telegram", firstSender("scanner_senders", "/scanner_zones"), key, "/safety_manager");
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
        j->name = { "track_joint", "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6" };
        j->position = { 0.0, 1.5708, 0.42, -0.3, 0.0, 1.45, 0.0 };
        joints_pub_.publish(j);
        if (tick % 20 == 0)  // the door PLC, on its own at 10 Hz (merged per name by the safety manager)
        {
          sensor_msgs::JointStatePtr d(new sensor_msgs::JointState);
          d->header.stamp = now;
          d->name = { "sliding_door_left_joint", "sliding_door_right_joint", "hinged_door_left_joint", "hinged_door_right_joint" };
          d->position = { 0.0, 0.0, 0.0, 0.0 };
          joints_pub_.publish(d);
        }
      }
      if (distance && tick % 4 == 0)
      {
        cell_msgs::FusedDistance d;
        d.header.stamp = now;
        d.valid = true;
        d.distance_m = 1.0;
        d.rho_m = 1.5;
        distance_tx_.publish(d);
      }
      if (scanners && tick % 6 == 0)
      {
        cell_msgs::ScannerZones s;
        s.header.stamp = now;
        s.ok = true;
        s.min_robot_distance_m = -1.0;
        scanners_tx_.publish(s);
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

  safety_channel::TelegramPublisher<cell_msgs::FusedDistance> distance_tx_;
  safety_channel::TelegramPublisher<cell_msgs::ScannerZones> scanners_tx_;
  ros::Publisher io_pub_, joints_pub_;
  std::atomic<bool> running_{ true };
  std::thread thread_;
};

struct StateSample
{
  ros::WallTime received;
  std::string state;
  bool communication;
};

struct Recorder
{
  std::mutex mutex;
  std::vector<std::string> states;  // on change
  std::vector<StateSample> all;     // every state message
  cell_msgs::SafetyStateConstPtr last_state;
  std::vector<cell_msgs::SafetyEvent> events;
  std::vector<std::string> log_lines;
  std::vector<std::string> plain_command_callers;  // callerids of plain safety/command messages
  std::vector<cell_msgs::SafetyTelegram> own_telegrams;  // this node's genuine command telegrams, from the topic
  cell_msgs::SafetyChallengeConstPtr challenge;  // the command channel's newest challenge
  long rejected = -1, accepted = -1;  // "safety manager channels": command telegrams
  std::string last_rejection;
  ros::Subscriber state_sub, event_sub, rosout_sub, plain_sub, telegram_sub, challenge_sub, diag_sub;

  Recorder()
  {
    ros::NodeHandle nh;
    state_sub = nh.subscribe<cell_msgs::SafetyState>("safety/state", 100, [this](const cell_msgs::SafetyStateConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      if (states.empty() || states.back() != m->state)
        states.push_back(m->state);
      all.push_back({ ros::WallTime::now(), m->state, m->communication_active != 0 });
      last_state = m;
    });
    event_sub = nh.subscribe<cell_msgs::SafetyEvent>("safety/events", 100, [this](const cell_msgs::SafetyEventConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      events.push_back(*m);
    });
    rosout_sub = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [this](const rosgraph_msgs::LogConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      log_lines.push_back(m->msg);
    });
    // With the message event: its connection header carries the callerid the publisher claims.
    const boost::function<void(const ros::MessageEvent<cell_msgs::SafetyCommand const>&)> on_plain =
        [this](const ros::MessageEvent<cell_msgs::SafetyCommand const>& e) {
          std::lock_guard<std::mutex> lock(mutex);
          plain_command_callers.push_back(e.getPublisherName());
        };
    plain_sub = nh.subscribe<cell_msgs::SafetyCommand>("safety/command", 10, on_plain);
    telegram_sub = nh.subscribe<cell_msgs::SafetyTelegram>("safety/command_telegram", 50, [this](const cell_msgs::SafetyTelegramConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      if (m->sender == ros::this_node::getName())
        own_telegrams.push_back(*m);
    });
    challenge_sub = nh.subscribe<cell_msgs::SafetyChallenge>("safety/command_telegram/challenge", 5, [this](const cell_msgs::SafetyChallengeConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      challenge = m;
    });
    diag_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 50, [this](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& s : m->status)
        if (s.name.find("safety manager channels") != std::string::npos)
          for (const auto& kv : s.values)
          {
            if (kv.key == "command telegrams rejected")
              rejected = std::stol(kv.value);
            else if (kv.key == "command telegrams accepted")
              accepted = std::stol(kv.value);
            else if (kv.key == "command last rejection")
              last_rejection = kv.value;
          }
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

  bool eventStartingWith(const std::string& prefix)
  {
    for (const auto& e : events)
      if (e.cause.compare(0, prefix.size(), prefix) == 0)
        return true;
    return false;
  }

  std::string sequence()
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::string s;
    for (const auto& x : states)
      s += x + " ";
    return s;
  }

  // The states received since `from`, and whether communication was active in all of them.
  std::string statesSince(const ros::WallTime& from, bool* all_communication = nullptr)
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::string s, last;
    bool comm = true;
    for (const auto& x : all)
      if (x.received >= from)
      {
        if (x.state != last)
          s += x.state + " ";
        last = x.state;
        comm = comm && x.communication;
      }
    if (all_communication)
      *all_communication = comm;
    return s;
  }
};

Feeder* feeder = nullptr;
Recorder* recorder = nullptr;
safety_channel::TelegramPublisher<cell_msgs::SafetyCommand>* commander = nullptr;
ros::Publisher* raw_telegrams = nullptr;  // the attacker's: anything on safety/command_telegram

// A genuine command telegram (this node is a configured command sender); true once sent.
bool command(std::uint8_t c)
{
  Recorder& r = *recorder;
  if (!r.waitFor([&] { return commander->ready(); }, 5.0))
    return false;
  cell_msgs::SafetyCommand m;
  m.header.stamp = ros::Time::now();
  m.command = c;
  m.source = "safety_manager_contract";
  return commander->publish(m);
}

// A forged command telegram: everything right (the channel, the manager's current challenge, a
// fresh steady time, number 1.. of a new session, the payload) but the check value, made with a
// random key instead of the cell's. Claims to be from `sender`.
bool forge(std::uint8_t c, const std::string& sender, std::uint64_t session, std::uint64_t sequence)
{
  Recorder& r = *recorder;
  cell_msgs::SafetyChallengeConstPtr challenge;
  if (!r.waitFor([&] { return r.challenge != nullptr; }, 5.0))
    return false;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    challenge = r.challenge;
  }
  static std::mt19937_64 rng{ std::random_device{}() };
  safety_channel::Key wrong_key;
  for (auto& b : wrong_key)
    b = static_cast<std::uint8_t>(rng());
  cell_msgs::SafetyCommand m;
  m.header.stamp = ros::Time::now();
  m.command = c;
  m.source = "forged";
  safety_channel::Telegram t;
  t.channel = challenge->channel;
  t.sender = sender;
  t.session = session;
  t.sequence = sequence;
  t.send_steady_ns = safety_channel::steadyNowNs();
  std::copy(challenge->nonce.begin(), challenge->nonce.end(), t.challenge.begin());
  t.data_stamp_ns = static_cast<std::int64_t>(m.header.stamp.toNSec());
  t.payload_type = ros::message_traits::DataType<cell_msgs::SafetyCommand>::value();
  t.payload = safety_channel::serializePayload(m);
  t.mac = safety_channel::telegramMac(wrong_key, t);
  raw_telegrams->publish(safety_channel::toMsg(t));
  return true;
}

std::string cause(const std::string& prefix)
{
  Recorder& r = *recorder;
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& e : r.events)
    if (e.cause.compare(0, prefix.size(), prefix) == 0)
      return e.cause;
  return "";
}

}  // namespace

TEST(SafetyManagerContract, OnlyGenuineTelegramsCommand)
{
  Recorder& r = *recorder;
  ASSERT_TRUE(r.waitFor([&] { return !r.states.empty() && r.states.back() == "STOPPED"; }, 15.0))
      << "no STOPPED after the start (motion_at_start false): " << r.sequence();
  // (a) is running: plain START commands on safety/command under the configured commander's name.
  ASSERT_TRUE(r.waitFor([&] { return r.plain_command_callers.size() >= 2; }, 5.0)) << "the spoofer does not publish";
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    EXPECT_EQ(r.plain_command_callers.back(), "/gesture_commander") << "the spoofer should claim the configured commander's name";
  }
  ASSERT_TRUE(r.waitFor([&] { return r.rejected >= 0; }, 5.0)) << "no 'safety manager channels' diagnostics";
  long rejected_before = 0;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    rejected_before = r.rejected;
  }
  // Forged "activate communication" telegrams: communication stays off.
  ros::WallTime attack = ros::WallTime::now();
  for (std::uint64_t i = 1; i <= 3; ++i)
  {
    ASSERT_TRUE(forge(cell_msgs::SafetyCommand::ACTIVATE_COMMUNICATION, "/gesture_commander", 0x5eed0001, i));
    ros::WallDuration(0.1).sleep();
  }
  ros::WallDuration(0.7).sleep();
  bool comm = true;
  EXPECT_EQ(r.statesSince(attack, &comm), "STOPPED ");
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    EXPECT_FALSE(r.all.back().communication) << "a forged telegram activated communication";
  }
  ASSERT_TRUE(r.waitFor([&] { return r.rejected >= rejected_before + 3 && r.last_rejection.find("bad check value") != std::string::npos; }, 3.0))
      << "the forged telegrams are not counted: rejected " << r.rejected << " (before " << rejected_before << "), last: " << r.last_rejection;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    rejected_before = r.rejected;
  }

  // This node is a configured command sender: activate communication, start, stop (its START
  // telegram is captured from the topic on the way).
  ASSERT_TRUE(command(cell_msgs::SafetyCommand::ACTIVATE_COMMUNICATION));
  ASSERT_TRUE(r.waitFor([&] { return r.eventStartingWith("command 'activate communication'") && r.all.back().communication; }, 5.0))
      << "a genuine activate was not accepted";
  ASSERT_TRUE(command(cell_msgs::SafetyCommand::START_MOTION));
  ASSERT_TRUE(r.waitFor([&] { return r.states.back() == "FULL_SPEED"; }, 5.0)) << r.sequence();
  ASSERT_TRUE(command(cell_msgs::SafetyCommand::STOP_MOTION));
  ASSERT_TRUE(r.waitFor([&] { return r.states.back() == "STOPPED"; }, 5.0)) << r.sequence();
  cell_msgs::SafetyTelegram genuine_start;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    bool found = false;
    for (const auto& t : r.own_telegrams)
    {
      cell_msgs::SafetyCommand c;
      std::string why;
      if (safety_channel::deserializePayload(t, c, &why) && c.command == cell_msgs::SafetyCommand::START_MOTION)
      {
        genuine_start = t;
        found = true;
      }
    }
    ASSERT_TRUE(found) << "this node's START telegram was not seen on the topic";
  }
  // STOPPED with communication active: a START that counted would move the robot now.
  attack = ros::WallTime::now();
  // (c) the genuine START replayed at once (while it may still be fresh: a repeated number)...
  raw_telegrams->publish(genuine_start);
  // (b) forged STARTs claiming the configured commander, each answering the current challenge...
  for (std::uint64_t i = 1; i <= 5; ++i)
  {
    ASSERT_TRUE(forge(cell_msgs::SafetyCommand::START_MOTION, "/gesture_commander", 0x5eed0002, i));
    ros::WallDuration(0.1).sleep();
  }
  EXPECT_EQ(r.statesSince(attack, &comm), "STOPPED ") << "a forged or replayed START changed the state";
  std::string forged_why;
  EXPECT_TRUE(r.waitFor([&] { return r.rejected >= rejected_before + 6 && r.last_rejection.find("bad check value") != std::string::npos; }, 3.0))
      << "rejected " << r.rejected << " (before the attack " << rejected_before << "), last: " << r.last_rejection;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    forged_why = r.last_rejection;
  }
  // ... and (c) the genuine START replayed again, later (old by now).
  for (int i = 0; i < 3; ++i)
  {
    raw_telegrams->publish(genuine_start);
    ros::WallDuration(0.1).sleep();
  }
  EXPECT_TRUE(r.waitFor([&] { return r.rejected >= rejected_before + 9 && r.last_rejection.find("bad check value") == std::string::npos; }, 3.0))
      << "rejected " << r.rejected << " (before the attack " << rejected_before << "), last: " << r.last_rejection;
  std::string replay_why;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    replay_why = r.last_rejection;
  }
  EXPECT_TRUE(replay_why.find("stale") != std::string::npos || replay_why.find("repeat") != std::string::npos) << replay_why;
  ros::WallDuration(0.5).sleep();  // (a) keeps publishing meanwhile, at 5 Hz
  EXPECT_EQ(r.statesSince(attack, &comm), "STOPPED ") << "an attack changed the state";
  EXPECT_TRUE(comm) << "communication was active throughout the attacks (they would have counted)";
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    EXPECT_GE(r.plain_command_callers.size(), 6u) << "the spoofer was publishing during the attacks";
  }
  ASSERT_TRUE(r.waitFor(
      [&] {
        for (const auto& e : r.events)
          if (e.cause.find("command telegrams rejected") != std::string::npos)
            return true;
        return false;
      },
      3.0))
      << "the rejected telegrams are not in the events";
  RecordProperty("forged_rejection", forged_why);
  RecordProperty("replay_rejection", replay_why);
  std::cout << "FORGED: " << forged_why << "\nREPLAYED: " << replay_why << std::endl;

  EXPECT_TRUE(r.waitFor([&] { return r.accepted >= 3; }, 3.0)) << "the diagnostics do not count the genuine telegrams: " << r.accepted;

  // The genuine sender still commands: its numbers go on.
  ASSERT_TRUE(command(cell_msgs::SafetyCommand::START_MOTION));
  EXPECT_TRUE(r.waitFor([&] { return r.states.back() == "FULL_SPEED"; }, 5.0)) << r.sequence();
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

TEST(SafetyManagerContract, TheEventLogFileHoldsThisRunsEvents)
{
  Recorder& r = *recorder;
  std::string path, data_dir;
  ASSERT_TRUE(ros::param::get("~data_dir", data_dir) && !data_dir.empty()) << "~data_dir: this launch's own data folder";
  ASSERT_TRUE(ros::param::get("/safety_manager/event_log_file", path));
  EXPECT_EQ(path, data_dir + "/safety_events.log") << "the event log is not in this launch's data folder";
  // A request only this run can have made: a random id and token, answered with an event.
  std::mt19937 rng{ std::random_device{}() };
  const std::uint32_t id = 100000 + rng() % 900000000;
  const std::string token = "contract-" + std::to_string(rng());
  ros::NodeHandle nh;
  safety_channel::TelegramPublisher<cell_msgs::SafetyRequest> requests;
  requests.start(nh, "safety/request_telegram", ros::this_node::getName(), cell_test::testKey(), "/safety_manager");
  ASSERT_TRUE(r.waitFor([&] { return requests.ready(); }, 5.0)) << requests.status();
  cell_msgs::SafetyRequest q;
  q.header.stamp = ros::Time::now();
  q.request = cell_msgs::SafetyRequest::SET_PHASE;
  q.phase = "MF";
  q.id = id;
  q.source = token;
  ASSERT_TRUE(requests.publish(q));
  const std::string answer = "request " + std::to_string(id) + " from " + ros::this_node::getName() + " (" + token + "): phase MF";
  ASSERT_TRUE(r.waitFor([&] { return r.eventStartingWith(answer); }, 5.0)) << "no answer '" << answer << "' on safety/events";

  // The file, once the writer has caught up (fsync per batch).
  std::string text;
  auto read = [&] {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
    return text.find(answer) != std::string::npos;
  };
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(5.0);
  while (!read() && ros::WallTime::now() < until)
    ros::WallDuration(0.1).sleep();
  ASSERT_NE(text.find(answer), std::string::npos) << "this run's request answer is not in " << path << ":\n" << text;
  // Only this run: one start of the manager, and no line stamped before this test process began
  // (less the launch's start-up).
  std::size_t starts = 0;
  for (std::size_t at = text.find("- -> STARTING:"); at != std::string::npos; at = text.find("- -> STARTING:", at + 1))
    ++starts;
  EXPECT_EQ(starts, 1u) << "the log holds more than this run (or no start): " << path << ":\n" << text;
  const double started = ros::param::param("~started_wall_s", 0.0);
  std::istringstream lines(text);
  std::string line;
  std::size_t n = 0, older = 0;
  std::string first_older;
  while (std::getline(lines, line))
  {
    ++n;
    if (std::atof(line.c_str()) < started - 60.0 && older++ == 0)
      first_older = line;
  }
  EXPECT_EQ(older, 0u) << "lines older than this run, the first: " << first_older;
  EXPECT_GT(n, 5u);
  for (const std::string change : { "- -> STARTING", "STARTING -> STOPPED", "-> FULL_SPEED", "FULL_SPEED -> COLLABORATIVE_CAP",
                                    "FULL_SPEED -> PROTECTIVE_STOP", "command telegrams rejected, last: " })
    EXPECT_NE(text.find(change), std::string::npos) << "'" << change << "' not in " << path << ":\n" << text;
}

TEST(SafetyManagerContract, ABadConfigurationRefusesToLoadNamingTheParameter)
{
  std::string data_dir, key_file;
  ros::param::get("~data_dir", data_dir);
  ros::param::get("/safety_manager/key_file", key_file);
  // Everything required is there and good but d_min above d_max.
  ros::param::set("/bad_safety_manager/d_min_m", 0.3);
  ros::param::set("/bad_safety_manager/d_max_m", 0.25);
  ros::param::set("/bad_safety_manager/key_file", key_file);
  ros::param::set("/bad_safety_manager/event_log_file", data_dir + "/bad_safety_events.log");
  ros::param::set("/bad_safety_manager/state_file", data_dir + "/bad_safety_state");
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

TEST(SafetyManagerContract, AMisspeltKeyRefusesToLoadNamingIt)
{
  std::string data_dir, key_file;
  ros::param::get("~data_dir", data_dir);
  ros::param::get("/safety_manager/key_file", key_file);
  // Good values, one key misspelt inside a map, as a hand-edited safety_manager.yaml would give.
  XmlRpc::XmlRpcValue inputs;
  inputs["distance"]["max_age_s"] = 0.15;
  inputs["scaners"]["max_age_s"] = 0.15;
  ros::param::set("/misspelt_safety_manager/inputs", inputs);
  ros::param::set("/misspelt_safety_manager/key_file", key_file);
  ros::param::set("/misspelt_safety_manager/event_log_file", data_dir + "/misspelt_safety_events.log");
  ros::param::set("/misspelt_safety_manager/state_file", data_dir + "/misspelt_safety_state");
  nodelet::NodeletLoad load;
  load.request.name = "/misspelt_safety_manager";
  load.request.type = "safety_manager/SafetyManager";
  ASSERT_TRUE(ros::service::waitForService("/safety_manager_host/load_nodelet", ros::Duration(10.0)));
  const bool called = ros::service::call("/safety_manager_host/load_nodelet", load);
  EXPECT_FALSE(called && load.response.success) << "a misspelt key was accepted";
  const std::string expected = "unknown parameter ~inputs/scaners (did you mean ~inputs/scanners?)";
  Recorder& r = *recorder;
  EXPECT_TRUE(r.waitFor(
      [&] {
        for (const auto& l : r.log_lines)
          if (l.find(expected) != std::string::npos)
            return true;
        return false;
      },
      5.0))
      << "no log message says '" << expected << "'";
}

TEST(SafetyManagerContract, TheStateCarriesTheConfigurationHashes)
{
  Recorder& r = *recorder;
  ASSERT_TRUE(r.waitFor([&] { return r.last_state != nullptr; }, 5.0));  // (waitFor holds the mutex)
  cell_msgs::SafetyStateConstPtr s;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    s = r.last_state;
  }
  EXPECT_EQ(s->config_hash.size(), 32u) << "'" << s->config_hash << "'";
  EXPECT_DOUBLE_EQ(s->d_min_m, 0.05);
  EXPECT_DOUBLE_EQ(s->d_max_m, 0.25);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "safety_manager_contract");
  ros::param::set("~started_wall_s", ros::WallTime::now().toSec());
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const safety_channel::Key key = cell_test::testKey();
  Recorder r;
  recorder = &r;
  ros::NodeHandle nh;
  safety_channel::TelegramPublisher<cell_msgs::SafetyCommand> c;
  c.start(nh, "safety/command_telegram", ros::this_node::getName(), key, "/safety_manager");
  commander = &c;
  ros::Publisher raw = nh.advertise<cell_msgs::SafetyTelegram>("safety/command_telegram", 20);
  raw_telegrams = &raw;
  Feeder f(key);
  feeder = &f;
  const int result = RUN_ALL_TESTS();
  feeder = nullptr;
  commander = nullptr;
  raw_telegrams = nullptr;
  recorder = nullptr;
  return result;
}
