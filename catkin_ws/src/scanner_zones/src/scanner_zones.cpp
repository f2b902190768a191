#include "scanner_zones/scanner_zones.h"

#include "cell_model/yaml_fields.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace scanner_zones
{

// ---------------------------------------------------------------------------------------------
// Configuration

namespace
{

using cell_model::yamlAllowOnly;

template <typename T>
void read(const YAML::Node& node, const char* key, const std::string& path, T& value)
{
  cell_model::yamlRead(node, key, path, value);
}

Eigen::Vector2d readXY(const YAML::Node& node, const std::string& path)
{
  if (!node.IsSequence() || node.size() != 2)
    throw std::invalid_argument(path + ": must be [x, y]");
  try
  {
    return { node[0].as<double>(), node[1].as<double>() };
  }
  catch (const YAML::Exception&)
  {
    throw std::invalid_argument(path + ": must be [x, y] numbers");
  }
}

// A polygon: a list of [x, y], or the word "cabin".
Region readRegion(const YAML::Node& node, const std::string& path, const Region* cabin)
{
  if (node.IsScalar() && node.as<std::string>() == "cabin" && cabin)
    return *cabin;
  if (!node.IsSequence())
    throw std::invalid_argument(path + ": must be a list of [x, y] (or \"cabin\")");
  Polygon polygon;
  for (std::size_t i = 0; i < node.size(); ++i)
    polygon.push_back(readXY(node[i], path + "[" + std::to_string(i) + "]"));
  validatePolygon(polygon, path);
  return Region(polygon);
}

}  // namespace

void ScannerZonesConfig::validate() const
{
  if (scanners.empty())
    throw std::invalid_argument("scanners: at least one scanner");
  if (std::set<std::string>(scanners.begin(), scanners.end()).size() != scanners.size())
    throw std::invalid_argument("scanners: a name appears twice");
  reference.validate();
  detection.validate();
  tracking.validate();
  health.validate();
  if (!(max_scan_skew_s > 0.0 && max_scan_skew_s < 1.0))
    throw std::invalid_argument("max_scan_skew_s must be in (0, 1) s");
  if (!(max_joint_age_s > 0.0 && max_joint_age_s < 10.0))
    throw std::invalid_argument("max_joint_age_s must be in (0, 10) s");
  if (zones.cabin.empty())
    throw std::invalid_argument("cabin: missing");
  if (zones.banks.empty())
    throw std::invalid_argument("banks: at least one zone bank");
}

ScannerZonesConfig parseScannerZonesConfig(const std::string& yaml_text)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(yaml_text);
  }
  catch (const YAML::Exception& e)
  {
    throw std::invalid_argument(std::string("not YAML: ") + e.what());
  }
  yamlAllowOnly(root, "",
            { "scanners", "reference", "detection", "tracking", "health", "max_scan_skew_s", "max_joint_age_s", "cabin", "banks" });
  ScannerZonesConfig c;
  read(root, "scanners", "", c.scanners);
  if (const YAML::Node r = root["reference"])
  {
    yamlAllowOnly(r, "reference", { "band_m", "tolerance_m", "resolution_m", "min_xy", "max_xy" });
    read(r, "band_m", "reference", c.reference.band_m);
    read(r, "tolerance_m", "reference", c.reference.tolerance_m);
    read(r, "resolution_m", "reference", c.reference.resolution_m);
    if (r["min_xy"])
      c.reference.min_xy = readXY(r["min_xy"], "reference.min_xy");
    if (r["max_xy"])
      c.reference.max_xy = readXY(r["max_xy"], "reference.max_xy");
  }
  if (const YAML::Node d = root["detection"])
  {
    yamlAllowOnly(d, "detection", { "cluster_gap_m", "min_width_m", "min_points", "leg_pair_distance_m" });
    read(d, "cluster_gap_m", "detection", c.detection.cluster_gap_m);
    read(d, "min_width_m", "detection", c.detection.min_width_m);
    read(d, "min_points", "detection", c.detection.min_points);
    read(d, "leg_pair_distance_m", "detection", c.detection.leg_pair_distance_m);
  }
  if (const YAML::Node t = root["tracking"])
  {
    yamlAllowOnly(t, "tracking", { "gate_m", "hold_s", "exit_margin_m" });
    read(t, "gate_m", "tracking", c.tracking.gate_m);
    read(t, "hold_s", "tracking", c.tracking.hold_s);
    read(t, "exit_margin_m", "tracking", c.tracking.exit_margin_m);
  }
  c.health.min_rate_hz = 25.0;  // the scanners send about 33 scans a second
  c.health.max_age_s = 0.1;
  c.health.max_repeats = 3;
  c.health.max_invalid_fraction = 0.5;
  if (const YAML::Node h = root["health"])
  {
    yamlAllowOnly(h, "health", { "min_rate_hz", "max_invalid_fraction", "max_age_s", "max_repeats", "rate_window_s" });
    read(h, "min_rate_hz", "health", c.health.min_rate_hz);
    read(h, "max_invalid_fraction", "health", c.health.max_invalid_fraction);
    read(h, "max_age_s", "health", c.health.max_age_s);
    read(h, "max_repeats", "health", c.health.max_repeats);
    read(h, "rate_window_s", "health", c.health.rate_window_s);
  }
  c.health.frame_name = "scan";
  c.health.element_name = "beams";
  read(root, "max_scan_skew_s", "", c.max_scan_skew_s);
  read(root, "max_joint_age_s", "", c.max_joint_age_s);
  if (!root["cabin"])
    throw std::invalid_argument("cabin: missing");
  c.zones.cabin = readRegion(root["cabin"], "cabin", nullptr);
  const YAML::Node banks = root["banks"];
  if (!banks || !banks.IsSequence())
    throw std::invalid_argument("banks: must be a list");
  std::set<std::string> names;
  for (std::size_t i = 0; i < banks.size(); ++i)
  {
    const std::string path = "banks[" + std::to_string(i) + "]";
    const YAML::Node b = banks[i];
    yamlAllowOnly(b, path, { "name", "phases", "doors", "protective", "warnings" });
    ZoneBank bank;
    read(b, "name", path, bank.name);
    if (bank.name.empty() || !names.insert(bank.name).second)
      throw std::invalid_argument(path + ".name: missing or not unique");
    read(b, "phases", path, bank.phases);
    for (const auto& phase : bank.phases)
      if (phase != "SO" && phase != "QA" && phase != "AF" && phase != "FP" && phase != "MF")
        throw std::invalid_argument(path + ".phases: '" + phase + "' is not one of SO, QA, AF, FP, MF");
    std::string doors = "any";
    read(b, "doors", path, doors);
    if (doors == "any")
      bank.doors = ZoneBank::Doors::Any;
    else if (doors == "closed")
      bank.doors = ZoneBank::Doors::Closed;
    else if (doors == "open")
      bank.doors = ZoneBank::Doors::Open;
    else
      throw std::invalid_argument(path + ".doors: '" + doors + "' is not any, closed or open");
    if (!b["protective"])
      throw std::invalid_argument(path + ".protective: missing");
    bank.protective = readRegion(b["protective"], path + ".protective", &c.zones.cabin);
    if (const YAML::Node w = b["warnings"])
    {
      if (!w.IsSequence())
        throw std::invalid_argument(path + ".warnings: must be a list");
      for (std::size_t k = 0; k < w.size(); ++k)
      {
        const std::string wpath = path + ".warnings[" + std::to_string(k) + "]";
        yamlAllowOnly(w[k], wpath, { "name", "polygon" });
        WarningZone zone;
        read(w[k], "name", wpath, zone.name);
        if (zone.name.empty())
          throw std::invalid_argument(wpath + ".name: missing");
        if (!w[k]["polygon"])
          throw std::invalid_argument(wpath + ".polygon: missing");
        zone.region = readRegion(w[k]["polygon"], wpath + ".polygon", &c.zones.cabin);
        bank.warnings.push_back(std::move(zone));
      }
    }
    c.zones.banks.push_back(std::move(bank));
  }
  c.validate();
  return c;
}

