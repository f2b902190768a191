// What the HMI shows live: the newest value of each part of the cell's state (as JSON), each with
// a version and the wall time its ROS message came in, the operator's message log, and the alarms
// (ISA-18.2: a priority, raised and cleared by the state, acknowledged by a user). ROS-free: the
// node fills it from its subscriptions, the HTTP side reads it and waits on it (Server-Sent Events).
#pragma once

#include <nlohmann/json.hpp>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>

namespace cell_hmi
{

/// ISA-18.2 priorities, most urgent first.
enum class AlarmPriority
{
  Critical = 1,
  High = 2,
  Medium = 3,
  Low = 4
};

class LiveState
{
public:
  explicit LiveState(std::size_t max_messages = 200);

  /// Sets one part (e.g. "session", "safety", "distance", "io", "scanners", "gestures") and
  /// counts a new version; `received_ms`: wall time (ms since the epoch) the message came in.
  void set(const std::string& part, nlohmann::json value, double received_ms);
  /// Appends to the message log (each an object with time, severity, source, text); the oldest go
  /// beyond max_messages.
  void addMessage(nlohmann::json message, double received_ms);

  /// Raises (or keeps) the alarm `key`; a raised alarm stays until cleared *and* acknowledged.
  void raiseAlarm(const std::string& key, AlarmPriority priority, const std::string& text, double now_ms);
  /// The condition is gone: an acknowledged alarm goes, an unacknowledged one shows "cleared".
  void clearAlarm(const std::string& key, double now_ms);
  /// False when there is no such alarm (or it was acknowledged already).
  bool acknowledgeAlarm(const std::string& key, const std::string& user, double now_ms);

  /// Everything: {"version", "parts": {name: {"value", "version", "received_ms"}}, "messages",
  /// "alarms"}.
  nlohmann::json snapshot() const;
  /// The parts, messages and alarms changed after `version` (the same shape; a message log entry
  /// counts as changed when it was added after `version`).
  nlohmann::json changesSince(std::uint64_t version) const;
  /// The newest part of `name` (null when never set).
  nlohmann::json part(const std::string& name) const;
  std::uint64_t version() const;
  /// Waits until the version passes `version` or `timeout_ms` go by; false on the timeout and
  /// once closed.
  bool waitNewer(std::uint64_t version, int timeout_ms) const;
  /// Wakes every waiter and makes every later wait return at once (at shutdown).
  void close();

private:
  struct Part
  {
    nlohmann::json value;
    std::uint64_t version = 0;
    double received_ms = 0.0;
  };
  struct Message
  {
    nlohmann::json value;
    std::uint64_t version = 0;
  };
  struct Alarm
  {
    AlarmPriority priority = AlarmPriority::Low;
    std::string text;
    bool active = true, acknowledged = false;
    double raised_ms = 0.0, cleared_ms = 0.0, acknowledged_ms = 0.0;
    std::string acknowledged_by;
    std::uint64_t version = 0;
  };
  nlohmann::json alarmsJson() const;  // caller holds mutex_
  void changed();                     // caller holds mutex_

  std::size_t max_messages_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::uint64_t version_ = 0;
  std::uint64_t alarms_version_ = 0;
  bool closed_ = false;
  std::map<std::string, Part> parts_;
  std::deque<Message> messages_;
  std::map<std::string, Alarm> alarms_;
};

}  // namespace cell_hmi

namespace cell_hmi
{
/// The alarms a part's new value raises or clears (ISA-18.2 priorities): the safety manager's
/// stops, latch, event log and state file; the distance not valid; the scanners not ok; the
/// database not reachable and a session stopped or failed; the cell's emergency-stop button.
/// `part` and `value` as given to LiveState::set (the JSON of ros_json.h).
void updateAlarms(LiveState& live, const std::string& part, const nlohmann::json& value, double now_ms);
}  // namespace cell_hmi
