// rostest (issue 18 item 5): the robot interface (robot_interface/rws_speed_adapter) against the
// protocol-level fake of the controller's Robot Web Services, with this node as the safety
// manager: signed speed telegrams on safety/speed_telegram and the safety PLC's safe I/O image on
// cell/safe_io. The controller's speed ratio follows the commands (60 %, 25 %, 0 for a stop); a
// stop the safe I/O does not show is an error in the adapter's diagnostics; telegrams whose check
// value was made without the key never reach the controller; when the telegrams stop, the ratio goes to 0 within the
// adapter's watchdog (measured).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <cell_msgs/SafeIO.h>
#include <cell_msgs/SafetyTelegram.h>
#include <cell_msgs/SpeedCommand.h>
#include <diagnostic_msgs/DiagnosticArray.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <mutex>
#include <random>

#include "robot_interface/fake_rws_controller.h"
#include "safety_channel/ros_channel.h"

namespace
{

constexpr int kPort = 18931;  // test/robot_interface.test gives the adapter the same

double steadyNow() { return ros::SteadyTime::now().toSec(); }

cell_msgs::SpeedCommand command(std::uint8_t mode, double scaling)
{
  cell_msgs::SpeedCommand c;
  c.header.stamp = ros::Time::now();
  c.mode = mode;
  c.scaling = scaling;
  return c;
}

class Harness
{
public:
  Harness() : pnh_("~")
  {
    const safety_channel::Key key = safety_channel::loadKeyFromParam(pnh_);
    tx_.start(nh_, "safety/speed_telegram", ros::this_node::getName(), key, "/robot_interface");
    forged_pub_ = nh_.advertise<cell_msgs::SafetyTelegram>("safety/speed_telegram", 10);
    io_pub_ = nh_.advertise<cell_msgs::SafeIO>("cell/safe_io", 10);
    diag_sub_ = nh_.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 100, [this](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
      for (const auto& s : m->status)
        if (s.name.find("robot interface") != std::string::npos)
        {
          std::lock_guard<std::mutex> lock(mutex_);
          level_ = s.level;
          message_ = s.message;
          for (const auto& kv : s.values)
            if (kv.key == "telegrams rejected")
              rejected_ = std::stoul(kv.value);
          ++diagnostics_;
        }
    });
  }

  // Sends `c` (genuine or forged) and the safe I/O image at 50 Hz until `done` or the timeout.
  bool drive(const cell_msgs::SpeedCommand& c, const cell_msgs::SafeIO& io, const std::function<bool()>& done, double timeout_s,
             bool forged = false, bool telegrams = true)
  {
    const double until = steadyNow() + timeout_s;
    while (steadyNow() < until)
    {
      cell_msgs::SpeedCommand now = c;
      now.header.stamp = ros::Time::now();
      if (forged)
        publishForged(now);
      else if (telegrams)
        tx_.publish(now);
      cell_msgs::SafeIOPtr image(new cell_msgs::SafeIO(io));
      image->header.stamp = ros::Time::now();
      io_pub_.publish(image);
      if (done())
        return true;
      ros::WallDuration(0.02).sleep();
    }
    return done();
  }

  bool txReady() const { return tx_.ready(); }

  // What someone without the key can send: a well-formed telegram in the sender's name, the next
  // numbers, a plausible time, and a check value it cannot compute (random).
  void publishForged(const cell_msgs::SpeedCommand& c)
  {
    cell_msgs::SafetyTelegramPtr t(new cell_msgs::SafetyTelegram);
    t->header.stamp = c.header.stamp;
    t->channel = nh_.resolveName("safety/speed_telegram");
    t->sender = ros::this_node::getName();
    t->session = 4242;
    t->sequence = ++forged_sequence_;
    t->send_steady_ns = static_cast<std::int64_t>(ros::SteadyTime::now().toNSec());
    t->payload_type = ros::message_traits::DataType<cell_msgs::SpeedCommand>::value();
    t->payload = safety_channel::serializePayload(c);
    for (auto& b : t->mac)
      b = static_cast<std::uint8_t>(rng_());
    forged_pub_.publish(t);
  }
  std::uint8_t level()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return level_;
  }
  std::string message()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return message_;
  }
  unsigned long rejected()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return rejected_;
  }
  std::size_t diagnostics()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return diagnostics_;
  }

