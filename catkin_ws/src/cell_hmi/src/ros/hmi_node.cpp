// cell_hmi: the cell's HMI, a web application served by a node of its own (never in the safety
// chain's process: a web server must not be able to stall or crash it). It only reads the cell's
// state and *requests*: sessions through the session executor (process/command), starts and resets
// through the safety manager's telegram channel (safety/request_telegram, on its allow-list), which
// decides.
//
// Subscribes: process/session, process/messages, safety/state, safety/events, safety/phase,
//             depth_safety/distance, cell/io, scanner_zones/state, /gestures/state.
// Serves:     http://~address:~port/ : the pages (~www_dir), the API (api.h), and /api/events, a
//             Server-Sent Events stream of LiveState's changes.
// Parameters: ~address (127.0.0.1; another address is a warning), ~port (8080), ~www_dir,
//             ~strategies_dir, ~database_url, ~key_file, ~safety_manager (/safety_manager),
//             ~answer_timeout_s (3), ~initial_password_file (written with a new supervisor's
//             password when the database has no user; "" = none), ~uploads_dir (uploaded
//             strategies are stored here; "" = no uploads) with ~catalogue_file and
//             ~thresholds_file (the checks an upload passes, as the session executor's; the
//             thresholds also give the suggestions' targets).
#include <ros/ros.h>

#include <cell_msgs/SafetyRequest.h>
#include <cell_msgs/SessionCommand.h>
#include <std_msgs/String.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>

#include "cell_hmi/api.h"
#include "cell_hmi/uploads.h"
#include "cell_process/database.h"
#include "ros_json.h"
#include "safety_channel/ros_channel.h"
#include "safety_channel/ros_node.h"
#include "safety_channel/ros_params.h"

// Last: httplib.h brings <resolv.h>, whose macro _res breaks Eigen's headers (cell_process) after it.
#include <httplib.h>

namespace cell_hmi
{
namespace
{

double wallMs() { return std::chrono::duration<double, std::milli>(std::chrono::system_clock::now().time_since_epoch()).count(); }
double wallS() { return wallMs() * 1e-3; }

/// The cell through ROS: the session executor's service and the safety manager's channel.
class RosBackend : public Backend
{
public:
  RosBackend(ros::NodeHandle& nh, const safety_channel::Key& key, const std::string& safety_manager, double answer_timeout_s)
    : nh_(nh), answer_timeout_s_(answer_timeout_s), sender_(ros::this_node::getName())
  {
    safety_tx_.start(nh_, "safety/request_telegram", sender_, key, safety_manager);
  }

  Answer sessionCommand(const SessionCommand& c) override
  {
    cell_msgs::SessionCommand srv;
    srv.request.command = c.command;
    srv.request.strategy_file = c.strategy_file;
    srv.request.modality = c.modality;
    srv.request.steps = c.steps;
    srv.request.step = c.step;
    srv.request.name = c.name;
    srv.request.value = c.value;
    srv.request.user = c.user;
    srv.request.supervisor = c.supervisor;
    ros::ServiceClient client = nh_.serviceClient<cell_msgs::SessionCommand>("process/command");
    if (!client.exists())
      return { false, "the session executor (process/command) is not running", 0 };
    if (!client.call(srv))
      return { false, "the session executor did not answer", 0 };
    return { static_cast<bool>(srv.response.ok), srv.response.message, srv.response.session_id };
  }

  Answer safetyRequest(const std::string& request, const std::string& user) override
  {
    cell_msgs::SafetyRequest r;
    r.header.stamp = ros::Time::now();
    // The Api passes only start, reset and enter.
    r.request = request == "reset" ? cell_msgs::SafetyRequest::RESET :
                request == "enter" ? cell_msgs::SafetyRequest::ENTER : cell_msgs::SafetyRequest::START;
    r.source = "HMI user " + user;
    std::unique_lock<std::mutex> lock(mutex_);
    r.id = ++next_id_;
    waiting_[r.id].reset();
    lock.unlock();
    if (!safety_tx_.publish(r))
    {
      lock.lock();
      waiting_.erase(r.id);
      return { false, "the safety manager's request channel is not up: " + safety_tx_.status(), 0 };
    }
    lock.lock();
    const bool answered = cv_.wait_for(lock, std::chrono::duration<double>(answer_timeout_s_), [&] { return waiting_[r.id].has_value(); });
    const auto answer = waiting_[r.id];
    waiting_.erase(r.id);
    if (!answered)
      return { false, "the safety manager did not answer within " + std::to_string(answer_timeout_s_) + " s", 0 };
    return { answer->first, answer->second, 0 };
  }

