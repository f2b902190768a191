// The cell's ROS messages as the HMI's JSON (what the page reads; the field names are the
// messages' own). Plain functions: test_ros_json checks them without a ROS graph.
#pragma once

#include <cell_msgs/CellIO.h>
#include <cell_msgs/FusedDistance.h>
#include <cell_msgs/ProcessMessage.h>
#include <cell_msgs/SafetyEvent.h>
#include <cell_msgs/SafetyState.h>
#include <cell_msgs/ScannerZones.h>
#include <cell_msgs/SessionState.h>

#include <nlohmann/json.hpp>

#include <cmath>

namespace cell_hmi
{

/// JSON has no infinity or NaN: +inf ("nothing within reach") as the string "inf", NaN as null.
inline nlohmann::json finiteOr(double v)
{
  if (std::isnan(v))
    return nullptr;
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  return v;
}

inline nlohmann::json toJson(const cell_msgs::SafetyState& m)
{
  return { { "stamp_s", m.header.stamp.toSec() }, { "state", m.state }, { "rule", m.rule }, { "reasons", m.reasons },
           { "scaling", m.scaling }, { "speed_limit_active", static_cast<bool>(m.speed_limit_active) },
           { "speed_limit_mm_s", m.speed_limit_mm_s }, { "spindle_allowed", static_cast<bool>(m.spindle_allowed) },
           { "reset_needed", static_cast<bool>(m.reset_needed) }, { "phase", m.phase }, { "communication_active", static_cast<bool>(m.communication_active) },
           { "enter_requested", static_cast<bool>(m.enter_requested) }, { "event_log_ok", static_cast<bool>(m.event_log_ok) },
           { "event_log_error", m.event_log_error }, { "state_file_ok", static_cast<bool>(m.state_file_ok) },
           { "state_file_error", m.state_file_error }, { "d_min_m", m.d_min_m }, { "d_max_m", m.d_max_m } };
}

inline nlohmann::json toJson(const cell_msgs::FusedDistance& m)
{
  nlohmann::json cameras = nlohmann::json::array();
  for (std::size_t i = 0; i < m.cameras.size(); ++i)
    cameras.push_back({ { "name", m.cameras[i] },
                        { "used", i < m.camera_used.size() && m.camera_used[i] },
                        { "distance_m", i < m.camera_distances_m.size() ? finiteOr(m.camera_distances_m[i]) : nullptr } });
  return { { "stamp_s", m.header.stamp.toSec() }, { "valid", static_cast<bool>(m.valid) }, { "reasons", m.reasons },
           { "distance_m", finiteOr(m.distance_m) }, { "camera", m.camera }, { "robot_link", m.robot_link },
           { "protective_distance_m", finiteOr(m.protective_distance_m) }, { "cameras", cameras } };
}

inline nlohmann::json toJson(const cell_msgs::CellIO& m)
{
  nlohmann::json doors = nlohmann::json::array(), tools = nlohmann::json::array();
  for (std::size_t i = 0; i < m.door_names.size(); ++i)
    doors.push_back({ { "name", m.door_names[i] }, { "closed", i < m.door_closed.size() && m.door_closed[i] },
                      { "position", i < m.door_positions.size() ? finiteOr(m.door_positions[i]) : nullptr } });
  for (std::size_t i = 0; i < m.tool_names.size(); ++i)
    tools.push_back({ { "name", m.tool_names[i] }, { "parked", i < m.tool_parked.size() && m.tool_parked[i] },
                      { "mounted", m.tool_names[i] == m.mounted_tool } });
  return { { "doors", doors }, { "tools", tools }, { "mounted_tool", m.mounted_tool },
           { "spindle_running", static_cast<bool>(m.spindle_running) }, { "emergency_stop_pressed", static_cast<bool>(m.emergency_stop_pressed) } };
}

inline nlohmann::json toJson(const cell_msgs::ScannerZones& m)
{
  nlohmann::json persons = nlohmann::json::array();
  for (const auto& p : m.persons)
    persons.push_back({ { "id", p.id }, { "x_m", p.position.x }, { "y_m", p.position.y }, { "inside_cabin", static_cast<bool>(p.inside_cabin) },
                        { "in_protective_zone", static_cast<bool>(p.in_protective_zone) }, { "warning_zones", p.warning_zones },
                        { "robot_distance_m", finiteOr(p.robot_distance_m) }, { "unseen_s", p.unseen_s } });
  return { { "ok", static_cast<bool>(m.ok) }, { "reasons", m.reasons }, { "bank", m.bank }, { "protective_intruded", static_cast<bool>(m.protective_intruded) },
           { "persons_in_cabin", m.persons_in_cabin }, { "min_robot_distance_m", finiteOr(m.min_robot_distance_m) },
           { "persons", persons } };
}

inline nlohmann::json toJson(const cell_msgs::SessionState& m)
{
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : m.steps)
  {
    nlohmann::json parameters = nlohmann::json::array();
    for (std::size_t i = 0; i < s.parameter_names.size(); ++i)
      parameters.push_back({ { "name", s.parameter_names[i] },
                             { "value", i < s.parameter_values.size() ? finiteOr(s.parameter_values[i]) : nullptr },
                             { "editable", i < s.parameter_editable.size() && s.parameter_editable[i] },
                             { "min", i < s.parameter_min.size() ? finiteOr(s.parameter_min[i]) : nullptr },
                             { "max", i < s.parameter_max.size() ? finiteOr(s.parameter_max[i]) : nullptr } });
    steps.push_back({ { "id", s.id }, { "phase", s.phase }, { "tool", s.tool }, { "holder", s.holder }, { "module", s.module },
                      { "procedure", s.procedure }, { "state", s.state }, { "stage", s.stage }, { "reason", s.reason },
                      { "progress", s.progress }, { "parameters", parameters }, { "intervention", static_cast<bool>(s.intervention) },
                      { "started_s", s.started_s }, { "ended_s", s.ended_s } });
  }
  return { { "session_id", m.session_id }, { "strategy", m.strategy }, { "part", m.part }, { "modality", m.modality },
           { "state", m.state }, { "steps", steps }, { "current", m.current }, { "progress", m.progress },
           { "reason", m.reason }, { "last_sa_um", m.last_sa_um }, { "target_sa_um", m.target_sa_um },
           { "database_ok", static_cast<bool>(m.database_ok) } };
}

inline nlohmann::json toJson(const cell_msgs::ProcessMessage& m)
{
  const char* severity = m.severity == cell_msgs::ProcessMessage::ERROR ? "error"
                         : m.severity == cell_msgs::ProcessMessage::WARNING ? "warning" : "info";
  return { { "stamp_s", m.header.stamp.toSec() }, { "severity", severity }, { "source", m.source }, { "text", m.text } };
}

/// A safety event as a log line: warnings for stops and refusals, else info.
inline nlohmann::json toJson(const cell_msgs::SafetyEvent& m)
{
  const bool bad = m.cause.find("refused") != std::string::npos || m.to.find("STOP") != std::string::npos;
  std::string text = m.cause;
  if (!m.to.empty())
    text = m.from + " -> " + m.to + (m.cause.empty() ? "" : ": " + m.cause);
  return { { "stamp_s", m.header.stamp.toSec() }, { "severity", bad ? "warning" : "info" }, { "source", "safety manager" },
           { "text", text } };
}

}  // namespace cell_hmi
