// The scanners' kernels (Google Benchmark), beside the depth pipeline's (./cell bench runs both):
// on the scans of config/scenarios/scanner_people.yaml (three people walking in the cabin near
// the working robot), per scan on one core:
//   scan_points    the ranges to cell-frame points (REP 117 values read)
//   reference      which of those points the cell's reference explains (the description cut at
//                  the scan plane, following the robot), for every point of the scan
//   clustering     clusterPoints + pairLegs on the points the reference does not explain
// Usage: bench_scan_kernels [--benchmark_* flags]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <vector>

#include "../../test/sim_scanner_run.h"

using namespace scanner_zones;
namespace sim = scanner_zones::testing;

namespace
{

struct Scan
{
  std::size_t scanner = 0;
  std::vector<float> ranges;
  ScanPoints points;
  std::vector<Eigen::Vector2d> intrusions;  // the points the reference does not explain
};

struct Scans
{
  std::vector<ScannerConfig> scanners;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<Scan> scans;
  std::unique_ptr<ScannerZones> zones;  // its reference at the last scan's joint state
  std::unique_ptr<cell_model::RobotParts> robot;
  DetectionConfig detection;
};

const Scans& scans()
{
  static const Scans s = [] {
    Scans out;
    const cell_sim::SensorsConfig sensors = cell_sim::loadSensorsConfig(sim::cellPackage() + "/config/sensors.yaml");
    cell_sim::Scenario scenario = cell_sim::loadScenario(sim::cellPackage() + "/config/scenarios/scanner_people.yaml");
    cell_sim::CellSimulatorOptions options;
    options.robot_without_safety = true;
    cell_sim::CellSimulator simulator(sim::cellModel(), sensors, scenario, options);
    for (const auto& c : sensors.cameras)
      simulator.setCameraRendered(c.name, false);
    simulator.setGroundTruthImages(false);
    const sim::CellScanners cell = sim::cellScanners(sensors, sim::cellConfig());
    out.detection = cell.config.detection;
    const cell_model::CellModel& model = sim::cellModel();
    out.robot = std::make_unique<cell_model::RobotParts>(model, model.subtreeLinks("track_carriage"), cell_sim::shippedTools(), "tool_mount");
    out.scanners = cell.scanners;
    out.poses = cell.poses;
    const auto& index = cell.index;
    const ScannerZonesConfig& config = cell.config;
    out.zones = std::make_unique<ScannerZones>(model, *out.robot, config, out.scanners);
    cell_model::JointPositions q;
    std::string tool;
    while (!simulator.finished() && out.scans.size() < 400)
    {
      const auto step = simulator.step();
      for (const auto& js : step.joint_states)
      {
        for (std::size_t i = 0; i < js.names.size(); ++i)
          q[js.names[i]] = js.positions[i];
        tool = js.tool;
      }
      if (step.time_s < 2.0 || step.scans.empty())
        continue;  // the people walk in first
      out.zones->onJoints(q, tool, 100.0 + step.time_s);
      for (const auto& scan : step.scans)
      {
        Scan s;
        s.scanner = index.at(scan.scanner);
        s.ranges = scan.ranges;
        s.points = scanPoints(out.scanners[s.scanner], s.ranges, out.poses[s.scanner]);
        for (const auto& p : s.points.points)
          if (!out.zones->reference().isReference(p))
            s.intrusions.push_back(p);
        out.scans.push_back(std::move(s));
      }
    }
    std::size_t intrusions = 0;
    for (const auto& s : out.scans)
      intrusions += s.intrusions.size();
    std::fprintf(stderr, "bench_scan_kernels: %zu scans of scanner_people, %.0f intrusion points per scan on average\n", out.scans.size(),
                 out.scans.empty() ? 0.0 : static_cast<double>(intrusions) / out.scans.size());
    return out;
  }();
  return s;
}

void BM_ScanPoints(benchmark::State& state)
{
  const Scans& s = scans();
  std::size_t i = 0;
  for (auto _ : state)
  {
    const Scan& scan = s.scans[i++ % s.scans.size()];
    ScanPoints p = scanPoints(s.scanners[scan.scanner], scan.ranges, s.poses[scan.scanner]);
    benchmark::DoNotOptimize(p.points.data());
  }
}

void BM_Reference(benchmark::State& state)
{
  const Scans& s = scans();
  std::size_t i = 0;
  for (auto _ : state)
  {
    const Scan& scan = s.scans[i++ % s.scans.size()];
    std::size_t n = 0;
    for (const auto& p : scan.points.points)
      n += s.zones->reference().isReference(p) ? 1 : 0;
    benchmark::DoNotOptimize(n);
  }
}

void BM_Clustering(benchmark::State& state)
{
  const Scans& s = scans();
  std::size_t i = 0;
  for (auto _ : state)
  {
    const Scan& scan = s.scans[i++ % s.scans.size()];
    const std::vector<Cluster> clusters = clusterPoints(scan.intrusions, s.detection);
    const std::vector<DetectedPerson> persons = pairLegs(clusters, s.detection);
    benchmark::DoNotOptimize(persons.data());
  }
}

}  // namespace

BENCHMARK(BM_ScanPoints)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Reference)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Clustering)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv)
{
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  if (scans().scans.empty())
  {
    std::fprintf(stderr, "bench_scan_kernels: no scan\n");
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
