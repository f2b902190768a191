// rostest: every input type of the running cell, with random and extreme field values, for
// ~duration_s (at least a minute) beside the simulator's real data. The cell's manager must never
// die (no exception may leave a callback: one would abort the whole process), and every nodelet
// must report the fault it was fed: in /diagnostics (a status of that nodelet at WARN or ERROR, or
// a value naming rejected inputs) or, for the simulator, in its telegram verdict counts.
//
// What it sends (each at ~rate_hz, mixed: NaN, +-Inf, huge, negative, empty and mismatched
// arrays, unknown names and encodings, wrong frames, stamps far in the future or the past):
//   depth images and camera_info of both inner cameras, joint states, cell I/O, laser scans,
//   per-camera distances and health, robot status, door commands, TF, plain speed commands and
//   safety commands, people, and telegrams and challenges with random bytes on every black-channel
//   topic.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cell_msgs/CameraDistance.h>
#include <cell_msgs/CellIO.h>
#include <cell_msgs/DoorCommand.h>
#include <cell_msgs/PersonArray.h>
#include <cell_msgs/RobotStatus.h>
#include <cell_msgs/SafetyChallenge.h>
#include <cell_msgs/SafetyCommand.h>
#include <cell_msgs/SafetyTelegram.h>
#include <cell_msgs/SensorHealth.h>
#include <cell_msgs/SimStatus.h>
#include <cell_msgs/SpeedCommand.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <set>

namespace
{

class Fuzzer
{
public:
  explicit Fuzzer(std::uint64_t seed) : rng_(seed) {}

  double number()
  {
    static const double special[] = { std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::infinity(),
                                      -std::numeric_limits<double>::infinity(),
                                      0.0,
                                      -1.0,
                                      1e308,
                                      -1e308,
                                      1e-320,
                                      std::numeric_limits<double>::max(),
                                      3.0 };
    if (pick(3) == 0)
      return std::uniform_real_distribution<double>(-10.0, 10.0)(rng_);
    return special[pick(sizeof special / sizeof special[0])];
  }
  float fnumber() { return static_cast<float>(number()); }
  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }
  bool coin() { return pick(2) == 0; }
  std::uint32_t u32() { return static_cast<std::uint32_t>(rng_()); }
  std::string name(const std::vector<std::string>& good)
  {
    switch (pick(4))
    {
      case 0:
        return good[pick(good.size())];
      case 1:
        return "";
      case 2:
        return std::string(pick(300), 'x');
      default:
        return good[pick(good.size())] + "\n\0bad";
    }
  }
  ros::Time stamp()
  {
    const ros::Time now = ros::Time::now();
    switch (pick(5))
    {
      case 0:
        return now + ros::Duration(1000.0);  // far future
      case 1:
        return ros::Time(0, 1);  // far past
      case 2:
        return now > ros::Time(2.0) ? now - ros::Duration(1.0) : now;  // going back
      case 3:
        return ros::Time(std::numeric_limits<std::uint32_t>::max(), 999999999);
      default:
        return now;
    }
  }
  std::size_t size(std::size_t good) { return pick(3) == 0 ? good : pick(2 * good + 3); }
  template <class T, class F>
  std::vector<T> vec(std::size_t good, F make)
  {
    std::vector<T> v(size(good));
    for (auto& x : v)
      x = make();
    return v;
  }
  std::vector<std::uint8_t> bytes(std::size_t max)
  {
    std::vector<std::uint8_t> v(pick(max + 1));
    for (auto& b : v)
      b = static_cast<std::uint8_t>(rng_());
    return v;
  }

private:
  std::mt19937_64 rng_;
};

const std::vector<std::string> kCameras = { "kinect_inner_left", "kinect_inner_right" };
const std::vector<std::string> kOuterCameras = { "kinect_outer_left", "kinect_outer_right" };
const std::vector<std::string> kScanners = { "scanner_1", "scanner_2" };
const std::vector<std::string> kJoints = { "track_joint", "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6",
                                           "sliding_door_left", "sliding_door_right", "hinged_door_left", "hinged_door_right" };
