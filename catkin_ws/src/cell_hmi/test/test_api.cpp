// The HMI's API without a network or ROS: a fake cell behind it, a real SQLite database. Logins,
// roles, CSRF, the rate limit, input checks (nothing reaches the cell when one fails), the
// after-process endpoints and the audit trail.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cell_hmi/api.h"
#include "cell_hmi/uploads.h"
#include "cell_process/database.h"
#include "cell_process/qa_files.h"
#include "cell_process/strategy_package.h"

using namespace cell_hmi;
using nlohmann::json;

namespace
{

const std::string kProcess = CELL_HMI_SOURCE_DIR "/../cell_process/";
const std::string kConfig = CELL_HMI_SOURCE_DIR "/../cell_description/config/process/";

std::string read(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The shipped strategy and its modules as a browser uploads them: {strategy, modules}.
json shippedUpload()
{
  json modules = json::array();
  for (const char* m : { "qa_scan.mod", "af_pass.mod", "fp_pass.mod", "home.mod" })
    modules.push_back({ { "name", m }, { "text", read(kProcess + "modules/shipped/" + m) } });
  return { { "strategy", { { "name", "mould_insert_A.yaml" }, { "text", read(kProcess + "strategies/mould_insert_A.yaml") } } },
           { "modules", modules } };
}

class FakeCell : public Backend
{
public:
  Answer sessionCommand(const SessionCommand& c) override
  {
    commands.push_back(c);
    return session_answer;
  }
  Answer safetyRequest(const std::string& request, const std::string& user) override
  {
    safety.push_back(request + " by " + user);
    return safety_answer;
  }
  std::vector<SessionCommand> commands;
  std::vector<std::string> safety;
  Answer session_answer{ true, "done", 7 };
  Answer safety_answer{ false, "the scanners see a person in the cabin", 0 };
};

class ApiTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = std::filesystem::temp_directory_path() / ("hmi_api_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ / "strategies");
    std::ofstream(dir_ / "strategies" / "mould_insert_A.yaml") << "name: mould_insert_A\n";
    std::ofstream(dir_ / "secret.yaml") << "not a strategy\n";
    db_ = cell_process::Database::open("sqlite://" + (dir_ / "process.db").string());
    Api::addUser(*db_, "anna", Role::Operator, "operator-pass-1", 1.0);
    Api::addUser(*db_, "sam", Role::Supervisor, "super-pass-123", 1.0);
    ApiOptions o;
    o.strategies_dir = (dir_ / "strategies").string();
    o.thresholds = std::make_shared<const cell_process::Thresholds>(cell_process::loadThresholds(kConfig + "thresholds.yaml"));
    o.uploads = std::make_shared<StrategyUploads>((dir_ / "uploads").string(), cell_process::Catalogue::load(kConfig + "parameters.yaml"),
                                                  *o.thresholds);
    o.steady_s = [this] { return now_s_; };
    o.wall_s = [this] { return 1.7e9 + now_s_; };
    api_ = std::make_unique<Api>(o, cell_, live_, *db_);
  }
  void TearDown() override
  {
    api_.reset();
    db_.reset();
    std::filesystem::remove_all(dir_);
  }

  Response call(const std::string& method, const std::string& path, const std::string& body = "", const std::string& cookie = "",
                const std::string& csrf = "", const std::string& client = "10.0.0.1")
  {
    Request r;
    r.method = method;
    r.path = path;
    r.body = body;
    r.client = client;
    if (!cookie.empty())
      r.headers["cookie"] = "theme=grey; hmi_session=" + cookie;
    if (!csrf.empty())
      r.headers["x-csrf-token"] = csrf;
    return api_->handle(r);
  }

  struct Who
  {
    std::string cookie, csrf;
  };
  Who login(const std::string& user, const std::string& password)
  {
    const Response r = call("POST", "/api/login", json{ { "user", user }, { "password", password } }.dump());
    EXPECT_EQ(r.status, 200) << r.body;
    if (r.status != 200 || r.set_cookies.empty())
      return {};
    const std::string& c = r.set_cookies[0];
    return { c.substr(std::string("hmi_session=").size(), c.find(';') - std::string("hmi_session=").size()),
             json::parse(r.body)["csrf"].get<std::string>() };
  }
  Response post(const Who& w, const std::string& path, const json& body = json::object())
  {
    return call("POST", path, body.dump(), w.cookie, w.csrf);
  }

  /// A session state as the executor publishes it (ros_json.h's shape): one step, two parameters.
  void publishSession()
  {
    json p1 = { { "name", "feed_mm_s" }, { "value", 80.0 }, { "editable", true }, { "min", 20.0 }, { "max", 80.0 } };
    json p2 = { { "name", "abrasive_grade" }, { "value", 400.0 }, { "editable", false }, { "min", 60.0 }, { "max", 2500.0 } };
    json step = { { "id", "af_1" }, { "phase", "AF" }, { "state", "running" }, { "parameters", json::array({ p1, p2 }) } };
    live_.set("session", { { "session_id", 3 }, { "state", "running" }, { "current", 0 }, { "steps", json::array({ step }) } }, 1.0);
  }

  /// A session of part_id started at t (user anna).
  std::int64_t addSession(std::int64_t part_id, double t)
  {
    cell_process::SessionRecord s;
    s.part_id = part_id;
    s.started_s = t;
    s.user = "anna";
    return db_->beginSession(s);
  }
  /// A completed step run; with sa a QA measurement of two patches (cavity, rim) at that Sa.
  void addStep(std::int64_t sid, const char* id, cell_process::Phase phase, double t, const cell_process::ParameterValues& p,
               std::optional<double> sa)
  {
    cell_process::StepRunRecord run;
    run.session_id = sid;
    run.step_id = id;
    run.phase = phase;
    run.started_s = t;
    run.parameters = p;
    const auto run_id = db_->beginStepRun(run);
    if (sa)
    {
      cell_process::QaMeasurement m;
      m.rows = 1;
      m.cols = 2;
      m.patch_size_m = 0.05;
      m.patches = { { 0, 0, 0.025, 0.025, *sa, "cavity" }, { 0, 1, 0.075, 0.025, *sa, "rim" } };
      db_->addQaResults(sid, run_id, m, { cell_process::Verdict::Go, cell_process::Verdict::Go });
    }
    db_->endStepRun(run_id, cell_process::step_state::kCompleted, t + 10, "done");
  }
  /// The shipped part (in the shipped thresholds: the cavity's target 0.05 um is the strictest) twice:
  /// an earlier one, 0.40 um as machined, AF at 55 mm/s, then 0.04 um; and this one, 0.38 um as
  /// machined. Returns {earlier session, this session}.
  std::pair<std::int64_t, std::int64_t> twoParts()
  {
    cell_process::PartRecord part;
    part.name = "mould_insert_A";
    part.material = "steel_1.2343";
    part.size_x_m = 0.4;
    part.size_y_m = 0.3;
    const auto part_id = db_->addPart(part);
    const auto past = addSession(part_id, 1.7e9);
    addStep(past, "qa_initial", cell_process::Phase::QA, 1.7e9 + 1, {}, 0.40);
    addStep(past, "af_1", cell_process::Phase::AF, 1.7e9 + 20, { { "feed_mm_s", 55.0 }, { "passes", 2.0 } }, std::nullopt);
    addStep(past, "qa_after_af", cell_process::Phase::QA, 1.7e9 + 40, {}, 0.04);
    const auto now = addSession(part_id, 1.8e9);
    addStep(now, "qa_initial", cell_process::Phase::QA, 1.8e9 + 1, {}, 0.38);
    return { past, now };
  }

  std::filesystem::path dir_;
  double now_s_ = 1000.0;
  FakeCell cell_;
  LiveState live_;
  std::unique_ptr<cell_process::Database> db_;
  std::unique_ptr<Api> api_;
};

int status(const Response& r) { return r.status; }
std::string error(const Response& r) { return json::parse(r.body).value("error", ""); }

}  // namespace

