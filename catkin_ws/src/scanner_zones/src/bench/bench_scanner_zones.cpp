// Benchmark and accuracy report of the scanners' channel on the simulator:
//   ./cell env rosrun scanner_zones bench_scanner_zones [SCENARIO...]
// (default: config/scenarios/scanner_people.yaml). Per scenario: detection against the ground
// truth (share of person-scans inside the cabin reported, scans from entering to being reported,
// position error), false persons, and the time per pair of scans (both scans to points, the
// reference following the joint states, clusters, persons, zones) on one core.
#include <cstdio>
#include <string>
#include <vector>

#include "../../test/sim_scanner_run.h"

namespace sim = scanner_zones::testing;

int main(int argc, char** argv)
{
  std::vector<std::string> scenarios;
  for (int i = 1; i < argc; ++i)
    scenarios.emplace_back(argv[i]);
  if (scenarios.empty())
    scenarios.push_back(sim::cellPackage() + "/config/scenarios/scanner_people.yaml");
  for (const auto& path : scenarios)
  {
    const sim::RunReport r = sim::runScenario(path);
    int worst_entry = 0;
    for (const int n : r.scans_to_detect)
      worst_entry = std::max(worst_entry, n);
    std::vector<double> ms;
    for (const double s : r.evaluation_s)
      ms.push_back(1e3 * s);
    double mean = 0.0;
    for (const double v : ms)
      mean += v / static_cast<double>(ms.empty() ? 1 : ms.size());
    std::printf("%s: %.1f simulated s, %zu evaluations (%zu not trusted after 0.5 s)\n", path.c_str(), r.simulated_s, r.evaluations,
                r.not_ok);
    for (const auto& reason : r.not_ok_reasons)
      std::printf("  not trusted: %s\n", reason.c_str());
    if (r.inside_evaluations > 0)
      std::printf("  inside the cabin: %zu of %zu person-scans reported (%.3f %%); %zu entries, reported after at most %d scans\n",
                  r.inside_detected, r.inside_evaluations, 100.0 * r.inside_detected / r.inside_evaluations, r.scans_to_detect.size(),
                  worst_entry);
    if (!r.position_error_m.empty())
      std::printf("  position error: median %.3f m, p95 %.3f m, max %.3f m (%zu matches)\n",
                  sim::quantile(r.position_error_m, 0.5), sim::quantile(r.position_error_m, 0.95),
                  sim::quantile(r.position_error_m, 1.0), r.position_error_m.size());
    std::printf("  evaluations reporting a person in the cabin where nobody is: %zu\n", r.false_persons);
    std::printf("  time per pair of scans: mean %.3f ms, median %.3f ms, p95 %.3f ms, p99 %.3f ms, max %.3f ms (%zu pairs)\n", mean,
                sim::quantile(ms, 0.5), sim::quantile(ms, 0.95), sim::quantile(ms, 0.99), sim::quantile(ms, 1.0),
                ms.size());
  }
  return 0;
}