// ---------------------------------------------------------------------------------------------
// Evaluation

struct ScannerZones::ScannerState
{
  explicit ScannerState(const cell_model::HealthConfig& health) : monitor(health) {}
  cell_model::SensorHealthMonitor monitor;
  ScanPoints points;
  double stamp_s = 0.0;
  bool has_points = false;
};

ScannerZones::ScannerZones(const cell_model::CellModel& model, const cell_model::RobotParts& robot,
                           const ScannerZonesConfig& config, const std::vector<ScannerConfig>& scanners)
  : config_(config), scanners_(scanners), tracker_(config.tracking)
{
  config_.validate();
  if (scanners_.size() != config_.scanners.size())
    throw std::invalid_argument("ScannerZones: " + std::to_string(scanners_.size()) + " scanner configs for " +
                                std::to_string(config_.scanners.size()) + " scanners");
  for (const auto& s : scanners_)
  {
    s.validate();
    states_.push_back(std::make_unique<ScannerState>(config_.health));
  }
  reference_ = std::make_unique<CellReference>(model, robot, config_.reference);
}

ScannerZones::~ScannerZones() = default;

void ScannerZones::onScan(std::size_t index, double stamp_s, double arrival_s, const ScanLayout& layout,
                          const std::vector<float>& ranges, const std::optional<Eigen::Isometry3d>& cell_T_scanner)
{
  ScannerState& s = *states_.at(index);
  const ScannerConfig& config = scanners_[index];
  std::string problem = checkLayout(config, layout);
  if (problem.empty() && layout.beams != ranges.size())
    problem = "the scan has " + std::to_string(ranges.size()) + " ranges for " + std::to_string(layout.beams) + " beams";
  if (problem.empty() && !cell_T_scanner)
    problem = "no pose of " + config.name + "_link in the cell (TF)";
  if (!problem.empty())
  {
    onBadScan(index, arrival_s, problem);
    return;
  }
  s.points = scanPoints(config, ranges, *cell_T_scanner);
  s.stamp_s = stamp_s;
  s.has_points = true;
  s.monitor.onFrame(stamp_s, arrival_s, s.points.invalid, ranges.size(),
                    cell_model::contentHash(reinterpret_cast<const std::uint8_t*>(ranges.data()), ranges.size() * sizeof(float)));
}