TEST_F(ApiTest, NothingWithoutALogin)
{
  for (const auto& [method, path] : std::vector<std::pair<std::string, std::string>>{
           { "GET", "/api/state" }, { "GET", "/api/me" }, { "GET", "/api/sessions" }, { "GET", "/api/sessions/1" },
           { "GET", "/api/sessions/1/qa.csv" }, { "GET", "/api/users" }, { "POST", "/api/session/start" },
           { "POST", "/api/safety/start" }, { "POST", "/api/users" }, { "GET", "/api/strategies" } })
  {
    EXPECT_EQ(status(call(method, path, "{}")), 401) << method << " " << path;
    EXPECT_EQ(status(call(method, path, "{}", std::string(64, 'a'))), 401) << "a made-up cookie: " << path;
  }
  Request events;
  events.method = "GET";
  events.path = "/api/events";
  EXPECT_FALSE(api_->loginOf(events)) << "the event stream needs a login too";
  EXPECT_TRUE(cell_.commands.empty());
  EXPECT_TRUE(cell_.safety.empty());
}

TEST_F(ApiTest, ALoginSetsAnHttpOnlyStrictCookieAndGivesTheCsrfToken)
{
  const Response r = call("POST", "/api/login", R"({"user": "anna", "password": "operator-pass-1"})");
  ASSERT_EQ(r.status, 200) << r.body;
  ASSERT_EQ(r.set_cookies.size(), 1u);
  EXPECT_NE(r.set_cookies[0].find("; HttpOnly"), std::string::npos);
  EXPECT_NE(r.set_cookies[0].find("; SameSite=Strict"), std::string::npos);
  const json body = json::parse(r.body);
  EXPECT_EQ(body["user"], "anna");
  EXPECT_EQ(body["role"], "operator");
  EXPECT_EQ(body["csrf"].get<std::string>().size(), 64u);
  EXPECT_EQ(status(call("POST", "/api/login", R"({"user": "anna", "password": "operator-pass-2"})")), 401);
  EXPECT_EQ(status(call("POST", "/api/login", R"({"user": "nobody", "password": "operator-pass-1"})")), 401);
  EXPECT_EQ(status(call("POST", "/api/login", R"({"user": "anna"})")), 400);
  EXPECT_EQ(status(call("POST", "/api/login", "not json")), 400);
  const Who w = login("anna", "operator-pass-1");
  const json me = json::parse(call("GET", "/api/me", "", w.cookie).body);
  EXPECT_EQ(me["user"], "anna");
  EXPECT_EQ(me["csrf"], w.csrf);
  EXPECT_EQ(status(post(w, "/api/logout")), 200);
  EXPECT_EQ(status(call("GET", "/api/me", "", w.cookie)), 401) << "logged out";
}

TEST_F(ApiTest, WrongPasswordsAreRateLimitedEvenForTheRightOneAndAudited)
{
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(status(call("POST", "/api/login", R"({"user": "anna", "password": "guess-guess"})")), 401) << i;
  const Response limited = call("POST", "/api/login", R"({"user": "anna", "password": "operator-pass-1"})");
  EXPECT_EQ(limited.status, 429) << "the right password is not even looked at while limited";
  EXPECT_EQ(limited.headers.at("Retry-After"), "1");
  now_s_ += 1.0;
  EXPECT_EQ(status(call("POST", "/api/login", R"({"user": "anna", "password": "operator-pass-1"})")), 200);
  std::size_t failed = 0;
  for (const auto& a : db_->audit())
    failed += a.action == "login failed" && a.user == "anna" && a.details == "from 10.0.0.1" && a.time_s > 1.7e9 ? 1 : 0;
  EXPECT_EQ(failed, 5u);
}

TEST_F(ApiTest, AStateChangeWithoutTheCsrfTokenIsRefusedAndReachesNothing)
{
  const Who anna = login("anna", "operator-pass-1"), sam = login("sam", "super-pass-123");
  EXPECT_EQ(status(call("POST", "/api/session/start", "{}", anna.cookie)), 403);
  EXPECT_EQ(status(call("POST", "/api/session/start", "{}", anna.cookie, std::string(64, 'f'))), 403);
  EXPECT_EQ(status(call("POST", "/api/session/start", "{}", anna.cookie, sam.csrf)), 403) << "another login's token";
  EXPECT_EQ(status(call("POST", "/api/safety/start", "{}", anna.cookie)), 403);
  EXPECT_EQ(status(call("POST", "/api/logout", "{}", anna.cookie)), 403);
  EXPECT_TRUE(cell_.commands.empty());
  EXPECT_TRUE(cell_.safety.empty());
  EXPECT_EQ(status(post(anna, "/api/session/start")), 200);
  ASSERT_EQ(cell_.commands.size(), 1u);
  EXPECT_EQ(cell_.commands[0].command, "start");
  EXPECT_EQ(cell_.commands[0].user, "anna");
  EXPECT_FALSE(cell_.commands[0].supervisor);
}