private:
  ros::NodeHandle nh_, pnh_;
  safety_channel::TelegramPublisher<cell_msgs::SpeedCommand> tx_;
  ros::Publisher io_pub_, forged_pub_;
  std::mt19937 rng_{ 7 };
  std::uint64_t forged_sequence_ = 0;
  ros::Subscriber diag_sub_;
  std::mutex mutex_;
  std::uint8_t level_ = 255;
  std::string message_;
  unsigned long rejected_ = 0;
  std::size_t diagnostics_ = 0;
};

}  // namespace

TEST(RobotInterface, TheOverrideFollowsTheSignedCommandsAndTheStopsAreWatchedOnTheSafeIO)
{
  robot_interface::FakeRwsController fake;
  ASSERT_EQ(fake.start("127.0.0.1", kPort), kPort) << "port " << kPort << " is taken";
  Harness h;
  for (int i = 0; i < 500 && !h.txReady(); ++i)
    ros::WallDuration(0.01).sleep();
  ASSERT_TRUE(h.txReady()) << "no challenge from the adapter";
  cell_msgs::SafeIO clear, stopped;
  stopped.protective_stop = true;
  const auto ratio_is = [&](int v) { return [&fake, v] { return fake.speedRatio() == v; }; };

  // Run at 60 %, then 25 %.
  EXPECT_TRUE(h.drive(command(cell_msgs::SpeedCommand::MODE_RUN, 0.6), clear, ratio_is(60), 5.0)) << fake.speedRatio();
  EXPECT_TRUE(h.drive(command(cell_msgs::SpeedCommand::MODE_RUN, 0.25), clear, ratio_is(25), 3.0)) << fake.speedRatio();
  // A protective stop the safe I/O shows: 0, and the diagnostics are OK.
  EXPECT_TRUE(h.drive(command(cell_msgs::SpeedCommand::MODE_PROTECTIVE_STOP, 0.0), stopped, ratio_is(0), 3.0));
  h.drive(command(cell_msgs::SpeedCommand::MODE_PROTECTIVE_STOP, 0.0), stopped, [] { return false; }, 1.2);
  EXPECT_EQ(h.level(), diagnostic_msgs::DiagnosticStatus::OK) << h.message();
  // The same stop, the safe I/O not showing it: an error naming it.
  const bool error = h.drive(command(cell_msgs::SpeedCommand::MODE_PROTECTIVE_STOP, 0.0), clear, [&] {
    return h.level() == diagnostic_msgs::DiagnosticStatus::ERROR && h.message().find("does not show it") != std::string::npos;
  }, 3.0);
  EXPECT_TRUE(error) << h.message();
  EXPECT_EQ(fake.speedRatio(), 0);

  // Forged telegrams (a check value made without the key) asking for full speed: never reach the controller.
  const std::size_t sets_before = fake.history().size();
  h.drive(command(cell_msgs::SpeedCommand::MODE_RUN, 1.0), clear, [] { return false; }, 1.5, true);
  EXPECT_EQ(fake.speedRatio(), 0);
  for (std::size_t i = sets_before; i < fake.history().size(); ++i)
    EXPECT_EQ(fake.history()[i], 0) << "a forged command reached the controller";
  EXPECT_GT(h.rejected(), 10ul);

  // Genuine again at 60 %, then the telegrams stop: 0 within the watchdog.
  EXPECT_TRUE(h.drive(command(cell_msgs::SpeedCommand::MODE_RUN, 0.6), clear, ratio_is(60), 5.0)) << fake.speedRatio();
  // Only the telegrams stop; the safe I/O image keeps coming: the command's own watchdog acts.
  const double last = steadyNow();
  double reaction = -1.0;
  h.drive(command(cell_msgs::SpeedCommand::MODE_RUN, 0.6), clear, [&] {
    if (reaction < 0.0 && fake.speedRatio() == 0)
      reaction = steadyNow() - last;
    return reaction >= 0.0;
  }, 3.0, false, /*telegrams=*/false);
  EXPECT_GE(reaction, 0.0) << "the speed ratio stayed at " << fake.speedRatio() << " with no speed command";
  std::printf("robot_interface: telegrams stopped -> speed ratio 0 after %.3f s (command_max_age_s 0.15, rate 20 Hz); "
              "%zu sets, %lu forged telegrams rejected, %zu diagnostics\n",
              reaction, fake.history().size(), h.rejected(), h.diagnostics());
  h.drive(command(cell_msgs::SpeedCommand::MODE_RUN, 0.6), clear, [] { return false; }, 1.2, false, false);
  EXPECT_EQ(h.level(), diagnostic_msgs::DiagnosticStatus::ERROR);
  EXPECT_NE(h.message().find("no speed command"), std::string::npos) << h.message();
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "speed_sender");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
