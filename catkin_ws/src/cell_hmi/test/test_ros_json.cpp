// The messages as the page reads them, the alarms they raise, and LiveState's versions.
#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <thread>

#include "cell_hmi/live_state.h"
#include "ros_json.h"

using namespace cell_hmi;
using nlohmann::json;

TEST(RosJson, BooleansStayBooleansAndInfinityAndNaNAreSpelledOut)
{
  cell_msgs::FusedDistance d;
  d.valid = true;
  d.distance_m = std::numeric_limits<double>::infinity();
  d.cameras = { "left", "right" };
  d.camera_used = { 1, 0 };
  d.camera_distances_m = { 1.25, std::numeric_limits<double>::quiet_NaN() };
  const json j = toJson(d);
  EXPECT_TRUE(j["valid"].is_boolean());
  EXPECT_EQ(j["distance_m"], "inf");
  EXPECT_EQ(j["cameras"][0]["used"], true);
  EXPECT_EQ(j["cameras"][1]["used"], false);
  EXPECT_DOUBLE_EQ(j["cameras"][0]["distance_m"].get<double>(), 1.25);
  EXPECT_TRUE(j["cameras"][1]["distance_m"].is_null());
  EXPECT_NO_THROW(j.dump()) << "valid JSON (no inf or NaN numbers)";

  cell_msgs::SafetyState s;
  s.state = "PROTECTIVE_STOP";
  s.reset_needed = 1;
  s.event_log_ok = 1;
  s.state_file_ok = 1;
  const json sj = toJson(s);
  for (const char* key : { "speed_limit_active", "spindle_allowed", "reset_needed", "communication_active", "enter_requested",
                           "event_log_ok", "state_file_ok" })
    EXPECT_TRUE(sj[key].is_boolean()) << key;
  EXPECT_EQ(sj["reset_needed"], true);
}

TEST(RosJson, ASessionsStepsCarryTheirParametersWithLimits)
{
  cell_msgs::SessionState m;
  m.session_id = 4;
  m.state = "running";
  m.current = 0;
  cell_msgs::ProcessStep st;
  st.id = "af_1";
  st.phase = "AF";
  st.state = "waiting";
  st.reason = "tool spindle is not in the warehouse";
  st.parameter_names = { "feed_mm_s", "abrasive_grade" };
  st.parameter_values = { 80, 400 };
  st.parameter_editable = { 1, 0 };
  st.parameter_min = { 20, 60 };
  st.parameter_max = { 80, 2500 };
  m.steps = { st };
  m.database_ok = 1;
  const json j = toJson(m);
  ASSERT_EQ(j["steps"].size(), 1u);
  const json& p = j["steps"][0]["parameters"];
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], (json{ { "name", "feed_mm_s" }, { "value", 80.0 }, { "editable", true }, { "min", 20.0 }, { "max", 80.0 } }));
  EXPECT_EQ(p[1]["editable"], false);
  EXPECT_EQ(j["steps"][0]["reason"], "tool spindle is not in the warehouse");
  EXPECT_EQ(j["database_ok"], true);
}

TEST(Alarms, RaisedByTheStateStayUntilClearedAndAcknowledged)
{
  LiveState live;
  json safety = { { "state", "EMERGENCY_STOP" }, { "rule", "estop" }, { "reasons", { "button pressed" } }, { "reset_needed", true } };
  updateAlarms(live, "safety", safety, 1.0);
  json alarms = live.snapshot()["alarms"];
  ASSERT_EQ(alarms.size(), 2u);
  EXPECT_EQ(alarms[0]["key"], "safety.emergency_stop") << "the most urgent first";
  EXPECT_EQ(alarms[0]["priority"], 1);
  EXPECT_EQ(alarms[0]["text"], "emergency stop (estop): button pressed");
  EXPECT_EQ(alarms[1]["priority"], 3);
  // Acknowledged while active: it stays, acknowledged.
  EXPECT_TRUE(live.acknowledgeAlarm("safety.emergency_stop", "anna", 2.0));
  EXPECT_FALSE(live.acknowledgeAlarm("safety.emergency_stop", "anna", 2.0)) << "once";
  alarms = live.snapshot()["alarms"];
  EXPECT_EQ(alarms[0]["acknowledged_by"], "anna");
  // The condition goes: the acknowledged one goes, the unacknowledged one shows cleared.
  updateAlarms(live, "safety", { { "state", "STOPPED" }, { "rule", "start" }, { "reset_needed", false } }, 3.0);
  alarms = live.snapshot()["alarms"];
  ASSERT_EQ(alarms.size(), 1u);
  EXPECT_EQ(alarms[0]["key"], "safety.reset_needed");
  EXPECT_EQ(alarms[0]["active"], false);
  EXPECT_TRUE(live.acknowledgeAlarm("safety.reset_needed", "anna", 4.0));
  EXPECT_TRUE(live.snapshot()["alarms"].empty());
  // Each source.
  updateAlarms(live, "distance", { { "valid", false }, { "reasons", { "kinect_inner_left: stale" } } }, 5.0);
  updateAlarms(live, "scanners", { { "ok", false }, { "reasons", { "scanner_1 silent" } } }, 5.0);
  updateAlarms(live, "io", { { "emergency_stop_pressed", true } }, 5.0);
  updateAlarms(live, "session", { { "database_ok", false }, { "state", "stopped" }, { "reason", "tool missing" } }, 5.0);
  std::set<std::string> keys;
  const json all = live.snapshot();
  for (const auto& a : all["alarms"])
    keys.insert(a["key"]);
  EXPECT_EQ(keys, (std::set<std::string>{ "distance.invalid", "scanners.fault", "io.emergency_stop", "session.database", "session.stopped" }));
}

TEST(LiveState, ChangesSinceAVersionAndWaitingForThem)
{
  LiveState live(3);
  live.set("safety", { { "state", "FULL_SPEED" } }, 10.0);
  const std::uint64_t v1 = live.version();
  live.set("io", { { "doors", json::array() } }, 11.0);
  for (int i = 0; i < 5; ++i)
    live.addMessage({ { "text", "m" + std::to_string(i) } }, 12.0 + i);
  const json c = live.changesSince(v1);
  EXPECT_FALSE(c["parts"].contains("safety"));
  EXPECT_TRUE(c["parts"].contains("io"));
  EXPECT_DOUBLE_EQ(c["parts"]["io"]["received_ms"].get<double>(), 11.0);
  ASSERT_EQ(c["messages"].size(), 3u) << "only the newest max_messages";
  EXPECT_EQ(c["messages"][2]["text"], "m4");
  EXPECT_FALSE(live.waitNewer(live.version(), 20)) << "nothing new";
  const std::uint64_t v = live.version();
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    live.set("safety", { { "state", "PROTECTIVE_STOP" } }, 20.0);
  });
  EXPECT_TRUE(live.waitNewer(v, 5000));
  t.join();
  EXPECT_EQ(live.changesSince(v)["parts"]["safety"]["value"]["state"], "PROTECTIVE_STOP");
  // Closed (shutdown): a waiter wakes at once, and later waits do not block.
  const std::uint64_t now = live.version();
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    live.close();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(live.waitNewer(now, 10000));
  closer.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5)) << "woken by close, not by the timeout";
  EXPECT_FALSE(live.waitNewer(now, 10000));
}