TEST_F(ApiTest, AnOperatorCannotDoWhatASupervisorDoes)
{
  const Who anna = login("anna", "operator-pass-1"), sam = login("sam", "super-pass-123");
  EXPECT_EQ(status(call("GET", "/api/users", "", anna.cookie)), 403);
  EXPECT_EQ(status(call("GET", "/api/audit", "", anna.cookie)), 403);
  EXPECT_EQ(status(post(anna, "/api/users", { { "name", "eve" }, { "role", "supervisor" }, { "password", "eve-password-1" } })), 403);
  EXPECT_FALSE(db_->user("eve"));
  publishSession();
  EXPECT_EQ(status(post(anna, "/api/session/parameter", { { "step", 0 }, { "name", "abrasive_grade" }, { "value", 800 } })), 403)
      << "a parameter the strategy fixes";
  EXPECT_TRUE(cell_.commands.empty());
  // The supervisor may, within the catalogue's limits.
  EXPECT_EQ(status(post(sam, "/api/session/parameter", { { "step", 0 }, { "name", "abrasive_grade" }, { "value", 800 } })), 200);
  ASSERT_EQ(cell_.commands.size(), 1u);
  EXPECT_TRUE(cell_.commands[0].supervisor);
  EXPECT_EQ(cell_.commands[0].value, 800.0);
  const Response users = call("GET", "/api/users", "", sam.cookie);
  ASSERT_EQ(users.status, 200);
  EXPECT_EQ(users.body.find("argon2"), std::string::npos) << "never the hashes";
  EXPECT_EQ(status(post(sam, "/api/users", { { "name", "eve" }, { "role", "operator" }, { "password", "eve-password-1" } })), 200);
  EXPECT_EQ(db_->user("eve")->role, "operator");
  EXPECT_EQ(status(post(sam, "/api/users", { { "name", "eve" }, { "role", "operator" }, { "password", "eve-password-1" } })), 400)
      << "exists";
  EXPECT_EQ(status(post(sam, "/api/users", { { "name", "fred" }, { "role", "operator" }, { "password", "short" } })), 400);
  EXPECT_EQ(status(post(sam, "/api/users", { { "name", "gus" }, { "role", "root" }, { "password", "gus-password-1" } })), 400);
  EXPECT_FALSE(db_->user("fred"));
  EXPECT_FALSE(db_->user("gus"));
}

TEST_F(ApiTest, BadInputIsAnsweredClearlyAndChangesNothing)
{
  const Who anna = login("anna", "operator-pass-1");
  publishSession();
  struct Case
  {
    std::string path;
    json body;
    int status;
    std::string says;
  };
  const std::vector<Case> cases = {
    { "/api/session/parameter", { { "step", 0 }, { "name", "feed_mm_s" }, { "value", 81 } }, 400, "within [20, 80]" },
    { "/api/session/parameter", { { "step", 0 }, { "name", "feed_mm_s" }, { "value", 19.99 } }, 400, "within [20, 80]" },
    { "/api/session/parameter", { { "step", 0 }, { "name", "feed_mm_s" }, { "value", "fast" } }, 400, "finite value" },
    { "/api/session/parameter", { { "step", 5 }, { "name", "feed_mm_s" }, { "value", 50 } }, 400, "no step 5" },
    { "/api/session/parameter", { { "step", 0.5 }, { "name", "feed_mm_s" }, { "value", 50 } }, 400, "an index" },
    { "/api/session/parameter", { { "step", 0 }, { "name", "warp" }, { "value", 50 } }, 400, "no parameter 'warp'" },
    { "/api/session/load", { { "strategy", "../secret" } }, 400, "no strategy" },
    { "/api/session/load", { { "strategy", "/etc/passwd" } }, 400, "no strategy" },
    { "/api/session/load", { { "strategy", "mould_insert_A" }, { "modality", "random" } }, 400, "modality" },
    { "/api/session/load", { { "strategy", "mould_insert_A" }, { "modality", "single" } }, 400, "choose the steps" },
    { "/api/session/load", { { "strategy", "mould_insert_A" }, { "steps", "all" } }, 400, "list of step indices" },
    { "/api/session/teleport", json::object(), 404, "no session command" },
    { "/api/alarms/ack", { { "key", "none.such" } }, 404, "no unacknowledged alarm" },
  };
  for (const auto& c : cases)
  {
    const Response r = post(anna, c.path, c.body);
    EXPECT_EQ(r.status, c.status) << c.path << " " << c.body.dump() << ": " << r.body;
    EXPECT_NE(error(r).find(c.says), std::string::npos) << c.path << " " << c.body.dump() << ": " << r.body;
  }
  EXPECT_EQ(status(call("POST", "/api/session/start", std::string(70 * 1024, ' '), anna.cookie, anna.csrf)), 413);
  EXPECT_EQ(status(call("POST", "/api/session/start", "[1, 2", anna.cookie, anna.csrf)), 400);
  EXPECT_EQ(status(call("GET", "/api/sessions/99", "", anna.cookie)), 404);
  EXPECT_EQ(status(call("GET", "/api/sessions/99/qa.csv", "", anna.cookie)), 404);
  EXPECT_EQ(status(call("GET", "/api/sessions/x1", "", anna.cookie)), 400);
  EXPECT_EQ(status(call("GET", "/api/sessions/-1", "", anna.cookie)), 400);
  EXPECT_EQ(status(call("DELETE", "/api/sessions/1", "", anna.cookie)), 405);
  EXPECT_TRUE(cell_.commands.empty()) << "nothing reached the cell";
  // The good ones go through, with what was asked.
  EXPECT_EQ(status(post(anna, "/api/session/parameter", { { "step", 0 }, { "name", "feed_mm_s" }, { "value", 60 } })), 200);
  EXPECT_EQ(status(post(anna, "/api/session/load", { { "strategy", "mould_insert_A" }, { "modality", "single" }, { "steps", { 0, 2 } } })), 200);
  ASSERT_EQ(cell_.commands.size(), 2u);
  EXPECT_EQ(cell_.commands[1].strategy_file, (dir_ / "strategies" / "mould_insert_A.yaml").string());
  EXPECT_EQ(cell_.commands[1].steps, (std::vector<unsigned>{ 0, 2 }));
}