  /// Every safety event: an answer to a waiting request wakes it.
  void onEvent(const std::string& cause)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, answer] : waiting_)
      if (!answer)
        if (auto a = safetyAnswer(cause, sender_, id))
        {
          answer = a;
          cv_.notify_all();
        }
  }

private:
  ros::NodeHandle nh_;
  double answer_timeout_s_;
  std::string sender_;
  safety_channel::TelegramPublisher<cell_msgs::SafetyRequest> safety_tx_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint32_t next_id_ = 0;
  std::map<std::uint32_t, std::optional<std::pair<bool, std::string>>> waiting_;
};

bool loopback(const std::string& address) { return address == "127.0.0.1" || address == "::1" || address == "localhost"; }

Request toRequest(const httplib::Request& req)
{
  Request r;
  r.method = req.method;
  r.path = req.path;
  r.body = req.body;
  r.client = req.remote_addr;
  for (const auto& [k, v] : req.headers)
  {
    std::string name = k;
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    r.headers[name] = v;
  }
  return r;
}

void fromResponse(const Response& r, httplib::Response& res)
{
  res.status = r.status;
  for (const auto& c : r.set_cookies)
    res.headers.emplace("Set-Cookie", c);
  for (const auto& [k, v] : r.headers)
    res.set_header(k, v);
  res.set_content(r.body, r.content_type);
}

}  // namespace

