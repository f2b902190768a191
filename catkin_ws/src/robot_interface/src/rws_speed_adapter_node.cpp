// rws_speed_adapter: the robot interface of an ABB cell (issue 18 item 5). A node of its own, not a
// nodelet in the safety manager's manager: a network client that waits on a controller must never
// stall the safety chain.
//
// Receives: safety/speed_telegram (the safety manager's cell_msgs/SpeedCommand as black-channel
//           telegrams: only ~senders, in sequence, fresh, with the cell key's check value; this node
//           is their receiver, as the simulator is in the simulated cell), cell/safe_io
//           (cell_msgs/SafeIO, the safety PLC's safe I/O image).
// Sends:    the controller's speed ratio (the override) through Robot Web Services 1.0
//           (rws_client.h): floor(scaling x max_ratio_percent), 0 for every stop, 0 while the
//           command or the safe I/O image is stale. /diagnostics: the ratio sent and read back,
//           the controller's mode, the calls' time, the telegram counts, and every fault.
//
// THE STOPS ARE NOT THIS NODE'S. Protective and emergency stops and the collaborative speed cap
// reach the robot through the safety PLC's safe I/O and SafeMove (Safe Tool Zone / Safe Operating
// Stop, Safe Stand Still, safe speed limit), whatever happens on the network. The override only
// follows them (so that a lifted stop does not resume at full speed) and this node checks that the
// safe I/O image shows each stop and cap the safety manager commanded (speed_override.h); when it
// does not, that is an error in /diagnostics, because then only the network would be slowing the
// robot.
//
// Parameters (an unknown one refuses to start, naming it): host, port, user, password_file (a file
// holding the controller user's password: never a parameter), key_file (the cell's safety key),
// senders ([/safety_manager]), telegram_max_age_s (0.15), rate_hz (20), connect_timeout_s (0.5),
// read_timeout_s (1.0), readback_s (1.0), and OverrideConfig's keys: max_ratio_percent (100),
// min_step_percent (1), refresh_s (1.0), command_max_age_s (0.15), safe_io_max_age_s (0.2),
// stop_confirm_s (0.1), programmed_speed_mm_s (0: none).
#include <ros/ros.h>

#include <cell_msgs/SafeIO.h>
#include <cell_msgs/SpeedCommand.h>
#include <diagnostic_updater/diagnostic_updater.h>

#include <fstream>
#include <memory>
#include <mutex>

#include "cell_model/latest_job_worker.h"

#include "robot_interface/rws_client.h"
#include "robot_interface/speed_override.h"
#include "safety_channel/ros_node.h"
#include "safety_channel/ros_channel.h"
#include "safety_channel/ros_params.h"