TEST_F(ApiTest, TheCellsRefusalsComeBackWithTheirReasons)
{
  const Who anna = login("anna", "operator-pass-1");
  const Response r = post(anna, "/api/safety/reset");
  EXPECT_EQ(r.status, 409);
  const json body = json::parse(r.body);
  EXPECT_FALSE(body["accepted"].get<bool>());
  EXPECT_EQ(body["reason"], "the scanners see a person in the cabin");
  ASSERT_EQ(cell_.safety.size(), 1u);
  EXPECT_EQ(cell_.safety[0], "reset by anna");
  // The request to enter goes the same way; a request the safety manager has not is not sent.
  cell_.safety_answer = { true, "enter accepted: speed limit on", 0 };
  const Response e = post(anna, "/api/safety/enter");
  EXPECT_EQ(e.status, 200);
  EXPECT_TRUE(json::parse(e.body)["accepted"].get<bool>());
  EXPECT_EQ(json::parse(e.body)["reason"], "enter accepted: speed limit on");
  EXPECT_EQ(status(post(anna, "/api/safety/open_door")), 404);
  ASSERT_EQ(cell_.safety.size(), 2u);
  EXPECT_EQ(cell_.safety[1], "enter by anna");
  cell_.session_answer = { false, "confirm refused: the cabin is not empty (1 person)", 0 };
  const Response c = post(anna, "/api/session/confirm");
  EXPECT_EQ(c.status, 409);
  EXPECT_EQ(error(c), "confirm refused: the cabin is not empty (1 person)");
  bool audited = false;
  for (const auto& a : db_->audit())
    audited |= a.user == "anna" && a.action == "safety reset" && a.details == "refused: the scanners see a person in the cabin";
  EXPECT_TRUE(audited);
}

TEST_F(ApiTest, AfterTheProcessASessionsSummaryAndItsQaCsv)
{
  cell_process::PartRecord part;
  part.name = "insert_7";
  part.material = "AISI 316L";
  part.size_x_m = 0.2;
  part.size_y_m = 0.1;
  const auto part_id = db_->addPart(part);
  cell_process::SessionRecord s;
  s.part_id = part_id;
  s.started_s = 1.7e9;
  s.user = "anna";
  const auto session = db_->beginSession(s);
  cell_process::StepRunRecord run;
  run.session_id = session;
  run.step_id = "qa_initial";
  run.phase = cell_process::Phase::QA;
  run.started_s = 1.7e9 + 1;
  const auto run_id = db_->beginStepRun(run);
  cell_process::QaMeasurement m;
  m.rows = 1;
  m.cols = 2;
  m.patch_size_m = 0.05;
  m.patches = { { 0, 0, 0.025, 0.025, 0.41, "face" }, { 0, 1, 0.075, 0.025, 0.93, "edge" } };
  db_->addQaResults(session, run_id, m, { cell_process::Verdict::Go, cell_process::Verdict::NoGo });
  db_->endStepRun(run_id, cell_process::step_state::kCompleted, 1.7e9 + 30, "measured");
  const Who anna = login("anna", "operator-pass-1");

  const json list = json::parse(call("GET", "/api/sessions", "", anna.cookie).body);
  ASSERT_EQ(list["sessions"].size(), 1u);
  EXPECT_EQ(list["sessions"][0]["part"], "insert_7");
  const Response r = call("GET", "/api/sessions/" + std::to_string(session), "", anna.cookie);
  ASSERT_EQ(r.status, 200) << r.body;
  const json d = json::parse(r.body);
  for (const char* key : { "id", "part", "strategy", "modality", "state", "user", "started_s", "ended_s", "steps", "messages", "qa" })
    EXPECT_TRUE(d.contains(key)) << key;
  ASSERT_EQ(d["steps"].size(), 1u);
  EXPECT_EQ(d["steps"][0]["step"], "qa_initial");
  EXPECT_EQ(d["steps"][0]["state"], "completed");
  EXPECT_DOUBLE_EQ(d["steps"][0]["ended_s"].get<double>() - d["steps"][0]["started_s"].get<double>(), 29.0);
  ASSERT_EQ(d["qa"].size(), 1u);
  EXPECT_EQ(d["qa"][0]["patches"][1]["verdict"], "no-go");
  EXPECT_DOUBLE_EQ(d["qa"][0]["patches"][1]["sa_um"].get<double>(), 0.93);
  EXPECT_NEAR(d["qa"][0]["mean_sa_um"].get<double>(), 0.67, 1e-9);
  const Response csv = call("GET", "/api/sessions/" + std::to_string(session) + "/qa.csv", "", anna.cookie);
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.content_type, "text/csv");
  EXPECT_NE(csv.headers.at("Content-Disposition").find("attachment"), std::string::npos);
  EXPECT_EQ(csv.body.rfind(std::string(cell_process::kQaCsvHeader) + "\r\n", 0), 0u) << csv.body.substr(0, 120);
  EXPECT_NE(csv.body.find("edge,no-go"), std::string::npos) << csv.body;
  // The X3P of the last measurement: a zip that cell_process reads back to the same patches.
  const Response x3p = call("GET", "/api/sessions/" + std::to_string(session) + "/qa.x3p", "", anna.cookie);
  ASSERT_EQ(x3p.status, 200) << x3p.body;
  EXPECT_EQ(x3p.body.substr(0, 2), "PK");
  const std::string back = (dir_ / "back.x3p").string();
  std::ofstream(back, std::ios::binary) << x3p.body;
  const cell_process::QaMeasurement read = cell_process::measurementFromX3p(cell_process::readX3p(back));
  ASSERT_EQ(read.patches.size(), 2u);
  EXPECT_NEAR(read.patches[1].sa_um, 0.93, 1e-12);
  EXPECT_EQ(status(call("GET", "/api/sessions/99/qa.x3p", "", anna.cookie)), 404);
  cell_process::SessionRecord empty;
  empty.part_id = part_id;
  empty.started_s = 1.7e9 + 100;
  const auto no_qa = db_->beginSession(empty);
  const Response none = call("GET", "/api/sessions/" + std::to_string(no_qa) + "/qa.x3p", "", anna.cookie);
  EXPECT_EQ(none.status, 404);
  EXPECT_NE(error(none).find("no QA measurement"), std::string::npos) << none.body;
  // The printable report: the same facts, as a page.
  const Response report = call("GET", "/api/sessions/" + std::to_string(session) + "/report.html", "", anna.cookie);
  ASSERT_EQ(report.status, 200);
  EXPECT_EQ(report.content_type, "text/html; charset=utf-8");
  for (const char* text : { "Polishing session", "insert_7 (AISI 316L)", "qa_initial", "measured 0.670", "<td class=\"v-no-go\" title=\"edge\">0.930</td>",
                            "1 go, 0 warn, 1 no-go of 2 patches", "href=\"/report.css\"" })
    EXPECT_NE(report.body.find(text), std::string::npos) << text;
  EXPECT_EQ(report.body.find("<script"), std::string::npos) << "no script in a report";
  EXPECT_EQ(status(call("GET", "/api/sessions/99/report.html", "", anna.cookie)), 404);
  EXPECT_EQ(status(call("GET", "/api/sessions/1/report.html", "")), 401);
}

