// A protocol-level fake of an IRC5 controller's Robot Web Services 1.0, for the tests and for
// trying the adapter without a robot: HTTP Digest authentication (RFC 2617, qop=auth, MD5) in the
// realm the controller uses, session cookies (-http-session-, ABBCX) after the first authenticated
// request, and the panel resources the adapter uses, with the documented answers:
//   GET  /rw/panel/speedratio                        200, XHTML with <span class="speedratio">
//   POST /rw/panel/speedratio?action=setspeedratio   204; 400 no/bad speed-ratio; 403 not in AUTO
//   GET  /rw/panel/opmode                            200, XHTML with <span class="opmode">
// anything else 404; no or wrong credentials 401 with a fresh Digest challenge. ROS-free.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace httplib
{
class Server;
struct Request;
}

namespace robot_interface
{

class FakeRwsController
{
public:
  static constexpr const char* kRealm = "validusers@robapi.abb";

  explicit FakeRwsController(std::map<std::string, std::string> users = { { "Default User", "robotics" } });
  ~FakeRwsController();
  /// Listens on host:port (0: any free port) on a thread of its own; returns the port, or -1.
  int start(const std::string& host = "127.0.0.1", int port = 0);
  void stop();

  int speedRatio() const;
  void setOperationMode(const std::string& mode);  ///< AUTO, MANR, MANF
  /// Every speed ratio set, in order.
  std::vector<int> history() const;
  std::size_t challenges() const { return challenges_; }  ///< 401s sent
  std::size_t sessions() const { return sessions_; }      ///< sessions opened (digest accepted)
  std::size_t requests() const { return requests_; }
  /// Each answer waits this long first (a slow controller).
  void setDelayMs(int ms) { delay_ms_ = ms; }

private:
  bool authorised(const httplib::Request& req, const std::string& method, std::string& new_session);
  std::string challenge();

  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::map<std::string, std::string> users_;
  mutable std::mutex mutex_;
  int speed_ratio_ = 100;
  std::string opmode_ = "AUTO";
  std::vector<int> history_;
  std::set<std::string> nonces_, sessions_open_;
  std::atomic<std::size_t> challenges_{ 0 }, sessions_{ 0 }, requests_{ 0 };
  std::atomic<int> delay_ms_{ 0 };
  std::uint64_t counter_ = 0;
};

/// MD5 of s as 32 lower-case hex digits (the digest scheme's hash).
std::string md5Hex(const std::string& s);

}  // namespace robot_interface
