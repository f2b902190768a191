// The HMI's API without a network or ROS: a fake cell behind it, a real SQLite database. Logins,
// roles, CSRF, the rate limit, input checks (nothing reaches the cell when one fails), the
// after-process endpoints and the audit trail.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cell_hmi/api.h"
#include "cell_process/database.h"
#include "cell_process/qa_files.h"

using namespace cell_hmi;
using nlohmann::json;

namespace
{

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
    { "/api/session/load", { { "strategy", "../secret" } }, 400, "no shipped strategy" },
    { "/api/session/load", { { "strategy", "/etc/passwd" } }, 400, "no shipped strategy" },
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