const std::vector<std::string> kDoors = { "sliding_door_left", "sliding_door_right", "hinged_door_left", "hinged_door_right" };
const std::vector<std::string> kTelegramTopics = { "/safety/speed_telegram", "/robot/request_telegram",
                                                   "/depth_safety/distance_telegram", "/scanner_zones/state_telegram",
                                                   "/safety/command_telegram", "/safety/request_telegram",
                                                   "/safety/phase_telegram", "/gestures/kinect_outer_left/people_telegram" };

}  // namespace

namespace
{

// The GenericAnalyzers of a diagnostic_aggregator configuration (their path and startswith
// prefixes), however deep in AnalyzerGroups.
void analyzers(const YAML::Node& group, const std::string& path, std::vector<std::pair<std::string, std::vector<std::string>>>& out)
{
  for (const auto& kv : group)
  {
    const YAML::Node a = kv.second;
    const std::string here = path + "/" + a["path"].as<std::string>();
    if (a["type"].as<std::string>() == "diagnostic_aggregator/AnalyzerGroup")
      analyzers(a["analyzers"], here, out);
    else
      out.push_back({ here, a["startswith"].as<std::vector<std::string>>() });
  }
}

}  // namespace

TEST(FuzzInputs, TheManagerNeverDiesAndEveryNodeletReportsTheFault)
{
  ros::NodeHandle nh, pnh("~");
  double duration_s = 60.0, rate_hz = 20.0;
  pnh.param("duration_s", duration_s, duration_s);
  pnh.param("rate_hz", rate_hz, rate_hz);
  std::vector<std::string> expected;  // diagnostics statuses whose names contain these must report
  pnh.param("expected_reporters", expected, expected);
  Fuzzer fz(20261217);

  std::map<std::string, ros::Publisher> pubs;
  auto pub = [&](const std::string& topic, auto msg) {
    using M = typename decltype(msg)::element_type;
    auto it = pubs.find(topic);
    if (it == pubs.end())
      it = pubs.emplace(topic, nh.advertise<M>(topic, 20)).first;
    it->second.publish(msg);
  };

  std::mutex mutex;
  std::map<std::string, std::string> reported;  // reporter -> what it said
  std::set<std::string> names;                   // every diagnostics status seen
  std::uint64_t sim_rejected = 0;
  double last_sim_time = -1.0;
  ros::WallTime last_sim_status = ros::WallTime::now();
  ros::Subscriber diag = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 500, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : a->status)
      names.insert(s.name);
    for (const auto& s : a->status)
      for (const std::string& e : expected)
      {
        if (s.name.find(e) == std::string::npos || reported.count(e))
          continue;
        bool says = s.level != diagnostic_msgs::DiagnosticStatus::OK;
        std::string what = s.message;
        for (const auto& kv : s.values)
          if ((kv.key.find("rejected") != std::string::npos || kv.key.find("malformed") != std::string::npos) && kv.value != "0" &&
              !kv.value.empty())
          {
            says = true;
            what = kv.key + ": " + kv.value;
          }
        if (says)
          reported[e] = s.name + ": " + what;
      }
  });
  ros::Subscriber sim = nh.subscribe<cell_msgs::SimStatus>("/sim/status", 10, [&](const cell_msgs::SimStatusConstPtr& s) {
    std::lock_guard<std::mutex> lock(mutex);
    std::uint64_t rejected = 0;
    for (std::size_t i = 0; i < s->telegram_verdicts.size() && i < s->telegram_counts.size(); ++i)
      if (s->telegram_verdicts[i] != "accepted")
        rejected += s->telegram_counts[i];
    sim_rejected = rejected;
    last_sim_time = s->sim_time_s;
    last_sim_status = ros::WallTime::now();
  });

  // Let the cell come up: the simulator running and every expected nodelet loaded (publishing
  // its diagnostics). Fuzzing a manager that is still loading nodelets runs into a deadlock of ROS
  // 1's logging with the loader (log4cxx takes the dynamic loader's lock on a thread's first log
  // message while a library being loaded logs from its static initialisers): a start-up hazard
  // of its own, not what this test is about.
  const ros::WallTime up_deadline = ros::WallTime::now() + ros::WallDuration(90.0);
  auto loaded = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    if (last_sim_time < 0.0)
      return false;
    for (const std::string& e : expected)
      if (std::none_of(names.begin(), names.end(), [&](const std::string& n) { return n.find(e) != std::string::npos; }))
        return false;
    return true;
  };
  while (ros::ok() && ros::WallTime::now() < up_deadline && !loaded())
    ros::WallDuration(0.1).sleep();
  ASSERT_TRUE(loaded()) << "the cell did not come up with every expected nodelet";
  ros::WallDuration(2.0).sleep();
  {
    std::lock_guard<std::mutex> lock(mutex);
    reported.clear();  // what they said while coming up does not count
  }

  std::map<std::string, std::uint64_t> sent;
  const ros::WallTime start = ros::WallTime::now(), end = start + ros::WallDuration(duration_s);
  ros::WallRate rate(rate_hz);
  double sim_time_at_start = last_sim_time;
  while (ros::ok() && ros::WallTime::now() < end)
  {
    for (const std::string& cam : kOuterCameras)
    {
      sensor_msgs::ImagePtr img(new sensor_msgs::Image);
      img->header.stamp = fz.stamp();
      img->header.frame_id = fz.name({ cam + "_depth_optical_frame" });
      img->height = static_cast<std::uint32_t>(fz.size(424) % 600);
      img->width = static_cast<std::uint32_t>(fz.size(512) % 700);
      img->encoding = fz.name({ "16UC1", "32FC1" });
      img->step = fz.coin() ? img->width * 2 : fz.u32() % 5000;
      img->data.resize(fz.coin() ? static_cast<std::size_t>(img->step) * img->height : fz.pick(100000));
      pub("/" + cam + "/depth/image_raw", img);
      sensor_msgs::CameraInfoPtr info(new sensor_msgs::CameraInfo);
      info->header = img->header;
      info->height = img->height;
      info->width = img->width;
      for (double& k : info->K)
        k = fz.number();
      pub("/" + cam + "/depth/camera_info", info);
      sent["camera"] += 2;
    }
    for (const std::string& cam : kCameras)
    {
      sensor_msgs::ImagePtr img(new sensor_msgs::Image);
      img->header.stamp = fz.stamp();
      img->header.frame_id = fz.name({ cam + "_depth_optical_frame", "cell" });
      img->height = static_cast<std::uint32_t>(fz.size(424) % 600);
      img->width = static_cast<std::uint32_t>(fz.size(512) % 700);
      img->encoding = fz.name({ "16UC1", "32FC1", "rgb8", "mono16" });
      img->step = fz.coin() ? img->width * 2 : fz.u32() % 5000;
      img->data.resize(fz.coin() ? static_cast<std::size_t>(img->step) * img->height : fz.pick(100000));
      if (img->encoding == "32FC1" && img->data.size() >= 4)
        for (std::size_t i = 0; i + 4 <= img->data.size(); i += 4 * 97)
        {
          const float f = fz.fnumber();
          std::memcpy(&img->data[i], &f, 4);
        }
      pub("/" + cam + "/depth/image_raw", img);
      sensor_msgs::CameraInfoPtr info(new sensor_msgs::CameraInfo);
      info->header = img->header;
      info->height = fz.coin() ? img->height : fz.u32() % 2000;
      info->width = fz.coin() ? img->width : fz.u32() % 2000;
      for (double& k : info->K)
        k = fz.number();
      for (double& p : info->P)
        p = fz.number();
      info->D = fz.vec<double>(5, [&] { return fz.number(); });
      info->distortion_model = fz.name({ "plumb_bob", "rational_polynomial" });
      pub("/" + cam + "/depth/camera_info", info);
      cell_msgs::CameraDistancePtr d(new cell_msgs::CameraDistance);
      d->header.stamp = fz.stamp();
      d->camera = fz.name({ cam });
      d->valid = fz.coin();
      d->distance_m = fz.number();
      d->rho_m = fz.number();
      d->robot_point.x = fz.number();
      d->frame_stamp = fz.stamp();
      pub("/" + cam + "/distance", d);
      cell_msgs::SensorHealthPtr h(new cell_msgs::SensorHealth);
      h->header.stamp = fz.stamp();
      h->sensor = fz.name({ cam });
      h->ok = fz.coin();
      h->rate_hz = fz.number();
      h->invalid_fraction = fz.number();
      h->age_s = fz.number();
      pub("/" + cam + "/health", h);
      sent["camera"] += 4;
    }
    {
      sensor_msgs::JointStatePtr js(new sensor_msgs::JointState);
      js->header.stamp = fz.stamp();
      js->name = fz.vec<std::string>(kJoints.size(), [&] { return fz.name(kJoints); });
      js->position = fz.vec<double>(kJoints.size(), [&] { return fz.number(); });
      js->velocity = fz.vec<double>(fz.pick(3) == 0 ? kJoints.size() : 0, [&] { return fz.number(); });
      pub("/joint_states", js);
      cell_msgs::CellIOPtr io(new cell_msgs::CellIO);
      io->header.stamp = fz.stamp();
      io->door_names = fz.vec<std::string>(4, [&] { return fz.name(kDoors); });
      io->door_positions = fz.vec<double>(4, [&] { return fz.number(); });
      io->door_closed = fz.vec<std::uint8_t>(4, [&] { return static_cast<std::uint8_t>(fz.pick(3)); });
      io->tool_names = fz.vec<std::string>(3, [&] { return fz.name({ "spindle", "fluidjet_lance", "qa_head" }); });
      io->tool_parked = fz.vec<std::uint8_t>(3, [&] { return static_cast<std::uint8_t>(fz.coin()); });
      io->mounted_tool = fz.name({ "spindle", "fluidjet_lance", "qa_head", "" });
      io->spindle_running = fz.coin();
      io->emergency_stop_pressed = false;  // a real press is no fault: it is obeyed
      pub("/cell/io", io);
      sent["joints+io"] += 2;
    }
    for (const std::string& s : kScanners)
    {
      sensor_msgs::LaserScanPtr scan(new sensor_msgs::LaserScan);
      scan->header.stamp = fz.stamp();
      scan->header.frame_id = fz.name({ s + "_link", s, "cell" });
      scan->angle_min = fz.fnumber();
      scan->angle_max = fz.fnumber();
      scan->angle_increment = fz.fnumber();
      scan->range_min = fz.fnumber();
      scan->range_max = fz.fnumber();
      scan->ranges = fz.vec<float>(751, [&] { return fz.fnumber(); });
      pub("/" + s + "/scan", scan);
      sent["scan"] += 1;
    }
    {
      cell_msgs::RobotStatusPtr st(new cell_msgs::RobotStatus);
      st->header.stamp = fz.stamp();
      st->state = static_cast<std::uint8_t>(fz.pick(256));
      st->tcp_speed_mm_s = fz.number();
      pub("/robot/status", st);
      cell_msgs::DoorCommandPtr door(new cell_msgs::DoorCommand);
      door->header.stamp = fz.stamp();
      door->door = fz.coin() ? "no_such_door" : std::string(1000, 'd');  // unknown doors only: a real one would just move
      door->open = fz.coin();
      pub("/cell/door_command", door);
      cell_msgs::SpeedCommandPtr sc(new cell_msgs::SpeedCommand);
      sc->header.stamp = fz.stamp();
      sc->mode = static_cast<std::uint8_t>(fz.pick(256));
      sc->scaling = fz.number();
      sc->speed_limit_active = fz.coin();
      sc->speed_limit_mm_s = fz.number();
      pub("/safety/speed_command", sc);
      cell_msgs::SafetyCommandPtr cmd(new cell_msgs::SafetyCommand);
      cmd->header.stamp = fz.stamp();
      cmd->command = static_cast<std::uint8_t>(fz.pick(256));
      pub("/safety/command", cmd);
      cell_msgs::PersonArrayPtr people(new cell_msgs::PersonArray);
      people->header.stamp = fz.stamp();
      people->people.resize(fz.pick(4));
      for (auto& p : people->people)
      {
        p.name = fz.name({ "operator" });
        p.position.x = fz.number();
        p.joint_names = fz.vec<std::string>(20, [&] { return fz.name({ "head", "hand_right" }); });
        p.joints.resize(fz.size(20));
        for (auto& j : p.joints)
          j.z = fz.number();
        p.right_hand = static_cast<std::uint8_t>(fz.pick(256));
        p.right_hand_raised = fz.coin();
      }
      pub("/gestures/kinect_outer_left/people", people);
      tf2_msgs::TFMessagePtr tf(new tf2_msgs::TFMessage);
      tf->transforms.resize(1);
      tf->transforms[0].header.stamp = fz.stamp();
      tf->transforms[0].header.frame_id = fz.name({ "cell", "fuzz_parent" });
      tf->transforms[0].child_frame_id = "fuzz_frame";  // never one of the cell's own frames
      tf->transforms[0].transform.translation.x = fz.number();
      tf->transforms[0].transform.rotation.w = fz.number();
      pub("/tf", tf);
      sent["other"] += 6;
    }
    for (const std::string& topic : kTelegramTopics)
    {
      cell_msgs::SafetyTelegramPtr t(new cell_msgs::SafetyTelegram);
      t->header.stamp = fz.stamp();
      t->channel = fz.name({ topic });
      t->sender = fz.name({ "/safety_manager", "/distance_fusion", "/scanner_zones", "/gesture_commander", "/safety_request" });
      t->session = fz.u32();
      t->sequence = fz.pick(5);
      t->send_steady_ns = static_cast<std::int64_t>(fz.u32()) * (fz.coin() ? 1 : -1);
      t->payload_type = fz.name({ "cell_msgs/SpeedCommand", "cell_msgs/FusedDistance", "cell_msgs/SafetyRequest" });
      t->payload = fz.bytes(fz.coin() ? 64 : 4096);
      for (auto& b : t->mac)
        b = static_cast<std::uint8_t>(fz.u32());
      pub(topic, t);
      cell_msgs::SafetyChallengePtr c(new cell_msgs::SafetyChallenge);
      c->channel = fz.name({ topic });
      c->receiver = fz.name({ "/simulator", "/safety_manager", "/scanner_zones" });
      c->issued_steady_ns = static_cast<std::int64_t>(fz.u32());
      for (auto& b : c->nonce)
        b = static_cast<std::uint8_t>(fz.u32());
      pub(topic + "/challenge", c);
      sent["telegram"] += 2;
    }
    rate.sleep();
  }
  // Let the last diagnostics come in (published every second).
  ros::WallDuration(2.0).sleep();
  std::lock_guard<std::mutex> lock(mutex);
  std::uint64_t total = 0;
  for (const auto& [k, n] : sent)
  {
    std::cout << "fuzz: sent " << n << " " << k << " messages" << std::endl;
    total += n;
  }
  std::cout << "fuzz: " << total << " messages in " << (ros::WallTime::now() - start).toSec() << " s" << std::endl;
  EXPECT_GE((ros::WallTime::now() - start).toSec(), duration_s);
  // Alive: the simulator (in the same manager as every nodelet) kept stepping to the end.
  EXPECT_LT((ros::WallTime::now() - last_sim_status).toSec(), 3.0) << "the manager stopped answering";
  EXPECT_GT(last_sim_time, sim_time_at_start) << "simulated time did not advance under the fuzz";
  ros::V_string nodes;
  ros::master::getNodes(nodes);
  EXPECT_NE(std::find(nodes.begin(), nodes.end(), "/cell_manager"), nodes.end()) << "the manager died";
  EXPECT_GT(sim_rejected, 0u) << "the simulator did not report the malformed telegrams";
  std::cout << "fuzz: the simulator rejected " << sim_rejected << " telegrams" << std::endl;
  for (const std::string& n : names)
    std::cout << "fuzz: diagnostics status '" << n << "'" << std::endl;
  // Every status is under its nodelet's name (not the manager's) and falls into exactly one
  // group of the cell's aggregator configuration.
  std::string aggregator_file;
  ASSERT_TRUE(pnh.getParam("aggregator_config", aggregator_file)) << "~aggregator_config";
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;
  analyzers(YAML::LoadFile(aggregator_file)["analyzers"], "", groups);
  ASSERT_GE(groups.size(), 5u);
  for (const std::string& n : names)
  {
    EXPECT_NE(n.rfind("cell_manager:", 0), 0u) << "a status under the manager's name: " << n;
    std::vector<std::string> in;
    for (const auto& [path, prefixes] : groups)
      if (std::any_of(prefixes.begin(), prefixes.end(), [&](const std::string& p) { return n.rfind(p, 0) == 0; }))
        in.push_back(path);
    EXPECT_EQ(in.size(), 1u) << "'" << n << "' is in " << in.size() << " aggregator groups: " << ::testing::PrintToString(in);
  }
  for (const std::string& e : expected)
  {
    const auto it = reported.find(e);
    EXPECT_NE(it, reported.end()) << e << " never reported a fault";
    if (it != reported.end())
      std::cout << "fuzz: " << e << " reported: " << it->second << std::endl;
  }
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "fuzz_inputs");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
