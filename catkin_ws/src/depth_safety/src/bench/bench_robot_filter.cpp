// Benchmark (not a test): virtual robot render + readback + eq. 5 filter per 512x424 frame with
// the whole robot in view, on one core. Usage: bench_robot_filter [FRAMES]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "cell_model/resource_path.h"
#include "cell_sim/cell_simulator.h"
#include "depth_safety/robot_depth_model.h"
#include "depth_safety/robot_filter.h"

using namespace depth_safety;

int main(int argc, char** argv)
{
  const int frames = argc > 1 ? std::atoi(argv[1]) : 300;
  const std::string package = cell_model::findPackagePath("cell_description");
  const auto cell = cell_model::CellModel::fromFile(package + "/urdf/cell.urdf");
  const auto sensors = cell_sim::loadSensorsConfig(package + "/config/sensors.yaml");
  cell_sim::Scenario scenario = cell_sim::loadScenario(package + "/config/scenarios/default.yaml");
  scenario.duration_s = 0.05;
  scenario.sensors.cameras = { "kinect_inner_left" };
  cell_sim::CellSimulatorOptions options;
  options.robot_without_safety = true;  // no safety manager here: the robot follows its program
  cell_sim::CellSimulator sim(cell, sensors, scenario, options);
  cell_sim::DepthFrame frame;
  for (const auto& out : sim.stepsUntilEnd())
    if (!out.depth_frames.empty())
      frame = out.depth_frames.back();
  RobotDepthModel model(cell, cell.subtreeLinks("track_carriage"), { "spindle", "fluidjet_lance", "qa_head" }, "tool_mount",
                        PaddingConfig(), 512, 424);
  const auto& c = sensors.cameras[0].intrinsics;
  const depth_render::PinholeCamera camera{ c.width, c.height, c.fx, c.fy, c.cx, c.cy, 0.2, 8.0 };
  cell_model::JointPositions q;
  for (std::size_t i = 0; i < cell_sim::robotAxisNames().size(); ++i)
    q[cell_sim::robotAxisNames()[i]] = sim.controller().state().path.axes[i];
  cv::Mat virt, labels, filtered(frame.image.size(), frame.image.type());
  std::vector<double> render_ms, filter_ms;
  RobotFilterStats stats;
  auto summary = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    double mean = 0;
    for (double x : v)
      mean += x;
    return std::make_pair(mean / v.size(), v[v.size() * 95 / 100]);
  };
  // The region render (what the pipeline runs) and the whole-image render (the reference it
  // equals, test_robot_filter), interleaved in rounds so that both meet the same machine.
  std::vector<double> whole_ms;
  const auto joint_1 = q["joint_1"];
  for (int round = 0; round < 3; ++round)
    for (const bool whole : { false, true })
    {
      model.setWholeImage(whole);
      q["joint_1"] = joint_1;
      for (int i = 0; i < frames / 3; ++i)
      {
        q["joint_1"] += 1e-4;  // a new pose each frame, as with live joint states
        const auto t0 = std::chrono::steady_clock::now();
        model.render(camera, sim.calibratedCameraPose("kinect_inner_left"), q, "spindle", virt, &labels);
        const auto t1 = std::chrono::steady_clock::now();
        (whole ? whole_ms : render_ms).push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        if (whole)
          continue;
        stats = filterRobot<std::uint16_t>(frame.image.ptr<std::uint16_t>(), frame.image.step, virt.ptr<float>(), virt.step,
                                           frame.image.cols, frame.image.rows, RobotFilterConfig(), filtered.ptr<std::uint16_t>(),
                                           filtered.step);
        const auto t2 = std::chrono::steady_clock::now();
        filter_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
      }
    }
  const auto r = summary(render_ms), w = summary(whole_ms), f = summary(filter_ms);
  std::printf("bench_robot_filter: 512x424, %d frames, robot covers %zu pixels (%.1f %%)\n", frames, stats.robot_pixels,
              100.0 * stats.robot_pixels / (512.0 * 424.0));
  std::printf("  render + readback (the robot's region): mean %.2f ms, p95 %.2f ms; the whole image: mean %.2f ms, p95 %.2f ms "
              "(%.2fx)\n", r.first, r.second, w.first, w.second, w.first / r.first);
  std::printf("  filter (eq. 5): mean %.2f ms, p95 %.2f ms; render and filter: mean %.2f ms\n", f.first, f.second,
              r.first + f.first);
  return 0;
}