namespace robot_interface
{
namespace
{

using safety_channel::steadyNow;

std::string readSecret(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot read the password file " + path);
  std::string s;
  std::getline(in, s);
  while (!s.empty() && (s.back() == '\r' || s.back() == ' '))
    s.pop_back();
  return s;
}

SpeedCommand fromMsg(const cell_msgs::SpeedCommand& m)
{
  SpeedCommand c;
  c.mode = m.mode == cell_msgs::SpeedCommand::MODE_RUN
               ? SpeedCommand::Mode::Run
               : m.mode == cell_msgs::SpeedCommand::MODE_PROTECTIVE_STOP ? SpeedCommand::Mode::ProtectiveStop
                                                                         : SpeedCommand::Mode::EmergencyStop;  // unknown: the strictest
  c.scaling = m.scaling;
  c.speed_limit_active = m.speed_limit_active;
  c.speed_limit_mm_s = m.speed_limit_mm_s;
  return c;
}

}  // namespace

class RwsSpeedAdapter
{
public:
  RwsSpeedAdapter(ros::NodeHandle& nh, ros::NodeHandle& pnh)
  {
    cell_model::ConfigReader r = safety_channel::privateConfig(pnh, ros::this_node::getName());
    RwsConfig rws;
    std::string password_file, key_file;
    std::vector<std::string> senders{ "/safety_manager" };
    double telegram_max_age_s = 0.15, rate_hz = 20.0;
    r.getNonEmpty("host", rws.host);
    r.get("port", rws.port, cell_model::Range::closed(1, 65535));
    r.getNonEmpty("user", rws.user);
    r.require("password_file", password_file);
    r.require("key_file", key_file);
    r.get("senders", senders);
    r.get("telegram_max_age_s", telegram_max_age_s, cell_model::Range::leftOpen(0.0, 2.0));
    r.get("rate_hz", rate_hz, cell_model::Range::leftOpen(0.0, 200.0));
    r.get("connect_timeout_s", rws.connect_timeout_s, cell_model::Range::leftOpen(0.0, 10.0));
    r.get("read_timeout_s", rws.read_timeout_s, cell_model::Range::leftOpen(0.0, 30.0));
    r.get("readback_s", readback_s_, cell_model::Range::leftOpen(0.0, 60.0));
    OverrideConfig oc;
    r.get("max_ratio_percent", oc.max_ratio_percent);
    r.get("min_step_percent", oc.min_step_percent);
    r.get("refresh_s", oc.refresh_s);
    r.get("command_max_age_s", oc.command_max_age_s);
    r.get("safe_io_max_age_s", oc.safe_io_max_age_s);
    r.get("stop_confirm_s", oc.stop_confirm_s);
    r.get("programmed_speed_mm_s", oc.programmed_speed_mm_s);
    try
    {
      oc.validate();
    }
    catch (const std::invalid_argument& e)
    {
      r.check(false, std::string("parameter ~") + e.what());
    }
    safety_channel::finishConfig(r);
    rws.password = readSecret(password_file);
    adapter_ = std::make_unique<OverrideAdapter>(oc);
    client_ = std::make_unique<RwsClient>(rws);
    endpoint_ = rws.host + ":" + std::to_string(rws.port);

    const safety_channel::Key key = safety_channel::loadKey(key_file);
    safety_channel::ReceiverConfig rc;
    rc.senders = senders;
    rc.max_age_s = telegram_max_age_s;
    rc.channel = "/unused";  // set from the topic
    rc.validate();
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, ros::this_node::getName());
    updater_->setHardwareID("rws://" + endpoint_);
    updater_->add("robot interface (RWS speed override)", this, &RwsSpeedAdapter::diagnose);
    speed_rx_.start(
        nh, "safety/speed_telegram", ros::this_node::getName(), key, rc,
        [this](const cell_msgs::SpeedCommandConstPtr& m, const std::string&) {
          guarded("speed telegram", [&] {
            std::lock_guard<std::mutex> lock(mutex_);
            adapter_->onCommand(fromMsg(*m), steadyNow());
          });
        },
        [this](safety_channel::Verdict, const std::string& why) {
          ROS_WARN_THROTTLE(1.0, "robot interface: speed telegram rejected: %s", why.c_str());
        });
    io_sub_ = nh.subscribe<cell_msgs::SafeIO>("cell/safe_io", 20, [this](const cell_msgs::SafeIOConstPtr& m) {
      guarded("safe I/O", [&] {
        SafeIOImage io;
        io.protective_stop = m->protective_stop;
        io.emergency_stop = m->emergency_stop;
        io.speed_limit_active = m->speed_limit_active;
        io.speed_limit_mm_s = m->speed_limit_mm_s;
        std::lock_guard<std::mutex> lock(mutex_);
        adapter_->onSafeIO(io, steadyNow());
      });
    });
    worker_ = std::make_unique<cell_model::LatestJobWorker<int>>([this](int& job) { call(job); }, [](const std::string& what) {
      ROS_ERROR_THROTTLE(1.0, "robot interface: %s", what.c_str());
    });
    timer_ = nh.createSteadyTimer(ros::WallDuration(1.0 / rate_hz), [this](const ros::SteadyTimerEvent&) { tick(); });
    ROS_INFO("robot interface: speed override of the controller at %s through RWS; the stops are the safety PLC's", endpoint_.c_str());
  }

  ~RwsSpeedAdapter() { worker_.reset(); }  // its thread uses the members below

private:
  // A callback's body: nothing it throws leaves the callback (the input is then not taken, and
  // the adapter's own staleness rule brings the override to 0).
  template <class F>
  void guarded(const char* input, F&& body)
  {
    try
    {
      body();
    }
    catch (const std::exception& e)
    {
      ROS_ERROR_THROTTLE(1.0, "robot interface: %s: %s", input, e.what());
    }
    catch (...)
    {
      ROS_ERROR_THROTTLE(1.0, "robot interface: %s: unknown exception", input);
    }
  }

