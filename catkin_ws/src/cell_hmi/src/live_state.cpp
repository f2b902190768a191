#include "cell_hmi/live_state.h"

#include <algorithm>
#include <chrono>

namespace cell_hmi
{

LiveState::LiveState(std::size_t max_messages) : max_messages_(max_messages) {}

void LiveState::changed()
{
  ++version_;
  cv_.notify_all();
}

void LiveState::set(const std::string& part, nlohmann::json value, double received_ms)
{
  std::lock_guard<std::mutex> lock(mutex_);
  Part& p = parts_[part];
  p.value = std::move(value);
  p.received_ms = received_ms;
  changed();
  p.version = version_;
}

void LiveState::addMessage(nlohmann::json message, double received_ms)
{
  std::lock_guard<std::mutex> lock(mutex_);
  message["received_ms"] = received_ms;
  changed();
  messages_.push_back({ std::move(message), version_ });
  while (messages_.size() > max_messages_)
    messages_.pop_front();
}

void LiveState::raiseAlarm(const std::string& key, AlarmPriority priority, const std::string& text, double now_ms)
{
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = alarms_.find(key);
  if (it != alarms_.end() && it->second.active && it->second.priority == priority && it->second.text == text)
    return;  // no change
  Alarm& a = alarms_[key];
  const bool fresh = it == alarms_.end() || !a.active;
  a.priority = priority;
  a.text = text;
  a.active = true;
  if (fresh)
  {
    a.raised_ms = now_ms;
    a.acknowledged = false;
    a.acknowledged_by.clear();
  }
  changed();
  a.version = alarms_version_ = version_;
}

void LiveState::clearAlarm(const std::string& key, double now_ms)
{
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = alarms_.find(key);
  if (it == alarms_.end() || !it->second.active)
    return;
  changed();
  alarms_version_ = version_;
  if (it->second.acknowledged)
  {
    alarms_.erase(it);
    return;
  }
  it->second.active = false;
  it->second.cleared_ms = now_ms;
  it->second.version = version_;
}

bool LiveState::acknowledgeAlarm(const std::string& key, const std::string& user, double now_ms)
{
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = alarms_.find(key);
  if (it == alarms_.end() || it->second.acknowledged)
    return false;
  changed();
  alarms_version_ = version_;
  if (!it->second.active)
  {
    alarms_.erase(it);  // cleared and now acknowledged: gone
    return true;
  }
  it->second.acknowledged = true;
  it->second.acknowledged_by = user;
  it->second.acknowledged_ms = now_ms;
  it->second.version = version_;
  return true;
}

nlohmann::json LiveState::alarmsJson() const
{
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [key, a] : alarms_)
    out.push_back({ { "key", key },
                    { "priority", static_cast<int>(a.priority) },
                    { "text", a.text },
                    { "active", a.active },
                    { "acknowledged", a.acknowledged },
                    { "acknowledged_by", a.acknowledged_by },
                    { "raised_ms", a.raised_ms },
                    { "cleared_ms", a.cleared_ms } });
  // Most urgent first, then the newest.
  std::stable_sort(out.begin(), out.end(), [](const nlohmann::json& x, const nlohmann::json& y) {
    if (x["priority"] != y["priority"])
      return x["priority"].get<int>() < y["priority"].get<int>();
    return x["raised_ms"].get<double>() > y["raised_ms"].get<double>();
  });
  return out;
}

nlohmann::json LiveState::snapshot() const { return changesSince(0); }

nlohmann::json LiveState::changesSince(std::uint64_t version) const
{
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json out;
  out["version"] = version_;
  out["parts"] = nlohmann::json::object();
  for (const auto& [name, p] : parts_)
    if (p.version > version)
      out["parts"][name] = { { "value", p.value }, { "version", p.version }, { "received_ms", p.received_ms } };
  out["messages"] = nlohmann::json::array();
  for (const auto& m : messages_)
    if (m.version > version)
      out["messages"].push_back(m.value);
  if (alarms_version_ > version || version == 0)
    out["alarms"] = alarmsJson();
  return out;
}

nlohmann::json LiveState::part(const std::string& name) const
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = parts_.find(name);
  return it == parts_.end() ? nlohmann::json() : it->second.value;
}

std::uint64_t LiveState::version() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return version_;
}

bool LiveState::waitNewer(std::uint64_t version, int timeout_ms) const
{
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return version_ > version || closed_; }) && !closed_;
}

void LiveState::close()
{
  std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
  cv_.notify_all();
}

}  // namespace cell_hmi

namespace cell_hmi
{
namespace
{

std::string firstReason(const nlohmann::json& v)
{
  if (v.contains("reasons") && v["reasons"].is_array() && !v["reasons"].empty() && v["reasons"][0].is_string())
    return ": " + v["reasons"][0].get<std::string>();
  return "";
}

void alarmIf(LiveState& live, bool active, const std::string& key, AlarmPriority priority, const std::string& text, double now_ms)
{
  if (active)
    live.raiseAlarm(key, priority, text, now_ms);
  else
    live.clearAlarm(key, now_ms);
}

}  // namespace

void updateAlarms(LiveState& live, const std::string& part, const nlohmann::json& v, double now_ms)
{
  if (!v.is_object())
    return;
  if (part == "safety")
  {
    const std::string state = v.value("state", "");
    const std::string rule = v.value("rule", "");
    alarmIf(live, state == "EMERGENCY_STOP", "safety.emergency_stop", AlarmPriority::Critical,
            "emergency stop (" + rule + ")" + firstReason(v), now_ms);
    alarmIf(live, state == "PROTECTIVE_STOP", "safety.protective_stop", AlarmPriority::High,
            "protective stop (" + rule + ")" + firstReason(v), now_ms);
    alarmIf(live, v.value("reset_needed", false), "safety.reset_needed", AlarmPriority::Medium,
            "the safety manager needs a reset before the robot may move", now_ms);
    alarmIf(live, !v.value("event_log_ok", true), "safety.event_log", AlarmPriority::High,
            "the safety event log is not being kept: " + v.value("event_log_error", std::string()), now_ms);
    alarmIf(live, !v.value("state_file_ok", true), "safety.state_file", AlarmPriority::High,
            "the emergency-stop latch is not saved: " + v.value("state_file_error", std::string()), now_ms);
  }
  else if (part == "distance")
    alarmIf(live, !v.value("valid", true), "distance.invalid", AlarmPriority::High, "no valid depth distance" + firstReason(v), now_ms);
  else if (part == "scanners")
    alarmIf(live, !v.value("ok", true), "scanners.fault", AlarmPriority::High, "laser scanners" + firstReason(v), now_ms);
  else if (part == "io")
    alarmIf(live, v.value("emergency_stop_pressed", false), "io.emergency_stop", AlarmPriority::Critical,
            "the cell's emergency-stop button is pressed", now_ms);
  else if (part == "session")
  {
    alarmIf(live, !v.value("database_ok", true), "session.database", AlarmPriority::High,
            "the cell's database is not reachable: results are not being kept", now_ms);
    const std::string state = v.value("state", "");
    alarmIf(live, state == "stopped" || state == "aborted", "session.stopped", AlarmPriority::Medium,
            "the session " + state + (v.value("reason", std::string()).empty() ? "" : ": " + v.value("reason", std::string())), now_ms);
  }
}

}  // namespace cell_hmi
