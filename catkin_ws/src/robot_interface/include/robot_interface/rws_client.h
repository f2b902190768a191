// A client of ABB Robot Web Services 1.0 (RobotWare 6, IRC5; Application Manual - Robot Web
// Services, 3HAC050973-001) for what the cell needs: the panel's speed ratio (the override) and
// the operating mode. HTTP with Digest authentication (cpp-httplib); the session cookies the
// controller sets after the first authenticated request are sent back, so that later requests do
// not authenticate again (the controller limits the number of sessions). ROS-free; every call has
// a connection and a read timeout and returns what went wrong instead of throwing.
//
//   GET  /rw/panel/speedratio                          -> XHTML, <span class="speedratio">N</span>
//   POST /rw/panel/speedratio?action=setspeedratio     speed-ratio=N (0..100) -> 204; auto mode only
//   GET  /rw/panel/opmode                              -> XHTML, <span class="opmode">AUTO|MANR|MANF</span>
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace httplib
{
class Client;
}

namespace robot_interface
{

struct RwsConfig
{
  std::string host = "127.0.0.1";
  int port = 80;
  std::string user = "Default User";
  std::string password;
  double connect_timeout_s = 0.5;
  double read_timeout_s = 1.0;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

struct RwsResult
{
  bool ok = false;
  int status = 0;         ///< HTTP status (0: no answer)
  std::string error;      ///< when not ok: what went wrong, for a person
  double elapsed_ms = 0;  ///< steady time of the call
};

class RwsClient
{
public:
  explicit RwsClient(const RwsConfig& config);  ///< validates; connects lazily
  ~RwsClient();
  RwsClient(const RwsClient&) = delete;
  RwsClient& operator=(const RwsClient&) = delete;

  RwsResult setSpeedRatio(int percent);  ///< refuses a value outside 0..100 without sending it
  RwsResult getSpeedRatio(int& percent);
  RwsResult getOperationMode(std::string& mode);
  /// The session cookies held (name -> value), for tests and diagnostics.
  std::map<std::string, std::string> cookies() const;

private:
  RwsResult call(const std::string& method, const std::string& path, const std::string& form, std::string* body);
  void keepCookies(const std::vector<std::string>& set_cookie_values);
  std::string cookieHeader() const;

  RwsConfig config_;
  std::unique_ptr<httplib::Client> http_;
  mutable std::mutex mutex_;  // one call at a time; guards the cookies
  std::map<std::string, std::string> cookies_;
};

/// The text of the first <span class="NAME">...</span> in an RWS XHTML answer; "" when none.
std::string rwsSpan(const std::string& body, const std::string& name);

}  // namespace robot_interface