class HmiNode
{
public:
  HmiNode() : pnh_("~")
  {
    const std::string name = ros::this_node::getName();
    try
    {
      safety_channel::refuseUnknownParameters(pnh_, name,
                                              { "address", "port", "www_dir", "strategies_dir", "database_url", "key_file",
                                                "safety_manager", "answer_timeout_s", "initial_password_file", "uploads_dir",
                                                "catalogue_file", "thresholds_file" });
    }
    catch (const std::invalid_argument& e)
    {
      safety_channel::failStartup(name, e.what());
    }
    pnh_.param<std::string>("address", address_, "127.0.0.1");
    pnh_.param("port", port_, 8080);
    std::string www, strategies, url, safety_manager, initial_password_file;
    double answer_timeout_s = 3.0;
    pnh_.param<std::string>("www_dir", www, "");
    pnh_.param<std::string>("strategies_dir", strategies, "");
    pnh_.param<std::string>("database_url", url, "");
    pnh_.param<std::string>("safety_manager", safety_manager, "/safety_manager");
    pnh_.param("answer_timeout_s", answer_timeout_s, answer_timeout_s);
    pnh_.param<std::string>("initial_password_file", initial_password_file, "");
    std::string uploads_dir, catalogue_file, thresholds_file;
    pnh_.param<std::string>("uploads_dir", uploads_dir, "");
    pnh_.param<std::string>("catalogue_file", catalogue_file, "");
    pnh_.param<std::string>("thresholds_file", thresholds_file, "");
    if (!(port_ > 0 && port_ < 65536))
      safety_channel::failStartup(name, "parameter ~port must be in 1..65535");
    if (!std::filesystem::is_directory(www) || !std::filesystem::exists(std::filesystem::path(www) / "index.html"))
      safety_channel::failStartup(name, "parameter ~www_dir: no index.html in '" + www + "'");
    if (!std::filesystem::is_directory(strategies))
      safety_channel::failStartup(name, "parameter ~strategies_dir: not a folder: '" + strategies + "'");
    if (!(answer_timeout_s > 0.0 && answer_timeout_s <= 30.0))
      safety_channel::failStartup(name, "parameter ~answer_timeout_s must be in (0, 30]");
    safety_channel::Key key;
    try
    {
      key = safety_channel::loadKeyFromParam(pnh_);
      db_ = cell_process::Database::open(url);
      if (db_->users().empty() && !initial_password_file.empty())
        makeFirstSupervisor(initial_password_file);
    }
    catch (const std::exception& e)
    {
      safety_channel::failStartup(name, e.what());
    }
    ApiOptions options;
    try
    {
      if (!thresholds_file.empty())
        options.thresholds = std::make_shared<const cell_process::Thresholds>(cell_process::loadThresholds(thresholds_file));
      if (!uploads_dir.empty())
      {
        if (catalogue_file.empty() || !options.thresholds)
          throw std::invalid_argument("parameter ~uploads_dir needs ~catalogue_file and ~thresholds_file (an upload's checks)");
        options.uploads = std::make_shared<StrategyUploads>(uploads_dir, cell_process::Catalogue::load(catalogue_file),
                                                            *options.thresholds);
      }
    }
    catch (const std::exception& e)
    {
      safety_channel::failStartup(name, e.what());
    }
    backend_ = std::make_unique<RosBackend>(nh_, key, safety_manager, answer_timeout_s);
    options.strategies_dir = strategies;
    options.steady_s = [] { return safety_channel::steadyNow(); };
    options.wall_s = wallS;
    options_max_upload_ = options.max_upload_bytes + 1;  // the Api answers 413 itself, naming the limit
    api_ = std::make_unique<Api>(options, *backend_, live_, *db_);

    subscribe<cell_msgs::SessionState>("process/session", "session", 0.0);
    subscribe<cell_msgs::SafetyState>("safety/state", "safety", 0.05);
    subscribe<cell_msgs::FusedDistance>("depth_safety/distance", "distance", 0.05);
    subscribe<cell_msgs::CellIO>("cell/io", "io", 0.05);
    subscribe<cell_msgs::ScannerZones>("scanner_zones/state", "scanners", 0.05);
    subs_.push_back(nh_.subscribe<std_msgs::String>("/gestures/state", 5, [this](const std_msgs::StringConstPtr& m) {
      safety_channel::guarded("cell_hmi", "gestures", [&] { live_.set("gestures", { { "state", m->data } }, wallMs()); });
    }));
    subs_.push_back(nh_.subscribe<cell_msgs::ProcessMessage>("process/messages", 100, [this](const cell_msgs::ProcessMessageConstPtr& m) {
      safety_channel::guarded("cell_hmi", "process message", [&] { live_.addMessage(toJson(*m), wallMs()); });
    }));
    subs_.push_back(nh_.subscribe<cell_msgs::SafetyEvent>("safety/events", 100, [this](const cell_msgs::SafetyEventConstPtr& m) {
      safety_channel::guarded("cell_hmi", "safety event", [&] {
        backend_->onEvent(m->cause);
        live_.addMessage(toJson(*m), wallMs());
      });
    }));
    serve(www);
  }

  ~HmiNode()
  {
    stopping_ = true;
    live_.close();
    server_.stop();
    if (thread_.joinable())
      thread_.join();
  }

private:
  void makeFirstSupervisor(const std::string& file)
  {
    const std::string password = randomToken(12);
    Api::addUser(*db_, "supervisor", Role::Supervisor, password, wallS());
    std::filesystem::create_directories(std::filesystem::path(file).parent_path());
    const mode_t old = umask(077);
    std::ofstream(file) << "supervisor " << password << "\n";
    umask(old);
    ROS_WARN("cell_hmi: the database had no user: made 'supervisor', its password is in %s (only this user can read it); "
             "add users in the HMI and remove the file",
             file.c_str());
  }

  // What makes a message of a fast topic news at once (the throttle below lets it through):
  // the safety state's state and rule; for the other topics nothing but time.
  static std::string changeKey(const cell_msgs::SafetyState& m) { return m.state + '\n' + m.rule; }
  template <class M>
  static std::string changeKey(const M&)
  {
    return "";
  }