TEST_F(ApiTest, TheReportEscapesWhatTheDatabaseHolds)
{
  cell_process::PartRecord part;
  part.name = "<script>alert(1)</script>";
  part.material = "a & b \"c\"";
  part.size_x_m = part.size_y_m = 0.1;
  cell_process::SessionRecord s;
  s.part_id = db_->addPart(part);
  s.started_s = 1.7e9;
  const auto id = db_->beginSession(s);
  const Who anna = login("anna", "operator-pass-1");
  const Response r = call("GET", "/api/sessions/" + std::to_string(id) + "/report.html", "", anna.cookie);
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.body.find("<script"), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("&lt;script&gt;alert(1)&lt;/script&gt; (a &amp; b &quot;c&quot;)"), std::string::npos) << r.body;
}

TEST(SafetyAnswers, AreMatchedToTheirRequestAndSender)
{
  EXPECT_EQ(safetyAnswer("request 7 from /cell_hmi (HMI user anna): reset refused: the scanners see a person in the cabin",
                         "/cell_hmi", 7),
            std::make_pair(false, std::string("the scanners see a person in the cabin")));
  EXPECT_EQ(safetyAnswer("request 7 from /cell_hmi (HMI user anna): start accepted", "/cell_hmi", 7),
            std::make_pair(true, std::string("start accepted")));
  EXPECT_FALSE(safetyAnswer("request 7 from /cell_hmi (x): start accepted", "/cell_hmi", 8));
  EXPECT_FALSE(safetyAnswer("request 71 from /cell_hmi (x): start accepted", "/cell_hmi", 7));
  EXPECT_FALSE(safetyAnswer("request 7 from /cell_hmi2 (x): start accepted", "/cell_hmi", 7));
  EXPECT_FALSE(safetyAnswer("request 7 from /other (x): start refused: no", "/cell_hmi", 7));
  EXPECT_FALSE(safetyAnswer("STOPPED -> FULL_SPEED", "/cell_hmi", 7));
}

