#include "cell_sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include "cell_model/conversions.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace cell_sim
{
namespace
{

// A YAML node with the path that leads to it, so that every error names the key.
class Field
{
public:
  Field(YAML::Node node, std::string path, const std::string& origin) : node_(std::move(node)), path_(std::move(path)), origin_(origin) {}

  [[noreturn]] void fail(const std::string& what) const
  {
    throw ScenarioError(origin_ + ": " + (path_.empty() ? "top level" : path_) + ": " + what);
  }
  const std::string& path() const { return path_; }
  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  bool isScalar() const { return node_.IsScalar(); }

  void allowOnly(std::initializer_list<const char*> keys) const
  {
    if (!node_.IsMap())
      fail("must be a mapping");
    const std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& entry : node_)
    {
      const std::string key = entry.first.as<std::string>();
      if (!allowed.count(key))
      {
        std::string list;
        for (const auto& k : allowed)
          list += (list.empty() ? "" : ", ") + k;
        Field(entry.second, child(key), origin_).fail("unknown key (allowed here: " + list + ")");
      }
    }
  }
  bool has(const char* key) const { return node_.IsMap() && node_[key]; }
  Field operator[](const char* key) const
  {
    if (!has(key))
      fail(std::string("missing key '") + key + "'");
    return Field(node_[key], child(key), origin_);
  }
  std::vector<Field> items() const
  {
    if (!node_.IsSequence())
      fail("must be a list");
    std::vector<Field> out;
    for (std::size_t i = 0; i < node_.size(); ++i)
      out.emplace_back(node_[i], path_ + "[" + std::to_string(i) + "]", origin_);
    return out;
  }
  std::vector<std::pair<std::string, Field>> entries() const
  {
    if (!node_.IsMap())
      fail("must be a mapping");
    std::vector<std::pair<std::string, Field>> out;
    for (const auto& e : node_)
    {
      const std::string key = e.first.as<std::string>();
      out.emplace_back(key, Field(e.second, child(key), origin_));
    }
    return out;
  }

  double number(double min = -1e300, double max = 1e300) const
  {
    double v = 0.0;
    try
    {
      v = node_.as<double>();
    }
    catch (const YAML::Exception&)
    {
      fail("must be a number");
    }
    if (!std::isfinite(v) || v < min || v > max)
    {
      std::ostringstream range;
      range << "must be a number in [" << min << ", " << max << "], got " << v;
      fail(range.str());
    }
    return v;
  }
  double positive() const
  {
    const double v = number();
    if (!(v > 0.0))
      fail("must be > 0");
    return v;
  }
  std::string text() const
  {
    if (!node_.IsScalar())
      fail("must be a text");
    return node_.as<std::string>();
  }
  bool flag() const
  {
    try
    {
      return node_.as<bool>();
    }
    catch (const YAML::Exception&)
    {
      fail("must be true or false");
    }
  }
  std::string oneOf(std::initializer_list<const char*> choices) const
  {
    const std::string v = text();
    for (const char* c : choices)
      if (v == c)
        return v;
    std::string list;
    for (const char* c : choices)
      list += (list.empty() ? "" : ", ") + std::string(c);
    fail("must be one of: " + list + " (got '" + v + "')");
  }
  std::vector<double> numbers(std::size_t count) const
  {
    if (!node_.IsSequence() || node_.size() != count)
      fail("must be a list of " + std::to_string(count) + " numbers");
    std::vector<double> out;
    for (const auto& item : items())
      out.push_back(item.number());
    return out;
  }
  Eigen::Vector2d xy() const
  {
    const auto v = numbers(2);
    return { v[0], v[1] };
  }
  Eigen::Vector3d xyz() const
  {
    const auto v = numbers(3);
    return { v[0], v[1], v[2] };
  }
  std::vector<std::string> names() const
  {
    std::vector<std::string> out;
    for (const auto& item : items())
      out.push_back(item.text());
    return out;
  }

private:
  std::string child(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  YAML::Node node_;
  std::string path_;
  const std::string& origin_;
};

human_model::HandState handState(const Field& f)
{
  return f.oneOf({ "open", "closed" }) == "open" ? human_model::HandState::Open : human_model::HandState::Closed;
}

Eigen::Isometry3d pose(const Field& f)
{
  f.allowOnly({ "xyz", "rpy" });
  return cell_model::fromXyzRpy(f["xyz"].xyz(), f.has("rpy") ? f["rpy"].xyz() : Eigen::Vector3d::Zero());
}

RobotSpec parseRobot(const Field& f)
{
  f.allowOnly({ "tool", "loop", "program", "timing", "command_timeout_s" });
  RobotSpec robot;
  if (f.has("tool"))
    robot.tool = f["tool"].oneOf({ "", "none", "spindle", "fluidjet_lance", "qa_head" });
  if (robot.tool == "none")
    robot.tool.clear();
  if (f.has("loop"))
    robot.loop = f["loop"].flag();
  if (f.has("command_timeout_s"))
    robot.command_timeout_s = f["command_timeout_s"].positive();
  const auto program = f["program"].items();
  if (program.size() < 2)
    f["program"].fail("needs at least two waypoints");
  for (const auto& w : program)
  {
    w.allowOnly({ "axes", "tcp", "track", "speed_mm_s", "motion" });
    ProgramWaypoint wp;
    if (w.has("axes") == w.has("tcp"))
      w.fail("give either 'axes' (track_joint, joint_1..joint_6) or 'tcp' (a pose in the cell frame)");
    if (w.has("axes"))
      wp.axes = w["axes"].numbers(7);
    else
    {
      wp.tcp_in_cell = pose(w["tcp"]);
      wp.track_m = w.has("track") ? w["track"].number(-10, 10) : 0.0;
    }
    if (w.has("track") && w.has("axes"))
      w["track"].fail("'track' goes with 'tcp'; with 'axes' the track is the first value");
    if (w.has("speed_mm_s"))
      wp.tcp_speed_mm_s = w["speed_mm_s"].positive();
    if (w.has("motion"))
      wp.motion = w["motion"].oneOf({ "joint", "linear" }) == "linear" ? ProgramWaypoint::Motion::Linear
                                                                     : ProgramWaypoint::Motion::Joint;
    robot.program.push_back(wp);
  }
  if (f.has("timing"))
  {
    const Field t = f["timing"];
    t.allowOnly({ "speed_change_delay_s", "protective_stop_delay_s", "emergency_stop_delay_s", "resume_delay_s",
                  "deceleration_mm_s2", "emergency_deceleration_mm_s2", "acceleration_mm_s2" });
    auto& c = robot.timing;
    if (t.has("speed_change_delay_s")) c.speed_change_delay_s = t["speed_change_delay_s"].number(0, 10);
    if (t.has("protective_stop_delay_s")) c.protective_stop_delay_s = t["protective_stop_delay_s"].number(0, 10);
    if (t.has("emergency_stop_delay_s")) c.emergency_stop_delay_s = t["emergency_stop_delay_s"].number(0, 10);
    if (t.has("resume_delay_s")) c.resume_delay_s = t["resume_delay_s"].number(0, 10);
    if (t.has("deceleration_mm_s2")) c.deceleration_mm_s2 = t["deceleration_mm_s2"].positive();
    if (t.has("emergency_deceleration_mm_s2")) c.emergency_deceleration_mm_s2 = t["emergency_deceleration_mm_s2"].positive();
    if (t.has("acceleration_mm_s2")) c.acceleration_mm_s2 = t["acceleration_mm_s2"].positive();
  }
  return robot;
}

PersonAction parseAction(const Field& f)
{
  f.allowOnly({ "at", "walk", "stand", "reach", "raise_hands", "sit", "leave", "appear" });
  PersonAction a;
  a.at_s = f["at"].number(0, 1e6);
  int kinds = 0;
  if (f.has("walk"))
  {
    ++kinds;
    const Field w = f["walk"];
    w.allowOnly({ "to", "speed_mps" });
    a.type = PersonAction::Type::Walk;
    const Field to = w["to"];
    if (!to.isSequence() || to.items().empty())
      to.fail("must be a list of [x, y] points");
    if (to.items()[0].isSequence())
      for (const auto& p : to.items())
        a.waypoints.push_back(p.xy());
    else
      a.waypoints.push_back(to.xy());
    if (w.has("speed_mps"))
      a.speed_mps = w["speed_mps"].number(0.05, 3.0);
  }
  if (f.has("stand"))
  {
    ++kinds;
    const Field s = f["stand"];
    a.type = PersonAction::Type::Stand;
    if (s.isMap())
    {
      s.allowOnly({ "heading_deg" });
      if (s.has("heading_deg"))
        a.heading_rad = s["heading_deg"].number(-720, 720) * M_PI / 180.0;
    }
  }
  if (f.has("reach"))
  {
    ++kinds;
    const Field r = f["reach"];
    r.allowOnly({ "target", "hand", "duration_s" });
    a.type = PersonAction::Type::Reach;
    a.target = r["target"].xyz();
    const std::string hand = r.has("hand") ? r["hand"].oneOf({ "left", "right", "both" }) : "right";
    a.left = hand != "right";
    a.right = hand != "left";
    if (r.has("duration_s"))
      a.duration_s = r["duration_s"].positive();
  }
  if (f.has("raise_hands"))
  {
    ++kinds;
    const Field r = f["raise_hands"];
    r.allowOnly({ "left", "right", "duration_s" });
    a.type = PersonAction::Type::RaiseHands;
    if (!r.has("left") && !r.has("right"))
      r.fail("give the state of at least one hand: left: open|closed, right: open|closed");
    if (r.has("left"))
    {
      a.left = true;
      a.left_state = handState(r["left"]);
    }
    if (r.has("right"))
    {
      a.right = true;
      a.right_state = handState(r["right"]);
    }
    if (r.has("duration_s"))
      a.duration_s = r["duration_s"].positive();
  }
  if (f.has("sit"))
  {
    ++kinds;
    const Field s = f["sit"];
    a.type = PersonAction::Type::Sit;
    if (s.isMap())
    {
      s.allowOnly({ "seat_height_m", "duration_s" });
      if (s.has("seat_height_m"))
        a.seat_height_m = s["seat_height_m"].number(0.3, 0.8);
      if (s.has("duration_s"))
        a.duration_s = s["duration_s"].positive();
    }
  }
  if (f.has("leave"))
  {
    ++kinds;
    a.type = PersonAction::Type::Leave;
  }
  if (f.has("appear"))
  {
    ++kinds;
    const Field p = f["appear"];
    p.allowOnly({ "xy", "heading_deg" });
    a.type = PersonAction::Type::Appear;
    a.xy = p["xy"].xy();
    a.heading_rad = p.has("heading_deg") ? p["heading_deg"].number(-720, 720) * M_PI / 180.0 : 0.0;
  }
  if (kinds != 1)
    f.fail("needs exactly one of: walk, stand, reach, raise_hands, sit, leave, appear");
  return a;
}

PersonSpec parsePerson(const Field& f, std::size_t index)
{
  f.allowOnly({ "name", "sex", "percentile", "stature_m", "body_seed", "start", "start_when_open", "actions" });
  PersonSpec p;
  p.name = f.has("name") ? f["name"].text() : "person_" + std::to_string(index);
  if (f.has("sex"))
    p.sex = f["sex"].oneOf({ "female", "male" }) == "female" ? human_model::Sex::Female : human_model::Sex::Male;
  if (f.has("percentile"))
    p.percentile = f["percentile"].number(1, 99);
  if (f.has("stature_m"))
    p.stature_m = f["stature_m"].number(1.3, 2.2);
  p.body_seed = f.has("body_seed") ? static_cast<std::uint32_t>(f["body_seed"].number(0, 4294967295.0))
                                   : static_cast<std::uint32_t>(index + 1);
  const Field start = f["start"];
  start.allowOnly({ "xy", "heading_deg", "present" });
  p.start_xy = start["xy"].xy();
  if (start.has("heading_deg"))
    p.start_heading_rad = start["heading_deg"].number(-720, 720) * M_PI / 180.0;
  if (start.has("present"))
    p.present = start["present"].flag();
  if (f.has("start_when_open"))
    p.start_when_open = f["start_when_open"].text();
  if (f.has("actions"))
    for (const auto& a : f["actions"].items())
      p.actions.push_back(parseAction(a));
  for (std::size_t i = 1; i < p.actions.size(); ++i)
    if (p.actions[i].at_s < p.actions[i - 1].at_s)
      f["actions"].items()[i]["at"].fail("actions must be in time order");
  return p;
}

FaultSpec parseFault(const Field& f)
{
  f.allowOnly({ "at", "duration_s", "type", "camera", "scanner", "publisher", "rate_hz", "fraction", "xyz", "rpy", "delay_s" });
  FaultSpec fault;
  fault.at_s = f["at"].number(0, 1e6);
  if (f.has("duration_s"))
    fault.duration_s = f["duration_s"].positive();
  const std::string type = f["type"].oneOf({ "camera_freeze", "camera_silent", "camera_blinded", "camera_drift",
                                             "joint_states_delay", "joint_states_stop", "scanner_silent" });
  const bool camera = type.rfind("camera_", 0) == 0;
  const bool scanner = type == "scanner_silent";
  if (camera)
    fault.target = f["camera"].text();
  else if (f.has("camera"))
    f["camera"].fail("only camera faults name a camera");
  if (scanner)
    fault.target = f["scanner"].text();
  else if (f.has("scanner"))
    f["scanner"].fail("only scanner faults name a scanner");
  auto only = [&](const char* key, bool allowed) {
    if (f.has(key) && !allowed)
      f[key].fail("does not apply to a " + type + " fault");
  };
  only("rate_hz", type == "camera_freeze");
  only("fraction", type == "camera_blinded");
  only("xyz", type == "camera_drift");
  only("rpy", type == "camera_drift");
  only("delay_s", type == "joint_states_delay");
  only("publisher", type == "joint_states_stop");
  if (type == "camera_freeze")
  {
    fault.type = FaultSpec::Type::CameraFreeze;
    fault.rate_hz = f.has("rate_hz") ? f["rate_hz"].number(0, 29) : 0.0;
  }
  else if (type == "camera_silent")
    fault.type = FaultSpec::Type::CameraSilent;
  else if (type == "camera_blinded")
  {
    fault.type = FaultSpec::Type::CameraBlinded;
    fault.fraction = f["fraction"].number(0, 1);
  }
  else if (type == "camera_drift")
  {
    fault.type = FaultSpec::Type::CameraDrift;
    if (f.has("xyz"))
      fault.xyz = f["xyz"].xyz();
    if (f.has("rpy"))
      fault.rpy = f["rpy"].xyz();
  }
  else if (type == "joint_states_delay")
  {
    fault.type = FaultSpec::Type::JointStatesDelay;
    fault.delay_s = f["delay_s"].number(0.001, 10);
  }
  else if (type == "joint_states_stop")
  {
    fault.type = FaultSpec::Type::JointStatesStop;
    // With the joint states split (the robot driver and the door PLC): which publisher stops.
    if (f.has("publisher"))
      fault.target = f["publisher"].oneOf({ "robot", "doors" });
  }
  else
    fault.type = FaultSpec::Type::ScannerSilent;
  return fault;
}

SensorSpec parseSensors(const Field& f)
{
  f.allowOnly({ "depth_encoding", "cameras", "scanners", "depth_noise", "scan_noise" });
  SensorSpec s;
  if (f.has("depth_encoding"))
    s.depth_float = f["depth_encoding"].oneOf({ "16UC1", "32FC1" }) == "32FC1";
  if (f.has("cameras"))
    s.cameras = f["cameras"].names();
  if (f.has("scanners"))
    s.scanners = f["scanners"].names();
  if (f.has("depth_noise"))
  {
    const Field n = f["depth_noise"];
    n.allowOnly({ "axial", "lateral_px", "edge_jump_m_per_m", "max_incidence_deg", "min_range_m", "max_range_m" });
    auto& c = s.depth_noise;
    if (n.has("axial")) c.axial_noise = n["axial"].flag();
    if (n.has("lateral_px")) c.lateral_noise_px = n["lateral_px"].number(0, 10);
    if (n.has("edge_jump_m_per_m")) c.edge_jump_m_per_m = n["edge_jump_m_per_m"].positive();
    if (n.has("max_incidence_deg")) c.max_incidence_deg = n["max_incidence_deg"].number(1, 89.9);
    if (n.has("min_range_m")) c.min_range_m = n["min_range_m"].number(0, 10);
    if (n.has("max_range_m")) c.max_range_m = n["max_range_m"].positive();
    try
    {
      c.validate();
    }
    catch (const std::invalid_argument& e)
    {
      n.fail(e.what());
    }
  }
  if (f.has("scan_noise"))
  {
    const Field n = f["scan_noise"];
    n.allowOnly({ "range_sigma_m", "range_min_m", "range_max_m" });
    auto& c = s.scan_noise;
    if (n.has("range_sigma_m")) c.range_sigma_m = n["range_sigma_m"].number(0, 1);
    if (n.has("range_min_m")) c.range_min_m = n["range_min_m"].number(0, 10);
    if (n.has("range_max_m")) c.range_max_m = n["range_max_m"].positive();
    try
    {
      c.validate();
    }
    catch (const std::invalid_argument& e)
    {
      n.fail(e.what());
    }
  }
  return s;
}

}  // namespace

std::string FaultSpec::describe() const
{
  static const char* names[] = { "camera_freeze", "camera_silent", "camera_blinded", "camera_drift",
                                 "joint_states_delay", "joint_states_stop", "scanner_silent" };
  std::string s = names[static_cast<int>(type)];
  if (!target.empty())
    s += ":" + target;
  return s;
}

namespace
{
YAML::Node loadYaml(const std::string& yaml_text, const std::string& origin)
{
  try
  {
    return YAML::Load(yaml_text);
  }
  catch (const YAML::Exception& e)
  {
    throw ScenarioError(origin + ": not valid YAML: " + e.what());
  }
}
}  // namespace

Scenario parseScenario(const std::string& yaml_text, const std::string& origin)
{
  const YAML::Node root = loadYaml(yaml_text, origin);
  const Field top(root, "", origin);
  top.allowOnly({ "name", "description", "duration_s", "seed", "robot", "cell", "people", "door_actions", "faults", "sensors", "part" });
  Scenario s;
  s.name = top["name"].text();
  if (top.has("description"))
    s.description = top["description"].text();
  s.duration_s = top["duration_s"].number(0.1, 1e6);
  if (top.has("seed"))
    s.seed = static_cast<std::uint64_t>(top["seed"].number(0, 1e15));
  s.robot = parseRobot(top["robot"]);
  if (top.has("part"))
  {
    const Field part = top["part"];
    part.allowOnly({ "name", "origin", "yaw_deg", "seed" });
    s.part.name = part["name"].text();
    s.part.origin = part["origin"].xyz();
    if (part.has("yaw_deg"))
      s.part.yaw_rad = part["yaw_deg"].number(-360, 360) * M_PI / 180.0;
    if (part.has("seed"))
      s.part.seed = static_cast<std::uint64_t>(part["seed"].number(0, 1e15));
  }
  if (top.has("cell"))
  {
    const Field cell = top["cell"];
    cell.allowOnly({ "doors", "emergency_stop_pressed", "spindle_running" });
    if (cell.has("spindle_running"))
      s.spindle_running = cell["spindle_running"].flag();
    if (cell.has("doors"))
      for (const auto& [door, value] : cell["doors"].entries())
      {
        if (value.isScalar() && (value.text() == "open" || value.text() == "closed"))
        {
          if (value.text() == "open")
            s.open_doors.push_back(door);
          else
            s.doors[door] = 0.0;
        }
        else
          s.doors[door] = value.number(0, 3.2);
      }
    if (cell.has("emergency_stop_pressed"))
      s.emergency_stop_pressed = cell["emergency_stop_pressed"].flag();
  }
  if (top.has("people"))
  {
    std::set<std::string> names;
    const auto people = top["people"].items();
    for (std::size_t i = 0; i < people.size(); ++i)
    {
      s.people.push_back(parsePerson(people[i], i));
      if (!names.insert(s.people.back().name).second)
        people[i]["name"].fail("two people are called '" + s.people.back().name + "'");
    }
  }
  if (top.has("door_actions"))
    for (const auto& d : top["door_actions"].items())
    {
      d.allowOnly({ "at", "door", "open" });
      s.door_actions.push_back({ d["at"].number(0, 1e6), d["door"].text(), d["open"].flag() });
    }
  if (top.has("faults"))
    for (const auto& f : top["faults"].items())
      s.faults.push_back(parseFault(f));
  if (top.has("sensors"))
    s.sensors = parseSensors(top["sensors"]);
  return s;
}

namespace
{
std::string readText(const std::string& path, const char* what)
{
  std::ifstream in(path);
  if (!in)
    throw ScenarioError(path + ": cannot read the " + what);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}
}  // namespace

Scenario loadScenario(const std::string& path) { return parseScenario(readText(path, "scenario file"), path); }

std::vector<FaultSpec> parseFaults(const std::string& yaml_text, const std::string& origin)
{
  const YAML::Node root = loadYaml(yaml_text, origin);
  const Field top(root, "", origin);
  top.allowOnly({ "description", "faults" });
  std::vector<FaultSpec> faults;
  for (const auto& f : top["faults"].items())
    faults.push_back(parseFault(f));
  return faults;
}

std::vector<FaultSpec> loadFaults(const std::string& path) { return parseFaults(readText(path, "fault file"), path); }

}  // namespace cell_sim
