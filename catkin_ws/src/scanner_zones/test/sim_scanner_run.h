// Test and benchmark helper: a scenario run through the simulator's core (no cameras rendered)
// with its scans, joint states and cell I/O fed to the ScannerZones core in one thread, the way
// the nodelet feeds it; every evaluation (one per pair of scans) is compared with the
// simulator's ground truth.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cell_sim/cell_simulator.h"
#include "cell_sim/scenario.h"
#include "cell_sim/shipped_cell.h"
#include "scanner_zones/scanner_zones.h"

namespace scanner_zones
{
namespace testing
{

inline const std::string& cellPackage() { return cell_sim::shippedCellPath(); }
inline const cell_model::CellModel& cellModel() { return cell_sim::shippedCellModel(); }

inline ScannerZonesConfig cellConfig()
{
  std::ifstream in(cellPackage() + "/config/scanner_zones.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return parseScannerZonesConfig(text.str());
}

/// The cell's scanners as ScannerZones takes them (config/sensors.yaml in the zones file's
/// order), their poses from the description, and `config` with the scan plane's height.
struct CellScanners
{
  std::vector<ScannerConfig> scanners;
  std::vector<Eigen::Isometry3d> poses;
  std::map<std::string, std::size_t> index;
  ScannerZonesConfig config;
};

inline CellScanners cellScanners(const cell_sim::SensorsConfig& sensors, const ScannerZonesConfig& config)
{
  CellScanners out;
  out.config = config;
  const cell_model::LinkPoses fixed = cellModel().linkPoses({}, true);
  for (const auto& name : config.scanners)
    for (const auto& s : sensors.scanners)
      if (s.name == name)
      {
        ScannerConfig c;
        c.name = name;
        c.angle_min_rad = s.angle_min;
        c.angle_increment_rad = s.angle_increment;
        c.beams = s.beams();
        c.range_min_m = s.range_min_m;
        c.range_max_m = s.range_max_m;
        out.index[name] = out.scanners.size();
        out.scanners.push_back(c);
        out.poses.push_back(fixed.at(name + "_link"));
        out.config.reference.plane_height_m = out.poses.back().translation().z();
      }
  return out;
}

/// What one run showed, against the truth.
struct RunReport
{
  std::size_t evaluations = 0, not_ok = 0;
  std::vector<std::string> not_ok_reasons;  ///< the first few
  // A truly present person is matched by a detected one within match_radius_m.
  /// (person, evaluation) pairs with the person inside, except the first entry_grace evaluations
  /// of an entry before its first detection (those are the entry's latency, scans_to_detect).
  /// An entry not detected within the grace counts from then on, as a miss until detected.
  std::size_t inside_evaluations = 0;
  std::size_t inside_detected = 0;      ///< ... of which detected inside the cabin
  std::size_t entries = 0;              ///< entries into the cabin (every one, detected or not)
  std::vector<int> scans_to_detect;     ///< per detected entry: evaluations from entering until detected
  /// Entries that ended (the person left, or the run ended) without ever being detected: each a
  /// miss that has no place in scans_to_detect. entries == scans_to_detect.size() + this.
  std::size_t entries_never_detected = 0;
  std::vector<std::string> never_detected;  ///< "NAME entered at T s, left/run ended after N evaluations"
  std::vector<double> position_error_m; ///< matched detections
  std::size_t false_persons = 0;        ///< evaluations reporting someone in the cabin where nobody is (0.6 m)
  double max_evaluation_s = 0.0;
  std::vector<double> evaluation_s;     ///< time per pair of scans (both onScan, reference, evaluate)
  double simulated_s = 0.0;
};

/// `entry_grace`: the evaluations after an entry that do not count in the share while inside
/// until the person is detected (the entry latency's bound, checked on scans_to_detect).
inline RunReport runScenario(const std::string& scenario_path, double match_radius_m = 0.5, double max_seconds = 1e9,
                             int entry_grace = 2)
{
  const cell_sim::SensorsConfig sensors = cell_sim::loadSensorsConfig(cellPackage() + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(scenario_path);
  cell_sim::CellSimulatorOptions options;
  options.robot_without_safety = true;  // no safety manager here: the robot follows its program
  cell_sim::CellSimulator sim(cellModel(), sensors, scenario, options);
  for (const auto& c : sensors.cameras)
    sim.setCameraRendered(c.name, false);
  sim.setGroundTruthImages(false);

  const ScannerZonesConfig config = cellConfig();
  const cell_model::CellModel& model = cellModel();
  const cell_model::RobotParts robot(model, model.subtreeLinks("track_carriage"), cell_sim::shippedTools(), "tool_mount");
  const CellScanners cell = cellScanners(sensors, config);
  const std::vector<ScannerConfig>& scanners = cell.scanners;
  const std::map<std::string, std::size_t>& index = cell.index;
  std::map<std::string, Eigen::Isometry3d> poses;
  for (const auto& [name, i] : index)
    poses[name] = cell.poses[i];
  ScannerZones zones(model, robot, cell.config, scanners);

  RunReport report;
  cell_model::JointPositions q;
  std::string tool;
  double steady = 100.0;  // the run's own steady clock: data time, as if paced to the wall clock
  std::map<std::string, bool> was_inside;
  std::map<std::string, int> waiting;  // person -> evaluations since entering, until detected
  std::map<std::string, double> entered_at;  // person -> time of the entry still waiting
  auto never = [&](const std::string& name, const char* how) {
    ++report.entries_never_detected;
    report.never_detected.push_back(name + " entered at " + std::to_string(entered_at[name]) + " s, " + how + " after " +
                                    std::to_string(waiting[name]) + " evaluations without being detected");
  };
  std::optional<cell_sim::GroundTruthSample> truth;
  double pending_s = 0.0;
  std::size_t pending_scans = 0;
  while (true)
  {
    const cell_sim::StepOutputs out = sim.step();
    steady = 100.0 + out.time_s;
    for (const auto& js : out.joint_states)
    {
      for (std::size_t i = 0; i < js.names.size(); ++i)
        q[js.names[i]] = js.positions[i];
      tool = js.tool;
    }
    if (out.cell_io)
    {
      bool open = false;
      for (const bool closed : out.cell_io->door_closed)
        open = open || !closed;
      zones.setCellState(open, "");
      tool = out.cell_io->mounted_tool;
    }
    if (out.distance_truth)
      truth = out.distance_truth;
    if (!out.scans.empty() && truth)
    {
      const auto t0 = std::chrono::steady_clock::now();
      zones.onJoints(q, tool, steady);
      for (const auto& scan : out.scans)
      {
        const ScannerConfig& c = scanners[index.at(scan.scanner)];
        zones.onScan(index.at(scan.scanner), scan.stamp_s, steady, { c.angle_min_rad, c.angle_increment_rad, scan.ranges.size() },
                     scan.ranges, poses.at(scan.scanner));
      }
      const Evaluation e = zones.evaluate(steady);
      if (const char* at = std::getenv("SCAN_DEBUG_T"); at && std::abs(out.time_s - std::atof(at)) < 0.012)
        for (const auto& scan : out.scans)
        {
          const ScanPoints pts = scanPoints(scanners[index.at(scan.scanner)], scan.ranges, poses.at(scan.scanner));
          for (const auto& p : truth->people)
            for (const auto& x : pts.points)
              if ((x - p.instant.body.position_xy).norm() < 0.4)
                std::fprintf(stderr, "PT %s %s %.3f %.3f ref %d\n", scan.scanner.c_str(), p.name.c_str(), x.x(), x.y(),
                             int(zones.reference().isReference(x)));
        }
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      // Per pair of scans: the scanners take turns (each evaluation brings one new scan), so a
      // pair is this evaluation and the one before it.
      pending_s += seconds;
      pending_scans += out.scans.size();
      if (pending_scans >= scanners.size())
      {
        report.evaluation_s.push_back(pending_s);
        report.max_evaluation_s = std::max(report.max_evaluation_s, pending_s);
        pending_s = 0.0;
        pending_scans = 0;
      }
      ++report.evaluations;
      if (!e.ok && out.time_s > 0.5)  // the first scans: no scan rate known yet
      {
        ++report.not_ok;
        if (report.not_ok_reasons.size() < 5 && !e.reasons.empty() && out.time_s > 0.5)
          report.not_ok_reasons.push_back(std::to_string(out.time_s) + ": " + e.reasons.front());
      }
      std::size_t truly_inside = 0;
      std::vector<bool> used(e.persons.size(), false);
      for (const auto& p : truth->people)
      {
        if (!p.instant.present)
          continue;
        const Eigen::Vector2d where = p.instant.body.position_xy;
        const bool inside = p.inside_cabin;
        truly_inside += inside ? 1 : 0;
        // The nearest detection inside the cabin.
        double best = match_radius_m;
        int match = -1;
        for (std::size_t k = 0; k < e.persons.size(); ++k)
        {
          const double d = (e.persons[k].track.person.position - where).norm();
          if (e.persons[k].inside_cabin == inside && d < best && !used[k])
          {
            best = d;
            match = static_cast<int>(k);
          }
        }
        if (match >= 0)
        {
          used[match] = true;
          report.position_error_m.push_back(best);
        }
        const bool entered = inside && !was_inside[p.name];
        was_inside[p.name] = inside;
        if (!inside)
        {
          if (waiting.count(p.name))  // left without ever being detected: a miss, not nothing
            never(p.name, "left");
          waiting.erase(p.name);
          continue;
        }
        if (entered)
        {
          ++report.entries;
          waiting[p.name] = 0;
          entered_at[p.name] = out.time_s;
        }
        if (waiting.count(p.name))
        {
          ++waiting[p.name];
          if (match >= 0)
          {
            report.scans_to_detect.push_back(waiting[p.name]);
            waiting.erase(p.name);
            continue;  // the entry's detection: counted in scans_to_detect
          }
          if (waiting[p.name] <= entry_grace)
            continue;  // entering, within the grace: counted in scans_to_detect, not in the share
          // Beyond the grace and still not detected: a miss in the share as well (below).
        }
        ++report.inside_evaluations;
        report.inside_detected += match >= 0 ? 1 : 0;
        if (match < 0 && std::getenv("SCAN_DEBUG"))
        {
          std::fprintf(stderr, "MISS t=%.3f %s at (%.2f, %.2f):", out.time_s, p.name.c_str(), where.x(), where.y());
          for (const auto& d : e.persons)
            std::fprintf(stderr, " [%.2f %.2f legs %zu in %d]", d.track.person.position.x(), d.track.person.position.y(), d.track.person.clusters.size(),
                         int(d.inside_cabin));
          std::fprintf(stderr, "\n");
        }
      }
      std::size_t unexplained = 0;  // reported inside the cabin, nobody there (a person in a doorway counts as there)
      for (const auto& d : e.persons)
      {
        bool near = false;
        for (const auto& p : truth->people)
          near = near || (p.instant.present && (p.instant.body.position_xy - d.track.person.position).norm() < 0.6);
        unexplained += d.inside_cabin && !near ? 1 : 0;
      }
      if (unexplained > 0)
      {
        ++report.false_persons;
        if (std::getenv("SCAN_DEBUG"))
        {
          std::fprintf(stderr, "EXTRA t=%.3f truly %zu:", out.time_s, truly_inside);
          for (const auto& d : e.persons)
            std::fprintf(stderr, " [%.2f %.2f legs %zu w %.2f in %d]", d.track.person.position.x(), d.track.person.position.y(),
                         d.track.person.clusters.size(), d.track.person.width_m, int(d.inside_cabin));
          for (const auto& p : truth->people)
            std::fprintf(stderr, " T(%.2f %.2f %d)", p.instant.body.position_xy.x(), p.instant.body.position_xy.y(), int(p.inside_cabin));
          std::fprintf(stderr, "\n");
        }
      }
    }
    if (out.finished || out.time_s >= max_seconds)
    {
      report.simulated_s = out.time_s;
      for (const auto& w : waiting)  // inside at the end, never detected since entering
        never(w.first, "run ended");
      break;
    }
  }
  return report;
}

inline double quantile(std::vector<double> v, double q)
{
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace testing
}  // namespace scanner_zones