TEST_F(ApiTest, AnUploadedStrategyIsCheckedStoredAndLoadedAndABadOneStoresNothing)
{
  const Who anna = login("anna", "operator-pass-1");
  const Who sam = login("sam", "super-pass-123");
  const std::filesystem::path uploads = dir_ / "uploads";
  auto stored = [&] {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(uploads))
      names.push_back(e.path().filename().string());
    return names;
  };
  // Bad packages: each refused with why, nothing stored, nothing sent to the cell.
  const json good = shippedUpload();
  auto with = [&](const std::function<void(json&)>& change) {
    json j = good;
    change(j);
    return j;
  };
  struct Bad
  {
    json body;
    std::string why;
  };
  const std::vector<Bad> bad = {
    { with([](json& j) { j["modules"][1]["text"] = "MODULE af_pass\n  PROC af_pass(\nENDMODULE\n"; }), "af_pass.mod:" },
    { with([](json& j) { j["modules"].erase(1); }), "module file 'af_pass.mod' is missing" },
    { with([](json& j) { j["modules"][1]["name"] = "../af_pass.mod"; }), "module file name '../af_pass.mod'" },
    { with([](json& j) { j["modules"][1]["name"] = "mould_insert_A_standard.yaml"; }), "ends in .mod, .modx or .sys" },
    { with([](json& j) { j["modules"][1]["text"] = std::string(1024 * 1024 + 1, ' '); }), "larger than 1048576 bytes" },
    { with([](json& j) {
        std::string y = j["strategy"]["text"];
        y.replace(y.find("strategy: mould_insert_A_standard"), 33, "strategy: ../../etc");
        j["strategy"]["text"] = y;
      }),
      "cannot name a folder" },
    { with([](json& j) { j["strategy"]["text"] = "strategy: [unclosed\n"; }), "not YAML" },
    { with([](json& j) { j["modules"] = "all of them"; }), "modules is a list" },
    { with([](json& j) { j.erase("strategy"); }), "strategy is {name, text}" },
  };
  for (const auto& b : bad)
  {
    const Response r = post(sam, "/api/strategies/upload", b.body);
    EXPECT_EQ(r.status, 400) << b.why;
    EXPECT_NE(error(r).find(b.why), std::string::npos) << error(r);
    EXPECT_TRUE(stored().empty()) << b.why;
  }
  // A parameter outside the catalogue's limits, as parseStrategy says it.
  {
    std::string y = good["strategy"]["text"];
    const std::string feed = "feed_mm_s:         {value: 80,";
    const auto at = y.find(feed);
    ASSERT_NE(at, std::string::npos);
    y.replace(at, feed.size(), "feed_mm_s:         {value: 900,");
    json j = good;
    j["strategy"]["text"] = y;
    const Response r = post(sam, "/api/strategies/upload", j);
    EXPECT_EQ(r.status, 400);
    EXPECT_NE(error(r).find("feed_mm_s"), std::string::npos) << error(r);
    EXPECT_TRUE(stored().empty());
  }
  // Over the upload size: 413 before anything is parsed.
  EXPECT_EQ(status(call("POST", "/api/strategies/upload", std::string(4 * 1024 * 1024 + 1, ' '), sam.cookie, sam.csrf)), 413);
  // Without the CSRF token: 403.
  EXPECT_EQ(status(call("POST", "/api/strategies/upload", good.dump(), sam.cookie)), 403);
  EXPECT_TRUE(stored().empty());
  EXPECT_TRUE(cell_.commands.empty());
  int refused = 0;
  for (const auto& a : db_->audit())
    refused += a.user == "sam" && a.action == "strategy refused";
  EXPECT_EQ(refused, 8) << "each package refused (the 7 above with a package, the feed) is audited; a malformed body is not";
  // An operator uploads nothing: a strategy sets what an operator may not edit.
  EXPECT_EQ(status(post(anna, "/api/strategies/upload", good)), 403);
  EXPECT_TRUE(stored().empty());

  // The good one: stored, listed, loadable as the executor loads it, and loaded.
  const Response r = post(sam, "/api/strategies/upload", good);
  ASSERT_EQ(r.status, 200) << r.body;
  const json answer = json::parse(r.body);
  EXPECT_EQ(answer["name"], "uploaded/mould_insert_A_standard");
  EXPECT_EQ(answer["summary"].get<std::string>().rfind("5 steps; modules: qa_scan.mod (targets ", 0), 0u) << answer["summary"];
  EXPECT_EQ(stored(), (std::vector<std::string>{ "mould_insert_A_standard" }));
  const json list = json::parse(call("GET", "/api/strategies", "", anna.cookie).body);
  EXPECT_EQ(list["strategies"], json({ "mould_insert_A", "uploaded/mould_insert_A_standard" }));
  const std::string file = (uploads / "mould_insert_A_standard" / "mould_insert_A_standard.yaml").string();
  const cell_process::Strategy s = cell_process::loadStrategy(file, cell_process::Catalogue::load(kConfig + "parameters.yaml"));
  std::map<std::string, std::string> texts;
  for (std::size_t i = 0; i < s.modules.size(); ++i)
    texts[s.modules[i]] = read(s.modulePaths()[i]);
  EXPECT_NO_THROW(cell_process::checkStrategyPackage(s, texts, cell_process::loadThresholds(kConfig + "thresholds.yaml")));
  EXPECT_EQ(texts.at("af_pass.mod"), read(kProcess + "modules/shipped/af_pass.mod")) << "the module as uploaded";
  ASSERT_EQ(status(post(anna, "/api/session/load", { { "strategy", "uploaded/mould_insert_A_standard" } })), 200);
  ASSERT_EQ(cell_.commands.size(), 1u);
  EXPECT_EQ(cell_.commands[0].strategy_file, file);
  EXPECT_EQ(status(post(anna, "/api/session/load", { { "strategy", "uploaded/../../secret" } })), 400);
  // A bad upload of the same name leaves the stored one as it was.
  const std::string before = read(file);
  EXPECT_EQ(status(post(sam, "/api/strategies/upload", bad[0].body)), 400);
  EXPECT_EQ(read(file), before);
  EXPECT_EQ(stored(), (std::vector<std::string>{ "mould_insert_A_standard" }));
  // A good one of the same name replaces it (swapped in one step), leaving nothing else behind.
  json changed = good;
  std::string y = changed["strategy"]["text"];
  y.replace(y.find("description: "), 13, "description: second version, ");
  changed["strategy"]["text"] = y;
  ASSERT_EQ(status(post(sam, "/api/strategies/upload", changed)), 200);
  EXPECT_NE(read(file).find("second version"), std::string::npos);
  EXPECT_EQ(stored(), (std::vector<std::string>{ "mould_insert_A_standard" }));
}

TEST_F(ApiTest, AStrategyTheDatabaseRecordedCanBeRunAgain)
{
  const Who anna = login("anna", "operator-pass-1");
  cell_process::StrategyRecord record;
  record.name = "mould_insert_A_standard";
  record.yaml = read(kProcess + "strategies/mould_insert_A.yaml");
  for (const char* m : { "qa_scan.mod", "af_pass.mod", "fp_pass.mod", "home.mod" })
    record.modules.push_back({ m, read(kProcess + "modules/shipped/" + m), "" });
  const std::int64_t id = db_->addStrategy(record);
  const json list = json::parse(call("GET", "/api/strategies", "", anna.cookie).body);
  ASSERT_EQ(list["recorded"].size(), 1u);
  EXPECT_EQ(list["recorded"][0]["id"], id);
  EXPECT_EQ(list["recorded"][0]["modules"], 4);
  // An operator may run again what the cell ran: under a name of its own, replacing no upload.
  const Response r = post(anna, "/api/strategies/from_database", { { "id", id } });
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["name"], "uploaded/mould_insert_A_standard.r" + std::to_string(id));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir_ / "uploads" / ("mould_insert_A_standard.r" + std::to_string(id)) /
                                               ("mould_insert_A_standard.r" + std::to_string(id) + ".yaml")));
  EXPECT_EQ(status(post(anna, "/api/strategies/from_database", { { "id", id + 1 } })), 404);
  EXPECT_EQ(status(post(anna, "/api/strategies/from_database", { { "id", "one" } })), 400);
}