void ScannerZones::onBadScan(std::size_t index, double arrival_s, const std::string& why)
{
  ScannerState& s = *states_.at(index);
  s.monitor.onMalformed(arrival_s, why);
  s.has_points = false;  // its last good scan no longer stands for it
}

void ScannerZones::onJoints(const cell_model::JointPositions& q, const std::string& mounted_tool, double arrival_s)
{
  try
  {
    reference_->update(q, mounted_tool);
    reference_problem_.clear();
    last_joints_s_ = arrival_s;
  }
  catch (const std::exception& e)
  {
    reference_problem_ = std::string("the reference cannot follow the joint states: ") + e.what();
  }
}

void ScannerZones::setRootPose(const Eigen::Isometry3d& cell_T_root) { reference_->setRootPose(cell_T_root); }

void ScannerZones::onBadJoints(const std::string& why)
{
  reference_problem_ = "joint state rejected: " + why;
}

void ScannerZones::setCellState(bool any_door_open, const std::string& phase)
{
  any_door_open_ = any_door_open;
  phase_ = phase;
  cell_state_known_ = true;
  cell_state_problem_.clear();
}

void ScannerZones::onBadCellState(const std::string& why)
{
  cell_state_problem_ = why;
}

Evaluation ScannerZones::evaluate(double now_s)
{
  Evaluation e;
  std::ostringstream why;
  double newest = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < states_.size(); ++i)
  {
    e.health.push_back(states_[i]->monitor.evaluate(now_s));
    for (const auto& reason : e.health.back().reasons)
      e.reasons.push_back(scanners_[i].name + ": " + reason);
    if (states_[i]->has_points)
    {
      newest = std::max(newest, states_[i]->stamp_s);
      if (states_[i]->points.points.empty())
        e.reasons.push_back(scanners_[i].name + ": no beam hit anything (the cabin's walls are always in range)");
    }
  }
  e.stamp_s = std::isfinite(newest) ? newest : 0.0;
  if (!reference_problem_.empty())
    e.reasons.push_back(reference_problem_);
  else if (now_s - last_joints_s_ > config_.max_joint_age_s)
  {
    why << "joint states stale: the last one " << now_s - last_joints_s_ << " s ago (max " << config_.max_joint_age_s << " s)";
    e.reasons.push_back(why.str());
  }
  const ZoneBank* bank = config_.zones.select(any_door_open_, phase_);
  if (!cell_state_problem_.empty())
    e.reasons.push_back("cell state rejected: " + cell_state_problem_);
  if (!cell_state_known_)
    e.reasons.push_back("no cell I/O yet: the doors, and so the zone bank, are unknown");
  else if (!bank)
    e.reasons.push_back("no zone bank applies (doors " + std::string(any_door_open_ ? "open" : "closed") + ", phase '" +
                        phase_ + "')");

  // Every scanner's newest points count, also those of a scanner that lags (stricter: it may
  // still see someone); a lag is a fault by itself.
  std::vector<Eigen::Vector2d> intruders;
  for (std::size_t i = 0; i < states_.size(); ++i)
  {
    const ScannerState& s = *states_[i];
    if (!s.has_points)
      continue;
    if (newest - s.stamp_s > config_.max_scan_skew_s)
    {
      why.str("");
      why << scanners_[i].name << ": its newest scan is " << newest - s.stamp_s << " s older than the other's";
      e.reasons.push_back(why.str());
    }
    for (const auto& p : s.points.points)
      if (!reference_->ready() || !reference_->isReference(p))
        intruders.push_back(p);
  }
  e.clusters = clusterPoints(intruders, config_.detection);
  if (!reference_->ready() || !reference_problem_.empty())
  {
    // Without the reference every wall is an "intruder": no tracks from that (ok is false anyway).
    tracker_.clear();
    e.clusters.clear();
  }
  else if (std::isfinite(newest) && newest != tracked_stamp_s_)
  {
    tracker_.update(newest, pairLegs(e.clusters, config_.detection), e.clusters, config_.zones.cabin);
    tracked_stamp_s_ = newest;
  }
  const Region& footprint = reference_->robotFootprintRegion();
  if (bank)
  {
    e.bank = bank->name;
    for (const auto& w : bank->warnings)
      e.warning_zones.push_back(w.name);
    e.warning_intruded.assign(bank->warnings.size(), false);
  }
  for (const Track& track : tracker_.tracks())
  {
    PersonReport r;
    r.track = track;
    r.inside_cabin = config_.zones.cabin.contains(track.person.position);
    r.robot_distance_m = std::numeric_limits<double>::infinity();
    std::vector<bool> in_warning(bank ? bank->warnings.size() : 0, false);
    for (const auto& p : track.points)
      {
        r.robot_distance_m = std::min(r.robot_distance_m, footprint.distanceTo(p));
        if (!bank)
          continue;
        r.in_protective_zone = r.in_protective_zone || bank->protective.contains(p);
        for (std::size_t w = 0; w < in_warning.size(); ++w)
          in_warning[w] = in_warning[w] || bank->warnings[w].region.contains(p);
      }
    for (std::size_t w = 0; w < in_warning.size(); ++w)
      if (in_warning[w])
      {
        r.warning_zones.push_back(bank->warnings[w].name);
        e.warning_intruded[w] = true;
      }
    e.protective_intruded = e.protective_intruded || r.in_protective_zone;
    e.persons_in_cabin += r.inside_cabin ? 1 : 0;
    if (std::isfinite(r.robot_distance_m) && (e.min_robot_distance_m < 0.0 || r.robot_distance_m < e.min_robot_distance_m))
      e.min_robot_distance_m = r.robot_distance_m;
    e.persons.push_back(std::move(r));
  }
  e.ok = e.reasons.empty();
  return e;
}

}  // namespace scanner_zones
