// The HMI's HTTP API as plain functions of a request (ROS-free: the node binds it to cpp-httplib
// and to the cell's ROS interfaces through Backend). Every answer is JSON; every state-changing
// request needs a login (the HttpOnly, SameSite=Strict cookie `hmi_session`) and that login's CSRF
// token in the X-CSRF-Token header; every input is checked here, before anything reaches the cell.
//
// Endpoints (all under /api; 401 without a login, 403 without the CSRF token or the role, 400 for
// bad input, 404 for an unknown session, 429 while failed logins are limited, 409 when the cell
// refuses):
//   POST login {user, password}          -> {user, role, csrf}; sets the cookie
//   POST logout
//   GET  me                              -> {user, role, csrf}
//   GET  state                           -> LiveState::snapshot()
//   GET  strategies                      -> {strategies: [name...], uploads, recorded: [...]}: the
//                                           shipped files, then "uploaded/<name>" (uploads.h);
//                                           recorded: the database's strategies {id, name, ...}
//   POST strategies/upload {strategy: {name, text}, modules: [{name, text}...]}   (supervisor)
//                                        -> {name: "uploaded/<name>", summary, warnings}; 400 with
//                                           why and nothing stored when a check fails
//   POST strategies/from_database {id}   -> the same, for a strategy the database recorded, stored
//                                           as "uploaded/<name>.r<id>"
//   POST session/load {strategy, modality, steps?}
//   POST session/{start,pause,resume,intervene,confirm,abort}
//   POST session/parameter {step, name, value}  (within the step's limits; a fixed one: supervisor)
//   POST safety/{start,reset,enter}      -> {accepted, reason}: the safety manager's answer
//   POST alarms/ack {key}
//   GET  sessions                        -> {sessions: [...]} (the database's, newest first)
//   GET  sessions/<id>                   -> the summary: steps, times, parameters, messages, QA
//   GET  sessions/<id>/qa.csv            -> text/csv
//   GET  sessions/<id>/qa.x3p            -> the last QA measurement as ISO 25178-72 X3P
//   GET  sessions/<id>/report.html       -> the printable report (report.h)
//   GET  sessions/<id>/suggestion        -> the database's parameters for the next such part, with
//                                           the evidence (Database::suggest): the part's material and
//                                           size, its first QA's Sa, the strictest zone's target
//   GET  users                           (supervisor) -> {users: [{name, role}]}
//   POST users {name, role, password}    (supervisor)
//   GET  audit                           (supervisor) -> {audit: [...]}
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cell_hmi/auth.h"
#include "cell_hmi/live_state.h"

namespace cell_process
{
class Database;
struct Thresholds;
}

namespace cell_hmi
{

class StrategyUploads;  // uploads.h
struct UploadFile;

struct Request
{
  std::string method;  ///< GET, POST, ...
  std::string path;    ///< e.g. /api/session/start
  std::map<std::string, std::string> headers;  ///< names in lower case
  std::string body;
  std::string client;  ///< the peer's address (for the login limits)
};

struct Response
{
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::string> set_cookies;
  std::map<std::string, std::string> headers;
};

/// The cell as the HMI may reach it: only requests, which the process layer and the safety
/// manager decide.
class Backend
{
public:
  struct Answer
  {
    bool ok = false;
    std::string message;
    std::int64_t session_id = 0;
  };
  struct SessionCommand
  {
    std::string command;  ///< load, start, pause, resume, intervene, confirm, abort, set_parameter
    std::string strategy_file, modality;
    std::vector<unsigned> steps;
    unsigned step = 0;
    std::string name;
    double value = 0.0;
    std::string user;
    bool supervisor = false;
  };
  virtual ~Backend() = default;
  /// process/command; ok false with the executor's message when it refuses or is not there.
  virtual Answer sessionCommand(const SessionCommand& command) = 0;
  /// A start or reset to the safety manager (its telegram channel); waits for its answer.
  virtual Answer safetyRequest(const std::string& request, const std::string& user) = 0;
};

struct ApiOptions
{
  std::string strategies_dir;  ///< the shipped strategies (*.yaml); load takes a name from there only
  std::shared_ptr<StrategyUploads> uploads;  ///< null: no uploads ("uploaded/<name>" then unknown)
  std::shared_ptr<const cell_process::Thresholds> thresholds;  ///< the parts' targets; null: no suggestions
  std::size_t max_body_bytes = 64 * 1024;
  std::size_t max_upload_bytes = 4 * 1024 * 1024;  ///< strategies/upload (JSON: escaping makes it larger than the files)
  std::function<double()> steady_s;  ///< the clock of the login limits and sessions
  std::function<double()> wall_s;    ///< the time in the audit
};

class Api
{
public:
  Api(ApiOptions options, Backend& backend, LiveState& live, cell_process::Database& db);

  Response handle(const Request& request);
  /// The login of a request (cookie), or nothing: for the SSE stream the node serves itself.
  std::optional<Login> loginOf(const Request& request);

  /// Adds a user (name and password checked, the password hashed); throws std::invalid_argument
  /// naming the problem. Used by the API and the hmi_user tool.
  static void addUser(cell_process::Database& db, const std::string& name, Role role, const std::string& password,
                      double now_s);

private:
  Response route(const Request& request);
  Response login(const Request& request);
  Response sessionCommand(const Login& who, const std::string& command, const nlohmann::json& body);
  Response setParameter(const Login& who, const nlohmann::json& body);
  Response sessionSummary(std::int64_t id, bool report);  ///< JSON, or the report page
  Response upload(const Login& who, const UploadFile& strategy, const std::vector<UploadFile>& modules, const std::string& from,
                  const std::string& as = "");
  Response sessionCsv(std::int64_t id);
  Response sessionSuggestion(std::int64_t id);
  Response sessionX3p(std::int64_t id);
  void audit(const std::string& user, const std::string& action, const std::string& details);
  std::vector<std::string> strategies() const;
  std::string strategyFile(const std::string& name) const;  ///< "" when it is no strategy the HMI knows

  ApiOptions options_;
  Backend& backend_;
  LiveState& live_;
  cell_process::Database& db_;
  std::mutex db_mutex_;  // the database is one connection
  LoginLimiter limiter_;
  LoginSessions sessions_;
};

/// The safety manager's answer to request `id` of `sender` in one of its events' causes ("request
/// 7 from /cell_hmi (anna): start refused: a person is inside"): accepted or not, and the reason;
/// nothing when the event answers another request.
std::optional<std::pair<bool, std::string>> safetyAnswer(const std::string& cause, const std::string& sender, std::uint32_t id);

/// A session's summary as GET sessions/<id> answers it (steps, times, parameters, Sa, messages,
/// QA measurements with their patches and verdicts); nothing for an unknown id.
/// With thresholds, each measurement also has the verdict per zone (zones, verdict, judged_at).
std::optional<nlohmann::json> sessionSummaryJson(cell_process::Database& db, std::int64_t id,
                                                 const cell_process::Thresholds* thresholds = nullptr);

/// {"error": message} with `status`.
Response errorResponse(int status, const std::string& message);
/// The value of cookie `name` in a Cookie header ("" when absent).
std::string cookieValue(const std::string& cookie_header, const std::string& name);

}  // namespace cell_hmi