  // Decides at rate_hz; the HTTP call is the worker's, one at a time.
  void tick()
  {
    try
    {
      OverrideDecision d;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        d = adapter_->decide(steadyNow());
        last_decision_ = d;
      }
      for (const auto& f : d.faults)
        ROS_ERROR_THROTTLE(2.0, "robot interface: %s", f.c_str());
      const bool readback_due = steadyNow() - last_readback_s_ >= readback_s_;
      if ((d.send || readback_due) && !worker_->busy())
        worker_->post(d.send ? d.ratio_percent : -1);  // one call at a time: a dead controller is not flooded
      updater_->update();
    }
    catch (const std::exception& e)
    {
      ROS_ERROR_THROTTLE(1.0, "robot interface: %s", e.what());
    }
  }

  // The worker's: the speed ratio to set (>= 0), or -1 to read the ratio and the mode back.
  void call(int ratio)
  {
    if (ratio >= 0)
    {
      const RwsResult r = client_->setSpeedRatio(ratio);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        adapter_->onSent(ratio, r.ok, steadyNow());
        last_set_ = r;
        if (r.ok)
          sent_ratio_ = ratio;
        ++(r.ok ? sets_ok_ : sets_failed_);
      }
      if (!r.ok)
        ROS_ERROR_THROTTLE(1.0, "robot interface: %s", r.error.c_str());
      return;
    }
    int read = -1;
    std::string mode;
    const RwsResult r = client_->getSpeedRatio(read);
    const RwsResult m = client_->getOperationMode(mode);
    std::lock_guard<std::mutex> lock(mutex_);
    last_readback_s_ = steadyNow();
    readback_ = r.ok ? read : -1;
    opmode_ = m.ok ? mode : "unknown (" + m.error + ")";
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& s)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string faults;
    for (const auto& f : last_decision_.faults)
      faults += (faults.empty() ? "" : "; ") + f;
    if (!last_set_.ok && sets_failed_ > 0)
      faults += (faults.empty() ? "" : "; ") + last_set_.error;
    if (readback_ >= 0 && sent_ratio_ >= 0 && readback_ != sent_ratio_)
      faults += (faults.empty() ? "" : "; ") + std::string("the controller's speed ratio is ") + std::to_string(readback_) +
                " %, not the " + std::to_string(sent_ratio_) + " % sent (changed at the pendant?)";
    s.summary(faults.empty() ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR,
              faults.empty() ? "speed ratio " + std::to_string(sent_ratio_) + " %" : faults);
    s.add("controller", endpoint_);
    s.add("speed ratio wanted (%)", last_decision_.ratio_percent);
    s.add("speed ratio sent (%)", sent_ratio_);
    s.add("speed ratio read back (%)", readback_);
    s.add("operating mode", opmode_);
    s.add("sets accepted", sets_ok_);
    s.add("sets failed", sets_failed_);
    s.add("last set (ms)", last_set_.elapsed_ms);
    const auto counts = speed_rx_.counts();
    s.add("telegrams accepted", counts.accepted);
    s.add("telegrams rejected", counts.rejected);
    s.add("last rejection", counts.last_rejection);
    s.add("stops", "the safety PLC's safe I/O and SafeMove; the override only follows them");
  }

  std::unique_ptr<OverrideAdapter> adapter_;
  std::unique_ptr<RwsClient> client_;
  std::string endpoint_;
  safety_channel::TelegramSubscriber<cell_msgs::SpeedCommand> speed_rx_;
  ros::Subscriber io_sub_;
  ros::SteadyTimer timer_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  std::mutex mutex_;  // guards the adapter and the figures below
  OverrideDecision last_decision_;
  RwsResult last_set_;
  int sent_ratio_ = -1, readback_ = -1;
  std::string opmode_ = "unknown";
  std::uint64_t sets_ok_ = 0, sets_failed_ = 0;
  double readback_s_ = 1.0, last_readback_s_ = -1e9;
  // Last: destroyed first, its thread gone before anything it uses.
  std::unique_ptr<cell_model::LatestJobWorker<int>> worker_;
};

}  // namespace robot_interface

int main(int argc, char** argv)
{
  ros::init(argc, argv, "robot_interface");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<robot_interface::RwsSpeedAdapter> adapter;
  try
  {
    adapter = std::make_unique<robot_interface::RwsSpeedAdapter>(nh, pnh);
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("%s: refusing to start: %s", ros::this_node::getName().c_str(), e.what());
    return 1;
  }
  ros::AsyncSpinner spinner(2);
  spinner.start();
  ros::waitForShutdown();
  spinner.stop();
  adapter.reset();
  return 0;
}