  template <class M>
  void subscribe(const std::string& topic, const std::string& part, double min_period_s)
  {
    subs_.push_back(nh_.subscribe<M>(topic, 1, [this, part, min_period_s](const boost::shared_ptr<const M>& m) {
      safety_channel::guarded("cell_hmi", part.c_str(), [&] {
        const double now = wallMs();
        // Fast topics (the safety state at every evaluation) at most every min_period_s, unless
        // what they say changes: the page needs an update within 200 ms, not 700 a second. Decided
        // on the message, before it is turned into JSON.
        auto& last = last_[part];
        const std::string key = changeKey(*m);
        if (last.ms > 0.0 && key == last.key && now - last.ms < min_period_s * 1e3)
          return;
        last = { key, now };
        nlohmann::json value = toJson(*m);
        updateAlarms(live_, part, value, now);
        live_.set(part, std::move(value), now);
      });
    }));
  }

  void serve(const std::string& www)
  {
    server_.new_task_queue = [] { return new httplib::ThreadPool(12); };
    server_.set_payload_max_length(options_max_upload_);
    server_.set_default_headers({ { "X-Content-Type-Options", "nosniff" },
                                  { "X-Frame-Options", "DENY" },
                                  { "Referrer-Policy", "no-referrer" },
                                  { "Content-Security-Policy", "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'" } });
    const auto api = [this](const httplib::Request& req, httplib::Response& res) { fromResponse(api_->handle(toRequest(req)), res); };
    server_.Get("/api/events", [this](const httplib::Request& req, httplib::Response& res) { events(req, res); });
    server_.Get(R"(/api/.*)", api);
    server_.Post(R"(/api/.*)", api);
    server_.set_mount_point("/", www);
    if (!loopback(address_))
      ROS_WARN("cell_hmi: listening on %s, not only this computer: anybody who reaches it can try to log in", address_.c_str());
    if (!server_.bind_to_port(address_, port_))
      safety_channel::failStartup(ros::this_node::getName(), "cannot listen on " + address_ + ":" + std::to_string(port_));
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    ROS_INFO("cell HMI: http://%s:%d/", address_ == "0.0.0.0" ? "127.0.0.1" : address_.c_str(), port_);
  }

  /// Server-Sent Events: the whole state first, then every change, a comment every 10 s.
  void events(const httplib::Request& req, httplib::Response& res)
  {
    if (!api_->loginOf(toRequest(req)))
    {
      fromResponse(errorResponse(401, "not logged in"), res);
      return;
    }
    res.set_header("Cache-Control", "no-store");
    auto sent = std::make_shared<std::uint64_t>(0);
    res.set_chunked_content_provider("text/event-stream", [this, sent](std::size_t, httplib::DataSink& sink) {
      if (stopping_)
        return false;
      std::string chunk;
      if (*sent == 0 || live_.waitNewer(*sent, 10000))
      {
        const nlohmann::json changes = *sent == 0 ? live_.snapshot() : live_.changesSince(*sent);
        *sent = changes["version"].get<std::uint64_t>();
        chunk = "data: " + changes.dump() + "\n\n";
      }
      else
        chunk = ": still here\n\n";
      return !stopping_ && sink.write(chunk.data(), chunk.size());
    });
  }

  ros::NodeHandle nh_, pnh_;
  std::string address_;
  int port_ = 8080;
  std::size_t options_max_upload_ = 1 << 20;
  std::unique_ptr<cell_process::Database> db_;
  LiveState live_;
  std::unique_ptr<RosBackend> backend_;
  std::unique_ptr<Api> api_;
  struct Last
  {
    std::string key;  // changeKey of the message passed on last
    double ms = 0.0;  // when (wall ms; 0: never)
  };
  std::map<std::string, Last> last_;  // the ROS callbacks' (one spinner thread)
  std::vector<ros::Subscriber> subs_;
  httplib::Server server_;
  std::thread thread_;
  std::atomic<bool> stopping_{ false };
};

}  // namespace cell_hmi

int main(int argc, char** argv)
{
  ros::init(argc, argv, "cell_hmi");
  try
  {
    cell_hmi::HmiNode node;
    ros::spin();
  }
  catch (const std::exception& e)
  {
    return 1;  // failStartup said why
  }
  return 0;
}