TEST_F(ApiTest, TheNextPartsSuggestionComesWithItsEvidence)
{
  const auto [past, now] = twoParts();
  auto session = [&](double t) { return addSession(db_->part("mould_insert_A")->id, t); };

  const Who anna = login("anna", "operator-pass-1");
  const Response r = call("GET", "/api/sessions/" + std::to_string(now) + "/suggestion", "", anna.cookie);
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = json::parse(r.body);
  EXPECT_DOUBLE_EQ(j["query"]["current_sa_um"].get<double>(), 0.38);
  EXPECT_DOUBLE_EQ(j["query"]["target_sa_um"].get<double>(), 0.05);
  EXPECT_EQ(j["query"]["target_from"], "zone cavity's target");
  EXPECT_EQ(j["without"], json({ "FP" })) << "no FP run in the database";
  ASSERT_EQ(j["suggestions"].size(), 1u);
  const json& af = j["suggestions"][0];
  EXPECT_EQ(af["phase"], "AF");
  EXPECT_EQ(af["session_id"], past);
  EXPECT_EQ(af["parameters"], json({ { "feed_mm_s", 55.0 }, { "passes", 2.0 } }));
  EXPECT_DOUBLE_EQ(af["sa_before_um"].get<double>(), 0.40);
  EXPECT_DOUBLE_EQ(af["sa_after_um"].get<double>(), 0.04);
  // 2 |ln(0.40 / 0.38)| + 0.5 ln(0.05 / 0.04), by hand: 0.102587 + 0.111572.
  EXPECT_NEAR(af["distance"].get<double>(), 0.214159, 1e-5);
  ASSERT_EQ(af["evidence"].size(), 1u);
  EXPECT_EQ(af["evidence"][0]["part"], "mould_insert_A");
  // The earlier session's summary: the verdict per zone of each QA, against the shipped thresholds
  // (cavity 0.05 / 0.08 / 0.12 um, rim 0.15 / 0.25 / 0.40 um): 0.40 um fails both, 0.04 passes both.
  const json summary = json::parse(call("GET", "/api/sessions/" + std::to_string(past), "", anna.cookie).body);
  ASSERT_EQ(summary["qa"].size(), 2u);
  const json& initial = summary["qa"][0];
  const json& after = summary["qa"][1];
  ASSERT_TRUE(initial.contains("zones")) << initial.dump();
  EXPECT_EQ(initial["judged_at"], "the zones' own targets");
  ASSERT_EQ(initial["zones"].size(), 2u);
  EXPECT_EQ(initial["zones"][0]["zone"], "cavity");
  EXPECT_EQ(initial["zones"][0]["verdict"], "no-go");
  EXPECT_EQ(initial["zones"][1]["verdict"], "no-go");
  EXPECT_DOUBLE_EQ(initial["zones"][0]["warn_sa_um"].get<double>(), 0.08);
  EXPECT_EQ(initial["verdict"], "no-go");
  EXPECT_EQ(after["zones"][0]["verdict"], "go");
  EXPECT_EQ(after["zones"][1]["verdict"], "go");
  EXPECT_EQ(after["verdict"], "go");
  const Response report = call("GET", "/api/sessions/" + std::to_string(past) + "/report.html", "", anna.cookie);
  EXPECT_NE(report.body.find("Verdict per zone (the zones&#39; own targets): <b>no-go</b>"), std::string::npos) << report.body.substr(0, 3000);
  // A session without a QA measurement, and an unknown one.
  const auto bare = session(1.9e9);
  EXPECT_EQ(status(call("GET", "/api/sessions/" + std::to_string(bare) + "/suggestion", "", anna.cookie)), 409);
  EXPECT_EQ(status(call("GET", "/api/sessions/999/suggestion", "", anna.cookie)), 404);
}

namespace
{

/// Checks a JSON value against a shape: a type name ("string", "number", "integer", "boolean",
/// "array", "object"; "number|null" and the like), an object of shapes (exactly these keys), or a
/// one-element array (every element of that shape). Adds a failure naming the path otherwise.
void expectShape(const json& v, const json& shape, const std::string& where)
{
  if (shape.is_string())
  {
    const std::string s = shape;
    bool ok = false;
    for (std::size_t a = 0, b; a <= s.size(); a = b + 1)
    {
      b = s.find('|', a);
      if (b == std::string::npos)
        b = s.size();
      const std::string t = s.substr(a, b - a);
      ok |= (t == "string" && v.is_string()) || (t == "number" && v.is_number()) || (t == "integer" && v.is_number_integer()) ||
            (t == "boolean" && v.is_boolean()) || (t == "array" && v.is_array()) || (t == "object" && v.is_object()) ||
            (t == "null" && v.is_null());
    }
    EXPECT_TRUE(ok) << where << ": " << v.dump().substr(0, 200) << " is not " << s;
    return;
  }
  if (shape.is_array())
  {
    ASSERT_TRUE(v.is_array()) << where << ": not an array: " << v.dump().substr(0, 200);
    for (std::size_t i = 0; i < v.size(); ++i)
      expectShape(v[i], shape[0], where + "[" + std::to_string(i) + "]");
    return;
  }
  ASSERT_TRUE(v.is_object()) << where << ": not an object: " << v.dump().substr(0, 200);
  for (const auto& [key, s] : shape.items())
  {
    EXPECT_TRUE(v.contains(key)) << where << ": no key '" << key << "'";
    if (v.contains(key))
      expectShape(v[key], s, where + "." + key);
  }
  for (const auto& [key, value] : v.items())
    EXPECT_TRUE(shape.contains(key)) << where << ": key '" << key << "' is not in the documented shape";
}

}  // namespace

