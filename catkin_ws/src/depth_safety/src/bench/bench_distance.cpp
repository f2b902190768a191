// Benchmark and accuracy report (not a test) for the distance in depth space (eqs. 6-9), on the
// simulator's frames through the same core the nodelets use: robot and background render, eq. 5
// filter, obstacles, then the fast and the reference distance.
//
// Usage: bench_distance [REFERENCE_FRAMES] [scenario.yaml ...]
//   Default scenarios: the paper's fig. 16 and fig. 18 (config/scenarios/). Both inner cameras.
// Prints (1) time per 512x424 camera frame, fast and reference, in the hard case (a person
// 0.05-1 m from the robot, rho = 0.5 m), with their agreement; (2) the distribution of the fused
// estimate minus the true minimum distance while a person is within 1 m of the robot.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "../../test/sim_depth_pipeline.h"

using namespace depth_safety;
using Clock = std::chrono::steady_clock;

namespace
{

double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double percentile(std::vector<double> v, double p)
{
  if (v.empty())
    return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

double mean(const std::vector<double>& v)
{
  double s = 0;
  for (double x : v)
    s += x;
  return v.empty() ? 0.0 : s / v.size();
}

struct CameraState
{
  std::unique_ptr<testing::SimCameraPipeline> pipeline;
  std::unique_ptr<FastDepthDistance> fast;
  std::vector<Eigen::Isometry3d> frame_poses;  // robot part poses at the frame
  bool has_frame = false;
};

struct Estimate
{
  double stamp_s, fused_m;
};

}  // namespace

int main(int argc, char** argv)
{
  const int reference_frames = argc > 1 ? std::atoi(argv[1]) : 30;
  std::vector<std::string> scenarios;
  for (int i = 2; i < argc; ++i)
    scenarios.push_back(argv[i]);
  if (scenarios.empty())
    scenarios = { testing::cellPackage() + "/config/scenarios/fig16_approach.yaml",
                  testing::cellPackage() + "/config/scenarios/fig18_slowdown_stop.yaml" };
  const auto sensors = cell_sim::loadSensorsConfig(testing::cellPackage() + "/config/sensors.yaml");
  const DistanceConfig config;  // rho = 0.5 m
  std::vector<double> person_total(10, 0.0), person_kept(10, 0.0);
  std::vector<double> moved_ms;  // the joint-state path: robot points moved, frame reused
  std::vector<double> fast_ms, index_ms, reference_ms, speedup, hard_fast_ms, background_left;
  std::size_t compared = 0, agreed = 0;
  std::vector<double> errors;  // fused estimate - truth, person within 1 m
  std::size_t over_2cm = 0;
  // First the empty cell (the same robot program, nobody in it): what the background leaves.
  scenarios.insert(scenarios.begin(), "empty:" + scenarios.front());
  for (auto path : scenarios)
  {
    const bool empty = path.rfind("empty:", 0) == 0;
    if (empty)
      path = path.substr(6);
    cell_sim::Scenario scenario = cell_sim::loadScenario(path);
    if (empty)
    {
      scenario.people.clear();
      scenario.name = "empty cell (" + scenario.name + " without people)";
    }
    scenario.sensors.cameras = { "kinect_inner_left", "kinect_inner_right" };
    // No safety manager here: keep the robot moving.
    cell_sim::CellSimulator sim(testing::cellModel(), sensors, scenario, testing::withoutSafetyManager());
    std::map<std::string, CameraState> cameras;
    for (const auto& c : sensors.cameras)
      if (c.name == "kinect_inner_left" || c.name == "kinect_inner_right")
      {
        auto& s = cameras[c.name];
        s.pipeline = std::make_unique<testing::SimCameraPipeline>(c, sim.calibratedCameraPose(c.name));
        s.fast = std::make_unique<FastDepthDistance>(s.pipeline->intrinsics, config);
      }
    std::vector<std::pair<double, double>> truth;  // stamp, true minimum distance
    std::vector<Estimate> estimates;
    std::vector<RobotPoint> moved;
    cell_model::JointPositions q;  // robot and doors
    while (!sim.finished())
    {
      const auto out = sim.step();
      testing::updateJoints(q, out, sim);
      if (out.distance_truth)
        truth.emplace_back(out.distance_truth->stamp_s, out.distance_truth->min_distance_m);
      for (const auto& frame : out.depth_frames)
      {
        CameraState& cam = cameras.at(frame.camera);
        cam.pipeline->process(frame, q, scenario.robot.tool);
        if (getenv("PERSON_PIXELS") && !frame.labels.empty())
        {
          const auto& k = cam.pipeline->intrinsics;
          for (int v = 0; v < frame.image.rows; ++v)
            for (int u = 0; u < frame.image.cols; ++u)
            {
              if (frame.labels.at<std::uint16_t>(v, u) < cell_sim::kLabelFirstPerson || frame.image.at<std::uint16_t>(v, u) == 0)
                continue;
              const float z = frame.ideal_m.at<float>(v, u);
              const Eigen::Vector3d pc = frame.true_pose * Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
              const int bucket = std::min(9, static_cast<int>(pc.z() / 0.2));
              person_total[bucket] += 1;
              person_kept[bucket] += cam.pipeline->obstacles.at(u, v) > 0.0f ? 1 : 0;
            }
        }
        cam.frame_poses = cam.pipeline->model.parts().poses(q, scenario.robot.tool);
        const auto t0 = Clock::now();
        cam.fast->setObstacles(cam.pipeline->obstacles);
        const auto t1 = Clock::now();
        const DistanceResult r = cam.fast->compute(cam.pipeline->robot);
        const auto t2 = Clock::now();
        cam.has_frame = true;
        fast_ms.push_back(ms(t0, t2));
        index_ms.push_back(ms(t0, t1));
        // The hard case: somebody 0.05-1 m from the robot.
        const double true_now = out.distance_truth ? out.distance_truth->min_distance_m
                                                   : (truth.empty() ? std::numeric_limits<double>::infinity() : truth.back().second);
        if (true_now >= 0.05 && true_now <= 1.0)
        {
          hard_fast_ms.push_back(ms(t0, t2));
          if (static_cast<int>(reference_ms.size()) < reference_frames && (hard_fast_ms.size() % 3 == 0))
          {
            const auto r0 = Clock::now();
            const DistanceResult ref = referenceDistance(cam.pipeline->intrinsics, config, cam.pipeline->obstacles, cam.pipeline->robot);
            const auto r1 = Clock::now();
            reference_ms.push_back(ms(r0, r1));
            speedup.push_back(ms(r0, r1) / ms(t0, t2));
            ++compared;
            agreed += (ref.found == r.found && (!ref.found || std::abs(ref.distance_m - r.distance_m) <= 1e-6)) ? 1 : 0;
          }
        }
        if (empty)
        {
          background_left.push_back(static_cast<double>(r.obstacle_pixels));
          continue;
        }
        // Fused at this instant: this camera's frame, and the other camera's latest frame with
        // its robot points moved to the pose of now (what the nodelets do at 200 Hz).
        double fused = r.found ? r.distance_m : std::numeric_limits<double>::infinity();
        for (auto& [name, other] : cameras)
        {
          if (name == frame.camera || !other.has_frame)
            continue;
          const auto m0 = Clock::now();
          const auto motion = cell_model::RobotParts::motionInCamera(other.frame_poses, cam.frame_poses, other.pipeline->pose);
          moveRobotPoints(other.pipeline->intrinsics, other.pipeline->robot, motion, moved);
          const DistanceResult o = other.fast->compute(moved);
          moved_ms.push_back(ms(m0, Clock::now()));
          if (o.found)
            fused = std::min(fused, o.distance_m);
        }
        estimates.push_back({ frame.stamp_s, fused });
      }
    }
    // Truth interpolated at each estimate's stamp.
    for (const auto& e : estimates)
    {
      auto it = std::lower_bound(truth.begin(), truth.end(), std::make_pair(e.stamp_s, -1.0));
      if (it == truth.begin() || it == truth.end())
        continue;
      const auto& a = *(it - 1);
      const auto& b = *it;
      if (!std::isfinite(a.second) || !std::isfinite(b.second))
        continue;
      const double w = (e.stamp_s - a.first) / (b.first - a.first);
      const double true_m = a.second + w * (b.second - a.second);
      if (true_m > 1.0)
        continue;
      // Nothing within rho says only "farther than rho".
      const double estimate = std::isfinite(e.fused_m) ? e.fused_m : std::max(config.rho_m, true_m);
      errors.push_back(estimate - true_m);
      over_2cm += estimate > true_m + 0.02 ? 1 : 0;
    }
    std::printf("scenario %s: %zu camera frames\n", scenario.name.c_str(), estimates.size());
  }
  std::printf("\n(1) time per 512x424 camera frame, rho %.2f m, one core\n", config.rho_m);
  std::printf("  fast, every frame:            mean %.3f ms, p95 %.3f ms, max %.3f ms over %zu frames (binning the obstacles: mean %.3f ms)\n",
              mean(fast_ms), percentile(fast_ms, 0.95), percentile(fast_ms, 1.0), fast_ms.size(), mean(index_ms));
  std::printf("  fast, person 0.05-1 m away:   mean %.3f ms, p95 %.3f ms, max %.3f ms over %zu frames\n", mean(hard_fast_ms),
              percentile(hard_fast_ms, 0.95), percentile(hard_fast_ms, 1.0), hard_fast_ms.size());
  std::printf("  re-projected for a new robot pose (the 200 Hz joint-state path): mean %.3f ms, p95 %.3f ms, max %.3f ms over %zu\n",
              mean(moved_ms), percentile(moved_ms, 0.95), percentile(moved_ms, 1.0), moved_ms.size());
  std::printf("  reference, same case:         mean %.1f ms over %zu frames; speed-up median %.0fx, min %.0fx\n",
              mean(reference_ms), reference_ms.size(), percentile(speedup, 0.5), percentile(speedup, 0.0));
  std::printf("  fast == reference (1e-6 m):   %zu of %zu frames\n", agreed, compared);
  std::printf("  empty cell: obstacle pixels left by the robot and background filter: mean %.1f, max %.0f per frame\n",
              mean(background_left), percentile(background_left, 1.0));
  if (getenv("PERSON_PIXELS"))
    for (int b = 0; b < 10; ++b)
      std::printf("  person pixels at %.1f-%.1f m height: %.0f, kept as obstacles %.2f %%\n", 0.2 * b, 0.2 * b + 0.2, person_total[b],
                  person_total[b] > 0 ? 100.0 * person_kept[b] / person_total[b] : 0.0);
  std::printf("\n(2) fused estimate - true minimum distance, person within 1 m: %zu frames\n", errors.size());
  std::printf("  median %+.4f m, p5 %+.4f m, p95 %+.4f m, max %+.4f m; over +2 cm: %zu (%.3f %%)\n", percentile(errors, 0.5),
              percentile(errors, 0.05), percentile(errors, 0.95), percentile(errors, 1.0), over_2cm,
              errors.empty() ? 0.0 : 100.0 * over_2cm / errors.size());
  return 0;
}
