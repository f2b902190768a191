#include "cell_hmi/api.h"
#include "cell_hmi/uploads.h"
#include "cell_process/qa_model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "cell_process/database.h"
#include "cell_process/qa_files.h"
#include "cell_hmi/report.h"

namespace cell_hmi
{
namespace
{

using nlohmann::json;

Response jsonResponse(int status, const json& body)
{
  Response r;
  r.status = status;
  r.body = body.dump();
  return r;
}

const std::vector<std::string> kSessionCommands = { "start", "pause", "resume", "intervene", "confirm", "abort" };
const std::vector<std::string> kSafetyRequests = { "start", "reset", "enter" };

std::optional<double> number(const json& body, const char* key)
{
  if (!body.contains(key) || !body[key].is_number())
    return std::nullopt;
  return body[key].get<double>();
}

std::string text(const json& body, const char* key)
{
  return body.contains(key) && body[key].is_string() ? body[key].get<std::string>() : std::string();
}

json optionalJson(const std::optional<double>& v) { return v ? json(*v) : json(); }

}  // namespace

std::optional<std::pair<bool, std::string>> safetyAnswer(const std::string& cause, const std::string& sender, std::uint32_t id)
{
  const std::string head = "request " + std::to_string(id) + " from " + sender;
  if (cause.compare(0, head.size(), head) != 0 || (cause.size() > head.size() && cause[head.size()] != ' ' && cause[head.size()] != ':'))
    return std::nullopt;
  const auto colon = cause.find(": ", head.size());
  if (colon == std::string::npos)
    return std::nullopt;
  const std::string what = cause.substr(colon + 2);
  const auto refused = what.find("refused");
  if (refused != std::string::npos)
  {
    const auto why = what.find("refused: ");
    return std::make_pair(false, why == std::string::npos ? what : what.substr(why + 9));
  }
  return std::make_pair(true, what);
}

Response errorResponse(int status, const std::string& message) { return jsonResponse(status, { { "error", message } }); }

std::string cookieValue(const std::string& header, const std::string& name)
{
  std::size_t pos = 0;
  while (pos < header.size())
  {
    std::size_t end = header.find(';', pos);
    if (end == std::string::npos)
      end = header.size();
    std::string item = header.substr(pos, end - pos);
    const auto first = item.find_first_not_of(' ');
    item = first == std::string::npos ? "" : item.substr(first);
    if (item.compare(0, name.size() + 1, name + "=") == 0)
      return item.substr(name.size() + 1);
    pos = end + 1;
  }
  return "";
}

Api::Api(ApiOptions options, Backend& backend, LiveState& live, cell_process::Database& db)
  : options_(std::move(options)), backend_(backend), live_(live), db_(db)
{
}

void Api::addUser(cell_process::Database& db, const std::string& name, Role role, const std::string& password, double now_s)
{
  if (const std::string p = userNameProblem(name); !p.empty())
    throw std::invalid_argument(p);
  if (const std::string p = passwordProblem(password); !p.empty())
    throw std::invalid_argument(p);
  if (db.user(name))
    throw std::invalid_argument("user '" + name + "' exists");
  cell_process::UserRecord u;
  u.name = name;
  u.role = roleName(role);
  u.password_hash = hashPassword(password);
  u.created_s = u.updated_s = now_s;
  db.addUser(u);
}

void Api::audit(const std::string& user, const std::string& action, const std::string& details)
{
  cell_process::AuditRecord a;
  a.time_s = options_.wall_s();
  a.user = user;
  a.action = action;
  a.details = details;
  std::lock_guard<std::mutex> lock(db_mutex_);
  db_.addAudit(a);
}

std::optional<Login> Api::loginOf(const Request& request)
{
  const auto c = request.headers.find("cookie");
  if (c == request.headers.end())
    return std::nullopt;
  const std::string token = cookieValue(c->second, "hmi_session");
  if (token.empty())
    return std::nullopt;
  return sessions_.find(token, options_.steady_s());
}

std::vector<std::string> Api::strategies() const
{
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(options_.strategies_dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".yaml")
      out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  if (options_.uploads)
    for (const auto& n : options_.uploads->names())
      out.push_back("uploaded/" + n);
  return out;
}

std::string Api::strategyFile(const std::string& name) const
{
  const std::vector<std::string> known = strategies();
  if (std::find(known.begin(), known.end(), name) == known.end())
    return "";
  if (name.rfind("uploaded/", 0) == 0)
    return options_.uploads->path(name.substr(9));
  return (std::filesystem::path(options_.strategies_dir) / (name + ".yaml")).string();
}

Response Api::upload(const Login& who, const UploadFile& strategy, const std::vector<UploadFile>& modules, const std::string& from,
                     const std::string& as)
{
  if (!options_.uploads)
    return errorResponse(404, "this HMI takes no uploads (no uploads folder configured)");
  try
  {
    const UploadResult r = options_.uploads->store(strategy, modules, as);
    audit(who.user, "strategy stored", "uploaded/" + r.name + " from " + from + ": " + r.summary);
    return jsonResponse(200, { { "name", "uploaded/" + r.name }, { "summary", r.summary }, { "warnings", r.warnings } });
  }
  catch (const UploadError& e)
  {
    audit(who.user, "strategy refused", from + ": " + e.what());
    return errorResponse(400, e.what());
  }
}

Response Api::handle(const Request& request)
{
  try
  {
    Response r = route(request);
    r.headers["Cache-Control"] = "no-store";
    return r;
  }
  catch (const cell_process::DatabaseError& e)
  {
    return errorResponse(503, std::string("the database: ") + e.what());
  }
  catch (const std::exception& e)
  {
    return errorResponse(500, e.what());
  }
}

Response Api::login(const Request& request)
{
  json body = json::parse(request.body, nullptr, false);
  if (body.is_discarded() || !body.is_object())
    return errorResponse(400, "the body is not a JSON object");
  const std::string user = text(body, "user"), password = text(body, "password");
  if (user.empty() || password.empty() || user.size() > 64 || password.size() > 256)
    return errorResponse(400, "user and password are needed");
  const double now = options_.steady_s();
  if (const double wait = limiter_.waitS(user, request.client, now); wait > 0.0)
  {
    Response r = errorResponse(429, "too many failed logins: wait " + std::to_string(static_cast<int>(std::ceil(wait))) + " s");
    r.headers["Retry-After"] = std::to_string(static_cast<int>(std::ceil(wait)));
    return r;
  }
  std::optional<cell_process::UserRecord> record;
  {
    std::lock_guard<std::mutex> lock(db_mutex_);
    record = db_.user(user);
  }
  const std::optional<Role> role = record ? parseRole(record->role) : std::nullopt;
  // An unknown name costs a hash too: the answer's time does not tell which names exist.
  const bool ok = record && role ? verifyPassword(record->password_hash, password)
                                 : (verifyPassword(hashPassword("not a user's password"), password), false);
  if (!ok)
  {
    limiter_.failed(user, request.client, options_.steady_s());
    audit(user, "login failed", "from " + request.client);
    return errorResponse(401, "wrong user name or password");
  }
  limiter_.succeeded(user, request.client);
  const std::string token = sessions_.open(user, *role, options_.steady_s());
  const auto login = sessions_.find(token, options_.steady_s());
  audit(user, "login", "from " + request.client);
  Response r = jsonResponse(200, { { "user", user }, { "role", roleName(*role) }, { "csrf", login->csrf } });
  r.set_cookies.push_back("hmi_session=" + token + "; Path=/; HttpOnly; SameSite=Strict");
  return r;
}

Response Api::route(const Request& request)
{
  const std::string& path = request.path;
  const bool post = request.method == "POST";
  if (request.method != "GET" && !post)
    return errorResponse(405, "method not allowed");
  const std::size_t max_body = path == "/api/strategies/upload" ? options_.max_upload_bytes : options_.max_body_bytes;
  if (request.body.size() > max_body)
    return errorResponse(413, "the body is larger than " + std::to_string(max_body) + " bytes");
  if (path == "/api/login" && post)
    return login(request);

  const std::optional<Login> who = loginOf(request);
  if (!who)
    return errorResponse(401, "not logged in");
  if (post)
  {
    const auto csrf = request.headers.find("x-csrf-token");
    if (csrf == request.headers.end() || !sameSecret(csrf->second, who->csrf))
      return errorResponse(403, "the request has no valid CSRF token");
  }
  json body = json::object();
  if (post && !request.body.empty())
  {
    body = json::parse(request.body, nullptr, false);
    if (body.is_discarded() || !body.is_object())
      return errorResponse(400, "the body is not a JSON object");
  }
  const bool supervisor = who->role == Role::Supervisor;

  if (path == "/api/me" && !post)
    return jsonResponse(200, { { "user", who->user }, { "role", roleName(who->role) }, { "csrf", who->csrf } });
  if (path == "/api/logout" && post)
  {
    sessions_.close(cookieValue(request.headers.at("cookie"), "hmi_session"));
    audit(who->user, "logout", "");
    Response r = jsonResponse(200, { { "ok", true } });
    r.set_cookies.push_back("hmi_session=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0");
    return r;
  }
  if (path == "/api/state" && !post)
    return jsonResponse(200, live_.snapshot());
  if (path == "/api/strategies" && !post)
  {
    std::vector<cell_process::StrategySummary> recorded;
    {
      std::lock_guard<std::mutex> lock(db_mutex_);
      recorded = db_.strategies();
    }
    json rec = json::array();
    for (const auto& r : recorded)
      rec.push_back({ { "id", r.id }, { "name", r.name }, { "created_s", r.created_s }, { "modules", r.module_count },
                      { "content_hash", r.content_hash } });
    return jsonResponse(200, { { "strategies", strategies() }, { "uploads", static_cast<bool>(options_.uploads) }, { "recorded", rec } });
  }
  if (path == "/api/strategies/upload" && post)
  {
    // A strategy sets every parameter's value, limits and whether an operator may edit it.
    if (!supervisor)
      return errorResponse(403, "only a supervisor uploads strategies (they set the parameters an operator may not)");
    auto file = [](const json& j) -> std::optional<UploadFile> {
      if (!j.is_object() || !j.contains("name") || !j["name"].is_string() || !j.contains("text") || !j["text"].is_string())
        return std::nullopt;
      return UploadFile{ j["name"].get<std::string>(), j["text"].get<std::string>() };
    };
    const auto strategy = body.contains("strategy") ? file(body["strategy"]) : std::nullopt;
    if (!strategy)
      return errorResponse(400, "strategy is {name, text}: the strategy file");
    if (!body.contains("modules") || !body["modules"].is_array())
      return errorResponse(400, "modules is a list of {name, text}: the RAPID module files");
    std::vector<UploadFile> modules;
    for (const auto& m : body["modules"])
    {
      const auto f = file(m);
      if (!f)
        return errorResponse(400, "modules is a list of {name, text}: the RAPID module files");
      modules.push_back(*f);
    }
    return upload(*who, *strategy, modules, "an upload of " + strategy->name.substr(0, 80));
  }
  if (path == "/api/strategies/from_database" && post)
  {
    if (!body.contains("id") || !body["id"].is_number_integer())
      return errorResponse(400, "id is the database's strategy id");
    std::optional<cell_process::StrategyRecord> record;
    {
      std::lock_guard<std::mutex> lock(db_mutex_);
      record = db_.strategy(body["id"].get<std::int64_t>());
    }
    if (!record)
      return errorResponse(404, "no strategy " + std::to_string(body["id"].get<std::int64_t>()) + " in the database");
    std::vector<UploadFile> modules;
    for (const auto& m : record->modules)
      modules.push_back({ m.file_name, m.text });
    // Stored under a name of its own ("<name>.r<id>"): a strategy the cell ran once, run again as
    // it was, never replacing an upload (an operator may do this; an upload is a supervisor's).
    return upload(*who, { record->name + ".yaml", record->yaml }, modules, "the database's strategy " + std::to_string(record->id),
                  record->name + ".r" + std::to_string(record->id));
  }
  if (path == "/api/session/load" && post)
    return sessionCommand(*who, "load", body);
  if (path == "/api/session/parameter" && post)
    return setParameter(*who, body);
  if (path.rfind("/api/session/", 0) == 0 && post)
  {
    const std::string command = path.substr(std::string("/api/session/").size());
    if (std::find(kSessionCommands.begin(), kSessionCommands.end(), command) == kSessionCommands.end())
      return errorResponse(404, "no session command '" + command + "'");
    return sessionCommand(*who, command, body);
  }
  if (path.rfind("/api/safety/", 0) == 0 && post)
  {
    const std::string request_name = path.substr(std::string("/api/safety/").size());
    if (std::find(kSafetyRequests.begin(), kSafetyRequests.end(), request_name) == kSafetyRequests.end())
      return errorResponse(404, "no safety request '" + request_name + "'");
    const Backend::Answer a = backend_.safetyRequest(request_name, who->user);
    audit(who->user, "safety " + request_name, a.ok ? "accepted" : "refused: " + a.message);
    return jsonResponse(a.ok ? 200 : 409, { { "accepted", a.ok }, { "reason", a.message } });
  }
  if (path == "/api/alarms/ack" && post)
  {
    const std::string key = text(body, "key");
    if (key.empty() || key.size() > 200)
      return errorResponse(400, "which alarm ('key')?");
    if (!live_.acknowledgeAlarm(key, who->user, options_.wall_s() * 1e3))
      return errorResponse(404, "no unacknowledged alarm '" + key + "'");
    audit(who->user, "alarm acknowledged", key);
    return jsonResponse(200, { { "ok", true } });
  }
  if (path == "/api/sessions" && !post)
  {
    cell_process::SessionFilter filter;
    filter.limit = 200;
    std::vector<cell_process::SessionSummary> list;
    {
      std::lock_guard<std::mutex> lock(db_mutex_);
      list = db_.sessions(filter);
    }
    json out = json::array();
    for (const auto& s : list)
      out.push_back({ { "id", s.id }, { "part", s.part_name }, { "material", s.material }, { "strategy", s.strategy_name },
                      { "modality", s.modality }, { "state", s.state }, { "user", s.user }, { "started_s", s.started_s },
                      { "ended_s", optionalJson(s.ended_s) }, { "step_runs", s.step_runs },
                      { "last_mean_sa_um", optionalJson(s.last_mean_sa_um) } });
    return jsonResponse(200, { { "sessions", out } });
  }
  if (path.rfind("/api/sessions/", 0) == 0 && !post)
  {
    std::string rest = path.substr(std::string("/api/sessions/").size());
    const auto endsWith = [&](const std::string& tail) {
      return rest.size() > tail.size() && rest.compare(rest.size() - tail.size(), tail.size(), tail) == 0;
    };
    const bool csv = endsWith("/qa.csv"), x3p = endsWith("/qa.x3p"), report = endsWith("/report.html"),
               suggestion = endsWith("/suggestion");
    if (csv || x3p)
      rest.resize(rest.size() - 7);
    if (report)
      rest.resize(rest.size() - 12);
    if (suggestion)
      rest.resize(rest.size() - 11);
    if (rest.empty() || rest.size() > 18 || rest.find_first_not_of("0123456789") != std::string::npos)
      return errorResponse(400, "a session id is a positive number");
    const std::int64_t id = std::stoll(rest);
    if (suggestion)
      return sessionSuggestion(id);
    return csv ? sessionCsv(id) : x3p ? sessionX3p(id) : sessionSummary(id, report);
  }
  if (path == "/api/users" || path == "/api/audit")
  {
    if (!supervisor)
      return errorResponse(403, "only a supervisor manages users and reads the audit trail");
    if (path == "/api/audit" && !post)
    {
      std::vector<cell_process::AuditRecord> records;
      {
        std::lock_guard<std::mutex> lock(db_mutex_);
        records = db_.audit(0.0, 500);
      }
      json out = json::array();
      for (const auto& a : records)
        out.push_back({ { "time_s", a.time_s }, { "user", a.user }, { "action", a.action }, { "details", a.details } });
      return jsonResponse(200, { { "audit", out } });
    }
    if (path == "/api/users" && !post)
    {
      std::vector<cell_process::UserRecord> users;
      {
        std::lock_guard<std::mutex> lock(db_mutex_);
        users = db_.users();
      }
      json out = json::array();
      for (const auto& u : users)
        out.push_back({ { "name", u.name }, { "role", u.role } });  // never the hash
      return jsonResponse(200, { { "users", out } });
    }
    if (path == "/api/users" && post)
    {
      const std::optional<Role> role = parseRole(text(body, "role"));
      if (!role)
        return errorResponse(400, "a role is 'operator' or 'supervisor'");
      try
      {
        std::lock_guard<std::mutex> lock(db_mutex_);
        addUser(db_, text(body, "name"), *role, text(body, "password"), options_.wall_s());
      }
      catch (const std::invalid_argument& e)
      {
        return errorResponse(400, e.what());
      }
      audit(who->user, "user added", text(body, "name") + " as " + roleName(*role));
      return jsonResponse(200, { { "ok", true } });
    }
  }
  return errorResponse(404, "no such endpoint: " + request.method + " " + path);
}

Response Api::sessionCommand(const Login& who, const std::string& command, const json& body)
{
  Backend::SessionCommand c;
  c.command = command;
  c.user = who.user;
  c.supervisor = who.role == Role::Supervisor;
  if (command == "load")
  {
    const std::string name = text(body, "strategy");
    c.strategy_file = strategyFile(name);
    if (c.strategy_file.empty())
      return errorResponse(400, "no strategy '" + name.substr(0, 80) + "' (a shipped one or uploaded/<name>)");
    c.modality = text(body, "modality");
    if (c.modality.empty())
      c.modality = "cascade";
    if (c.modality != "cascade" && c.modality != "single")
      return errorResponse(400, "modality is 'cascade' or 'single'");
    if (body.contains("steps"))
    {
      if (!body["steps"].is_array() || body["steps"].size() > 100)
        return errorResponse(400, "steps is a list of step indices");
      for (const auto& s : body["steps"])
      {
        if (!s.is_number_unsigned() || s.get<unsigned>() >= 100)
          return errorResponse(400, "steps is a list of step indices");
        c.steps.push_back(s.get<unsigned>());
      }
    }
    if (c.modality == "single" && c.steps.empty())
      return errorResponse(400, "single steps: choose the steps");
  }
  const Backend::Answer a = backend_.sessionCommand(c);
  audit(who.user, "session " + command, (c.strategy_file.empty() ? "" : c.strategy_file + " ") + (a.ok ? "ok" : "refused: " + a.message));
  if (!a.ok)
    return errorResponse(409, a.message);
  return jsonResponse(200, { { "ok", true }, { "message", a.message }, { "session_id", a.session_id } });
}

Response Api::setParameter(const Login& who, const json& body)
{
  const std::optional<double> step = number(body, "step"), value = number(body, "value");
  const std::string name = text(body, "name");
  if (!step || !value || name.empty() || !std::isfinite(*value) || *step < 0 || *step != std::floor(*step))
    return errorResponse(400, "step (an index), name and a finite value are needed");
  // The limits as the session executor published them: checked here first, and by it again.
  const json session = live_.part("session");
  if (!session.is_object() || !session.contains("steps"))
    return errorResponse(409, "no session is loaded");
  const auto& steps = session["steps"];
  if (*step >= static_cast<double>(steps.size()))
    return errorResponse(400, "the session has no step " + std::to_string(static_cast<long>(*step)));
  const json& s = steps[static_cast<std::size_t>(*step)];
  const auto& names = s["parameters"];
  for (const auto& p : names)
  {
    if (p["name"] != name)
      continue;
    if (!p["editable"].get<bool>() && who.role != Role::Supervisor)
      return errorResponse(403, "'" + name + "' is fixed by the strategy: only a supervisor may change it");
    const double lo = p["min"].get<double>(), hi = p["max"].get<double>();
    if (*value < lo || *value > hi)
    {
      std::ostringstream m;
      m << "'" << name << "' must be within [" << lo << ", " << hi << "]";
      return errorResponse(400, m.str());
    }
    Backend::SessionCommand c;
    c.command = "set_parameter";
    c.step = static_cast<unsigned>(*step);
    c.name = name;
    c.value = *value;
    c.user = who.user;
    c.supervisor = who.role == Role::Supervisor;
    const Backend::Answer a = backend_.sessionCommand(c);
    std::ostringstream d;
    d << "step " << c.step << " " << name << " = " << *value << (a.ok ? "" : " refused: " + a.message);
    audit(who.user, "parameter", d.str());
    if (!a.ok)
      return errorResponse(409, a.message);
    return jsonResponse(200, { { "ok", true }, { "message", a.message } });
  }
  return errorResponse(400, "step " + std::to_string(static_cast<long>(*step)) + " has no parameter '" + name + "'");
}

namespace
{

/// The go/no-go verdict per zone of a measurement, against the part's thresholds at the QA step's
/// own target (its parameter target_sa_um, as the session judged it; else the zones' targets):
/// {zones: [{zone, mean_sa_um, max_sa_um, patches, verdict, target_sa_um, warn_sa_um, fail_sa_um}],
/// verdict, judged_at}; nothing without thresholds for the part.
std::optional<json> zoneVerdictsJson(const cell_process::StoredQaMeasurement& m, const cell_process::SessionDetail& d,
                                     const cell_process::Thresholds* thresholds)
{
  if (!thresholds)
    return std::nullopt;
  const auto part = thresholds->parts.find(d.part.name);
  if (part == thresholds->parts.end())
    return std::nullopt;
  try
  {
    cell_process::PartThresholds bands = part->second;
    std::string judged_at = "the zones' own targets";
    for (const auto& s : d.steps)
      if (s.run.id == m.step_run_id)
        if (const auto t = s.run.parameters.find("target_sa_um"); t != s.run.parameters.end())
        {
          bands = cell_process::withTarget(part->second, t->second);  // throws for a target out of range
          judged_at = "the step's target " + cell_process::formatValue(t->second) + " um";
        }
    const std::vector<cell_process::ZoneVerdict> zones = cell_process::judgeMeasurement(m.measurement, bands);
    json out = json::array();
    for (const auto& z : zones)
    {
      const cell_process::ZoneBands& b = bands.bands.at(z.zone);
      out.push_back({ { "zone", z.zone }, { "mean_sa_um", std::isfinite(z.mean_sa_um) ? json(z.mean_sa_um) : json() },
                      { "max_sa_um", std::isfinite(z.max_sa_um) ? json(z.max_sa_um) : json() }, { "patches", z.patches },
                      { "verdict", cell_process::verdictName(z.verdict) }, { "target_sa_um", b.target_sa_um },
                      { "warn_sa_um", b.warn_sa_um }, { "fail_sa_um", b.fail_sa_um } });
    }
    return json{ { "zones", out }, { "verdict", cell_process::verdictName(cell_process::overallVerdict(zones)) },
                 { "judged_at", judged_at } };
  }
  catch (const std::exception& e)
  {
    return json{ { "zones_error", e.what() } };  // e.g. a patch of a zone the thresholds do not know
  }
}

}  // namespace

std::optional<json> sessionSummaryJson(cell_process::Database& db, std::int64_t id, const cell_process::Thresholds* thresholds)
{
  if (!db.sessionRecord(id))
    return std::nullopt;
  const cell_process::SessionDetail d = db.session(id);
  const std::vector<cell_process::StoredQaMeasurement> qa = db.qaMeasurements(id);
  json steps = json::array();
  for (const auto& s : d.steps)
  {
    json params = json::object();
    for (const auto& [k, v] : s.run.parameters)
      params[k] = v;
    steps.push_back({ { "id", s.run.id }, { "index", s.run.index }, { "step", s.run.step_id },
                      { "phase", cell_process::phaseName(s.run.phase) }, { "tool", s.run.tool }, { "state", s.run.state },
                      { "started_s", s.run.started_s }, { "ended_s", optionalJson(s.run.ended_s) }, { "parameters", params },
                      { "reason", s.run.reason }, { "message", s.run.message }, { "intervention", s.run.intervention },
                      { "qa_mean_sa_um", optionalJson(s.qa_mean_sa_um) }, { "sa_before_um", optionalJson(s.sa_before_um) },
                      { "sa_after_um", optionalJson(s.sa_after_um) } });
  }
  json messages = json::array();
  for (const auto& m : d.messages)
    messages.push_back({ { "time_s", m.time_s }, { "severity", cell_process::severityName(m.severity) }, { "source", m.source },
                         { "text", m.text } });
  json measurements = json::array();
  for (const auto& m : qa)
  {
    json patches = json::array();
    for (std::size_t i = 0; i < m.measurement.patches.size(); ++i)
    {
      const auto& p = m.measurement.patches[i];
      const auto& v = i < m.verdicts.size() ? m.verdicts[i] : std::optional<cell_process::Verdict>();
      patches.push_back({ { "row", p.row }, { "col", p.col }, { "x_m", p.x_m }, { "y_m", p.y_m }, { "sa_um", p.sa_um },
                          { "zone", p.zone }, { "verdict", v ? json(cell_process::verdictName(*v)) : json() } });
    }
    json measurement = { { "step_run_id", m.step_run_id }, { "step_index", m.step_index }, { "step", m.step_id },
                         { "measured_s", m.measured_s }, { "mean_sa_um", m.mean_sa_um }, { "rows", m.measurement.rows },
                         { "cols", m.measurement.cols }, { "patch_size_m", m.measurement.patch_size_m },
                         { "patches", patches } };
    if (const auto z = zoneVerdictsJson(m, d, thresholds))
      measurement.update(*z);
    measurements.push_back(measurement);
  }
  const auto& r = d.session;
  json out = { { "id", r.id },
               { "part", { { "name", d.part.name }, { "material", d.part.material }, { "size_x_m", d.part.size_x_m },
                           { "size_y_m", d.part.size_y_m } } },
               { "strategy", d.strategy ? json(d.strategy->name) : json() },
               { "modality", r.modality },
               { "state", r.state },
               { "user", r.user },
               { "cell", r.cell_id },
               { "started_s", r.started_s },
               { "ended_s", optionalJson(r.ended_s) },
               { "steps", steps },
               { "messages", messages },
               { "qa", measurements } };
  return out;
}

Response Api::sessionSummary(std::int64_t id, bool report)
{
  std::optional<json> summary;
  {
    std::lock_guard<std::mutex> lock(db_mutex_);
    summary = sessionSummaryJson(db_, id, options_.thresholds.get());
  }
  if (!summary)
    return errorResponse(404, "no session " + std::to_string(id));
  if (!report)
    return jsonResponse(200, *summary);
  Response r;
  r.content_type = "text/html; charset=utf-8";
  r.body = sessionReportHtml(*summary, "<link rel=\"stylesheet\" href=\"/report.css\">");
  return r;
}

Response Api::sessionSuggestion(std::int64_t id)
{
  if (!options_.thresholds)
    return errorResponse(404, "this HMI has no thresholds file: no suggestions");
  std::lock_guard<std::mutex> lock(db_mutex_);
  if (!db_.sessionRecord(id))
    return errorResponse(404, "no session " + std::to_string(id));
  const cell_process::SessionDetail d = db_.session(id);
  // The next part of this kind starts as this one did: its first QA measurement is the start.
  const std::vector<cell_process::StoredQaMeasurement> qa = db_.qaMeasurements(id);
  const auto first = std::min_element(qa.begin(), qa.end(), [](const auto& a, const auto& b) { return a.measured_s < b.measured_s; });
  if (first == qa.end())
    return errorResponse(409, "session " + std::to_string(id) + " has no QA measurement: the next part's starting roughness is unknown");
  if (!(d.part.size_x_m > 0.0 && d.part.size_y_m > 0.0))
    return errorResponse(409, "part '" + d.part.name + "' has no size in the database");
  const auto part = options_.thresholds->parts.find(d.part.name);
  if (part == options_.thresholds->parts.end() || part->second.bands.empty())
    return errorResponse(409, "part '" + d.part.name + "' has no QA thresholds: no target to suggest for");
  cell_process::SuggestionQuery q;
  q.material = d.part.material;
  q.size_x_m = d.part.size_x_m;
  q.size_y_m = d.part.size_y_m;
  q.current_sa_um = first->mean_sa_um;
  q.target_sa_um = std::numeric_limits<double>::infinity();
  std::string strictest;
  for (const auto& [zone, bands] : part->second.bands)
    if (bands.target_sa_um < q.target_sa_um)
    {
      q.target_sa_um = bands.target_sa_um;
      strictest = zone;
    }
  if (!(q.current_sa_um > 0.0))
    return errorResponse(409, "session " + std::to_string(id) + "'s first QA measurement has no roughness");
  const std::vector<cell_process::Suggestion> found = db_.suggest(q);
  auto terms = [](const cell_process::DistanceTerms& t) {
    return json{ { "material", t.material }, { "geometry", t.geometry }, { "sa_before", t.sa_before }, { "sa_after", t.sa_after } };
  };
  json suggestions = json::array();
  json without = json::array();
  for (const auto phase : q.phases)
  {
    const std::string name = cell_process::phaseName(phase);
    const auto s = std::find_if(found.begin(), found.end(), [&](const auto& x) { return x.phase == name; });
    if (s == found.end())
    {
      without.push_back(name);
      continue;
    }
    json evidence = json::array();
    for (const auto& e : s->evidence)
      evidence.push_back({ { "session_id", e.session_id }, { "step_run_id", e.step_run_id }, { "part", e.part_name },
                           { "material", e.material }, { "size_x_m", e.size_x_m }, { "size_y_m", e.size_y_m },
                           { "sa_before_um", e.sa_before_um }, { "sa_after_um", e.sa_after_um }, { "started_s", e.started_s },
                           { "distance", e.distance }, { "terms", terms(e.terms) } });
    suggestions.push_back({ { "phase", s->phase }, { "parameters", s->parameters }, { "session_id", s->session_id },
                            { "step_run_id", s->step_run_id }, { "distance", s->distance }, { "sa_before_um", s->sa_before_um },
                            { "sa_after_um", s->sa_after_um }, { "terms", terms(s->terms) }, { "evidence", evidence } });
  }
  return jsonResponse(200, { { "query",
                               { { "part", d.part.name }, { "material", q.material }, { "size_x_m", q.size_x_m },
                                 { "size_y_m", q.size_y_m }, { "current_sa_um", q.current_sa_um },
                                 { "current_from", "the first QA measurement (step " + first->step_id + ")" },
                                 { "target_sa_um", q.target_sa_um }, { "target_from", "zone " + strictest + "'s target" } } },
                             { "suggestions", suggestions },
                             { "without", without } });
}

Response Api::sessionX3p(std::int64_t id)
{
  // exportQaX3p writes a file (a zip): a private temporary one, read back and removed.
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("cell_hmi_" + randomToken(8) + ".x3p");
  std::int64_t run = 0;
  {
    std::lock_guard<std::mutex> lock(db_mutex_);
    if (!db_.sessionRecord(id))
      return errorResponse(404, "no session " + std::to_string(id));
    if (db_.qaMeasurements(id).empty())
      return errorResponse(404, "session " + std::to_string(id) + " has no QA measurement yet");
    run = cell_process::exportQaX3p(db_, id, file.string());
  }
  std::ifstream in(file, std::ios::binary);
  Response r;
  r.body.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  in.close();
  std::error_code ec;
  std::filesystem::remove(file, ec);
  r.content_type = "application/octet-stream";
  r.headers["Content-Disposition"] =
      "attachment; filename=\"session_" + std::to_string(id) + "_run_" + std::to_string(run) + ".x3p\"";
  return r;
}

Response Api::sessionCsv(std::int64_t id)
{
  std::ostringstream csv;
  {
    std::lock_guard<std::mutex> lock(db_mutex_);
    if (!db_.sessionRecord(id))
      return errorResponse(404, "no session " + std::to_string(id));
    cell_process::writeQaCsv(csv, cell_process::qaCsvRows(db_, id));
  }
  Response r;
  r.content_type = "text/csv";
  r.body = csv.str();
  r.headers["Content-Disposition"] = "attachment; filename=\"session_" + std::to_string(id) + "_qa.csv\"";
  return r;
}

}  // namespace cell_hmi
