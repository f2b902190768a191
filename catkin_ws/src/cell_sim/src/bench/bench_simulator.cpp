// Benchmark (not a test): real-time factor and CPU of the whole simulator core, and the cost of
// its parts, on this machine. Usage:
//   bench_simulator [SCENARIO] [SIM_SECONDS]   (default: config/scenarios/default.yaml, 20 s)
// Prints: simulated seconds per wall second and per CPU second when run as fast as possible,
// and per-part times (ms per call), with every frame rendered whole and with the static cell
// rendered once per camera, in one run, and the ratio.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "cell_model/resource_path.h"
#include "cell_sim/cell_simulator.h"

using namespace cell_sim;

namespace
{

double cpuSeconds()
{
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wallSeconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char** argv)
{
  const std::string package = cell_model::findPackagePath("cell_description");
  const std::string scenario_path = argc > 1 && argv[1][0] ? argv[1] : package + "/config/scenarios/default.yaml";
  const double sim_seconds = argc > 2 ? std::stod(argv[2]) : 20.0;
  const auto model = cell_model::CellModel::fromFile(package + "/urdf/cell.urdf");
  const SensorsConfig sensors = loadSensorsConfig(package + "/config/sensors.yaml");
  Scenario scenario = loadScenario(scenario_path);
  scenario.duration_s = std::min(scenario.duration_s, sim_seconds);

  // The controller's reaction delays, measured the way the paper's tables 1-2 state them: from
  // the signal to the new speed.
  {
    auto measure = [&](double nominal, const SpeedRequest& before, const SpeedRequest& signal, double target) {
      ProgramWaypoint a, b;
      a.axes = { 0, -0.8, 0.3, -0.2, 0, 1.0, 0 };
      b.axes = { 0, 0.8, 0.3, -0.2, 0, 1.0, 0 };
      b.tcp_speed_mm_s = nominal;
      auto program = std::make_shared<RobotProgram>(model, "tool_mount", Eigen::Isometry3d::Identity(),
                                                    std::vector<ProgramWaypoint>{ a, b }, true);
      RobotController c(program, ControllerTiming());
      c.command(before, 0.0);
      double t = 0.0;
      for (; t < 2.0; t += 1e-4)
        c.step(t);
      const double t0 = t;
      c.command(signal, t0);
      for (; t < t0 + 3.0; t += 1e-4)
        if (c.step(t).tcp_speed_mm_s <= target + 1e-9)
          return t - t0;
      return -1.0;
    };
    using M = SpeedRequest::Mode;
    std::printf("controller delays (signal to new speed, s): 100->20 %.3f (paper 0.553), 50->20 %.3f (0.537), "
                "20->0 STZ %.3f (0.339), 100->0 SST %.3f (0.081)\n",
                measure(100, { M::Run, 1.0, 0.0 }, { M::Run, 0.2, 0.0 }, 20.0),
                measure(50, { M::Run, 1.0, 0.0 }, { M::Run, 1.0, 20.0 }, 20.0),
                measure(50, { M::Run, 1.0, 20.0 }, { M::ProtectiveStop, 1.0, 0.0 }, 0.0),
                measure(100, { M::Run, 1.0, 0.0 }, { M::EmergencyStop, 1.0, 0.0 }, 0.0));
  }

  // Twice in one run, as the nodelet runs it when nobody takes the ground-truth images: every
  // frame rendered whole with the whole noise model ("whole"), then the static cell rendered once
  // per camera with the moving parts' region against it ("static cell"). The frames are the same.
  struct Run
  {
    double wall = 0, cpu = 0, per_frame_ms = 0;
  };
  std::vector<Run> runs;
  for (const bool static_background : { false, true })
  {
    CellSimulatorOptions options;
    options.robot_without_safety = true;  // no safety manager here: the robot follows its program
    options.static_background = static_background;
    CellSimulator sim(model, sensors, scenario, options);
    sim.setGroundTruthImages(false);
    std::size_t frames = 0, scans = 0, joint_states = 0;
    const double wall0 = wallSeconds(), cpu0 = cpuSeconds();
    while (!sim.finished())
    {
      const StepOutputs out = sim.step();
      frames += out.depth_frames.size();
      scans += out.scans.size();
      joint_states += out.joint_states.size();
    }
    const double wall = wallSeconds() - wall0, cpu = cpuSeconds() - cpu0;
    const char* name = static_background ? "static cell" : "whole";
    if (!static_background)
    {
      std::printf("bench_simulator: scenario '%s', %.1f simulated s, %zu cameras, %zu scanners, %zu people\n",
                  scenario.name.c_str(), sim.time(), sensors.cameras.size(), sensors.scanners.size(), scenario.people.size());
      std::printf("  outputs: %zu depth frames (%.1f Hz), %zu scans (%.1f Hz), %zu joint states (%.1f Hz)\n", frames,
                  frames / sim.time(), scans, scans / sim.time(), joint_states, joint_states / sim.time());
    }
    std::printf("  [%s] as fast as possible: %.2f s wall, %.2f s CPU -> real-time factor %.2f, %.2f simulated s per CPU s\n",
                name, wall, cpu, sim.time() / wall, sim.time() / cpu);
    std::printf("  [%s] CPU needed at real time: %.0f %% of one core\n", name, 100.0 * cpu / sim.time());
    const auto& p = sim.profile();
    const auto per = [](double seconds, std::size_t calls) { return seconds * 1e3 / static_cast<double>(std::max<std::size_t>(1, calls)); };
    std::printf("  [%s] per call (ms): render %.2f, depth noise %.2f, scan %.2f, ground-truth distance %.3f, scene update %.3f\n",
                name, per(p.render_s, p.renders), per(p.noise_s, p.renders), per(p.scan_s, p.scans),
                per(p.distance_s, p.distances), per(p.scene_s, p.scene_updates));
    if (static_background)
      std::printf("  [%s] static cell renders: %zu (of %zu frames); moving parts' regions: %.0f %% of the frames' pixels\n",
                  name, p.static_renders, p.renders,
                  p.renders ? 100.0 * p.moving_pixels /
                                  (static_cast<double>(p.renders) * sensors.cameras.front().intrinsics.width *
                                   sensors.cameras.front().intrinsics.height)
                            : 0.0);
    runs.push_back({ wall, cpu, per(p.render_s + p.noise_s, p.renders) });
  }
  std::printf("  per camera frame (render + noise): %.2f ms -> %.2f ms, %.2fx faster; the whole simulator %.2fx (CPU)\n",
              runs[0].per_frame_ms, runs[1].per_frame_ms, runs[0].per_frame_ms / runs[1].per_frame_ms, runs[0].cpu / runs[1].cpu);
  return 0;
}