TEST_F(ApiTest, EveryEndpointAnswersInItsDocumentedShape)
{
  const auto [past, now] = twoParts();
  live_.set("safety", { { "state", "FULL_SPEED" } }, 5.0);
  live_.addMessage({ { "severity", "info" }, { "source", "session" }, { "text", "hello" } }, 6.0);
  live_.raiseAlarm("safety", AlarmPriority::High, "a protective stop", 7.0);
  const json login_shape = { { "user", "string" }, { "role", "string" }, { "csrf", "string" } };
  const Response l = call("POST", "/api/login", json{ { "user", "sam" }, { "password", "super-pass-123" } }.dump());
  ASSERT_EQ(l.status, 200);
  expectShape(json::parse(l.body), login_shape, "POST login");
  const Who sam = login("sam", "super-pass-123");
  auto get = [&](const std::string& path) {
    const Response r = call("GET", path, "", sam.cookie);
    EXPECT_EQ(r.status, 200) << path << ": " << r.body;
    return json::parse(r.body);
  };
  const json optional_number = "number|null";
  const json qa_zone = { { "zone", "string" }, { "mean_sa_um", optional_number }, { "max_sa_um", optional_number },
                         { "patches", "integer" }, { "verdict", "string" }, { "target_sa_um", "number" },
                         { "warn_sa_um", "number" }, { "fail_sa_um", "number" } };
  const json patch = { { "row", "integer" }, { "col", "integer" }, { "x_m", "number" }, { "y_m", "number" }, { "sa_um", "number" },
                       { "zone", "string" }, { "verdict", "string|null" } };
  const json measurement = { { "step_run_id", "integer" }, { "step_index", "integer" }, { "step", "string" },
                             { "measured_s", "number" }, { "mean_sa_um", "number" }, { "rows", "integer" }, { "cols", "integer" },
                             { "patch_size_m", "number" }, { "patches", json::array({ patch }) },
                             { "zones", json::array({ qa_zone }) }, { "verdict", "string" }, { "judged_at", "string" } };
  const json step = { { "id", "integer" }, { "index", "integer" }, { "step", "string" }, { "phase", "string" }, { "tool", "string" },
                      { "state", "string" }, { "started_s", "number" }, { "ended_s", optional_number }, { "parameters", "object" },
                      { "reason", "string" }, { "message", "string" }, { "intervention", "boolean" },
                      { "qa_mean_sa_um", optional_number }, { "sa_before_um", optional_number }, { "sa_after_um", optional_number } };
  const json terms = { { "material", "number" }, { "geometry", "number" }, { "sa_before", "number" }, { "sa_after", "number" } };
  const json evidence = { { "session_id", "integer" }, { "step_run_id", "integer" }, { "part", "string" }, { "material", "string" },
                          { "size_x_m", "number" }, { "size_y_m", "number" }, { "sa_before_um", "number" },
                          { "sa_after_um", "number" }, { "started_s", "number" }, { "distance", "number" }, { "terms", terms } };

  expectShape(get("/api/me"), login_shape, "GET me");
  expectShape(get("/api/state"),
              { { "version", "integer" },
                { "parts", { { "safety", { { "value", "object" }, { "version", "integer" }, { "received_ms", "number" } } } } },
                { "messages", json::array({ { { "severity", "string" }, { "source", "string" }, { "text", "string" },
                                              { "received_ms", "number" } } }) },
                { "alarms", json::array({ { { "key", "string" }, { "priority", "integer" }, { "text", "string" },
                                            { "active", "boolean" }, { "acknowledged", "boolean" },
                                            { "acknowledged_by", "string" }, { "raised_ms", "number" }, { "cleared_ms", "number" } } }) } },
              "GET state");
  expectShape(get("/api/strategies"),
              { { "strategies", json::array({ "string" }) }, { "uploads", "boolean" },
                { "recorded", json::array({ { { "id", "integer" }, { "name", "string" }, { "created_s", "number" },
                                              { "modules", "integer" }, { "content_hash", "string" } } }) } },
              "GET strategies");
  expectShape(get("/api/sessions"),
              { { "sessions", json::array({ { { "id", "integer" }, { "part", "string" }, { "material", "string" }, { "strategy", "string" },
                                              { "modality", "string" }, { "state", "string" }, { "user", "string" },
                                              { "started_s", "number" }, { "ended_s", optional_number }, { "step_runs", "integer" },
                                              { "last_mean_sa_um", optional_number } } }) } },
              "GET sessions");
  const json summary = get("/api/sessions/" + std::to_string(past));
  ASSERT_EQ(summary["qa"].size(), 2u) << "every measurement's shape is checked";
  expectShape(summary,
              { { "id", "integer" },
                { "part", { { "name", "string" }, { "material", "string" }, { "size_x_m", "number" }, { "size_y_m", "number" } } },
                { "strategy", "string|null" }, { "modality", "string" }, { "state", "string" }, { "user", "string" }, { "cell", "string" },
                { "started_s", "number" }, { "ended_s", optional_number }, { "steps", json::array({ step }) },
                { "messages", json::array({ { { "time_s", "number" }, { "severity", "string" }, { "source", "string" }, { "text", "string" } } }) },
                { "qa", json::array({ measurement }) } },
              "GET sessions/ID");
  expectShape(get("/api/sessions/" + std::to_string(now) + "/suggestion"),
              { { "query", { { "part", "string" }, { "material", "string" }, { "size_x_m", "number" }, { "size_y_m", "number" },
                             { "current_sa_um", "number" }, { "current_from", "string" }, { "target_sa_um", "number" },
                             { "target_from", "string" } } },
                { "suggestions", json::array({ { { "phase", "string" }, { "parameters", "object" }, { "session_id", "integer" },
                                                 { "step_run_id", "integer" }, { "distance", "number" }, { "sa_before_um", "number" },
                                                 { "sa_after_um", "number" }, { "terms", terms },
                                                 { "evidence", json::array({ evidence }) } } }) },
                { "without", json::array({ "string" }) } },
              "GET suggestion");
  expectShape(get("/api/users"), { { "users", json::array({ { { "name", "string" }, { "role", "string" } } }) } }, "GET users");
  expectShape(get("/api/audit"),
              { { "audit", json::array({ { { "time_s", "number" }, { "user", "string" }, { "action", "string" }, { "details", "string" } } }) } },
              "GET audit");
  // The state-changing ones.
  const json ok_shape = { { "ok", "boolean" } };
  expectShape(json::parse(post(sam, "/api/session/start").body), { { "ok", "boolean" }, { "message", "string" }, { "session_id", "integer" } },
              "POST session/start");
  expectShape(json::parse(post(sam, "/api/safety/reset").body), { { "accepted", "boolean" }, { "reason", "string" } }, "POST safety/reset");
  expectShape(json::parse(post(sam, "/api/alarms/ack", { { "key", "safety" } }).body), ok_shape, "POST alarms/ack");
  expectShape(json::parse(post(sam, "/api/users", { { "name", "ben" }, { "role", "operator" }, { "password", "ben-operator-1" } }).body),
              ok_shape, "POST users");
  expectShape(json::parse(post(sam, "/api/strategies/upload", shippedUpload()).body),
              { { "name", "string" }, { "summary", "string" }, { "warnings", json::array({ "string" }) } }, "POST strategies/upload");
  // Every error: {error}.
  for (const auto& [method, path] : std::vector<std::pair<std::string, std::string>>{
           { "GET", "/api/sessions/999" }, { "GET", "/api/nothing" }, { "POST", "/api/session/fly" }, { "POST", "/api/safety/open_door" } })
    expectShape(json::parse(call(method, path, "{}", sam.cookie, sam.csrf).body), { { "error", "string" } }, method + " " + path);
  expectShape(json::parse(post(sam, "/api/logout").body), ok_shape, "POST logout");
}
