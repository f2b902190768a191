// The depth pipeline's kernels side by side (Google Benchmark), on the same frames of the
// simulator: fig. 16's approach (a person walking up to the working robot) on the left inner
// camera, the frames where the person is 0.05-1 m from the robot (the hard case: obstacles within
// rho). Each kernel runs over every one of those frames in turn; the times are per frame, one core.
//
//   filter           eq. 5: the raw frame against the robot's (nearest) and the background's depth
//   obstacles        the filtered frame to obstacle pixels (speckles, invalid pixels near obstacles)
//   binning          FastDepthDistance::setObstacles: the obstacle tiles and blocks, once per frame
//   fast_distance    FastDepthDistance::compute on those bins (eqs. 6-9)
//   reference        referenceDistance: every robot point against every obstacle pixel of its window
//   reprojection     moveRobotPoints: the frame's robot points moved to the next joint state's pose
//   pcl_kdtree       the peer a ROS user would pick: a PCL KD-tree (FLANN) over the obstacle cloud,
//                    the nearest obstacle point of every robot point (Euclidean; no occlusion rule)
//                    built when PCL is (./cell bench installs libpcl-dev)
//
// Usage: bench_kernels [--benchmark_* flags]   (./cell bench runs it with the scanner kernels)
// After the table: the fast distance's ratio to the reference and to the KD-tree peer, and the
// check that the fast and the reference distance agree on every frame (a fast version equals the
// simple one; test_depth_distance checks it on 520 random frames).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#ifdef CELL_HAVE_PCL
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#endif

#include "../../test/sim_depth_pipeline.h"

using namespace depth_safety;

namespace
{

struct Frame
{
  cv::Mat raw, robot_nearest, background, filtered;
  ObstacleImage obstacles;
  std::vector<RobotPoint> robot;
  std::vector<Eigen::Isometry3f> motion;  // each part's motion to the pose 5 ms later (one joint state)
  double true_distance_m = 0.0;
};

struct Frames
{
  PinholeIntrinsics intrinsics;
  RobotFilterConfig filter;
  ObstacleConfig obstacle_config;
  DistanceConfig distance;
  std::vector<Frame> frames;
};

// The frames, made once: the simulator's core and the pipeline's stages as the nodelets run them.
const Frames& frames()
{
  static const Frames f = [] {
    Frames out;
    const auto sensors = cell_sim::loadSensorsConfig(testing::cellPackage() + "/config/sensors.yaml");
    cell_sim::Scenario scenario = cell_sim::loadScenario(testing::cellPackage() + "/config/scenarios/fig16_approach.yaml");
    scenario.sensors.cameras = { "kinect_inner_left" };
    cell_sim::CellSimulator sim(testing::cellModel(), sensors, scenario, testing::withoutSafetyManager());
    const cell_sim::CameraConfig* camera = nullptr;
    for (const auto& c : sensors.cameras)
      if (c.name == "kinect_inner_left")
        camera = &c;
    testing::SimCameraPipeline pipeline(*camera, sim.calibratedCameraPose(camera->name));
    out.intrinsics = pipeline.intrinsics;
    out.filter = pipeline.filter;
    out.obstacle_config = pipeline.obstacle_config;
    double true_now = std::numeric_limits<double>::infinity();
    std::vector<Eigen::Isometry3d> frame_poses;
    Frame* waiting = nullptr;  // a frame whose next joint state gives its motion
    cell_model::JointPositions q;  // robot and doors, as the joint states last said
    while (!sim.finished() && out.frames.size() < 60)
    {
      const auto step = sim.step();
      if (step.distance_truth)
        true_now = step.distance_truth->min_distance_m;
      testing::updateJoints(q, step, sim);
      if (waiting && !step.joint_states.empty())
      {
        const auto now_poses = pipeline.model.parts().poses(q, scenario.robot.tool);
        waiting->motion = cell_model::RobotParts::motionInCamera(frame_poses, now_poses, pipeline.pose);
        waiting = nullptr;
      }
      for (const auto& frame : step.depth_frames)
      {
        if (!(true_now >= 0.05 && true_now <= 1.0))
          continue;
        pipeline.process(frame, q, scenario.robot.tool);
        Frame kept;
        kept.raw = frame.image.clone();
        kept.robot_nearest = pipeline.robot_nearest.clone();
        kept.background = pipeline.background.clone();
        kept.filtered = pipeline.filtered.clone();
        kept.obstacles = pipeline.obstacles;
        kept.robot = pipeline.robot;
        kept.true_distance_m = true_now;
        out.frames.push_back(std::move(kept));
        frame_poses = pipeline.model.parts().poses(q, scenario.robot.tool);
        waiting = &out.frames.back();
      }
    }
    if (waiting)
      out.frames.pop_back();  // no joint state after it
    double robot_points = 0.0, obstacle_pixels = 0.0;
    for (const auto& fr : out.frames)
    {
      robot_points += static_cast<double>(fr.robot.size()) / static_cast<double>(out.frames.size());
      obstacle_pixels += static_cast<double>(std::count_if(fr.obstacles.depth_m.begin(), fr.obstacles.depth_m.end(),
                                                           [](float z) { return z > 0.0f; })) /
                         static_cast<double>(out.frames.size());
    }
    std::fprintf(stderr,
                 "bench_kernels: %zu frames of fig16_approach (kinect_inner_left, 512x424), a person 0.05-1 m from the robot: "
                 "%.0f robot points and %.0f obstacle pixels per frame on average\n",
                 out.frames.size(), robot_points, obstacle_pixels);
    return out;
  }();
  return f;
}

// Runs `body` on the frames in turn, one per iteration.
template <class F>
void overFrames(benchmark::State& state, F&& body)
{
  const Frames& f = frames();
  std::size_t i = 0;
  for (auto _ : state)
    body(f.frames[i++ % f.frames.size()]);
  state.SetItemsProcessed(static_cast<int64_t>(i));
  state.counters["frames"] = static_cast<double>(f.frames.size());
}

void BM_Filter(benchmark::State& state)
{
  const Frames& f = frames();
  cv::Mat out(f.frames.front().raw.size(), CV_16UC1);
  overFrames(state, [&](const Frame& fr) {
    auto stats = filterRobot<std::uint16_t>(fr.raw.ptr<std::uint16_t>(), fr.raw.step, fr.robot_nearest.ptr<float>(), fr.robot_nearest.step,
                                            fr.raw.cols, fr.raw.rows, f.filter, out.ptr<std::uint16_t>(), out.step,
                                            fr.background.ptr<float>(), fr.background.step);
    benchmark::DoNotOptimize(stats);
  });
}

void BM_Obstacles(benchmark::State& state)
{
  const Frames& f = frames();
  overFrames(state, [&](const Frame& fr) {
    ObstacleImage o = obstaclesFromFiltered<std::uint16_t>(fr.filtered.ptr<std::uint16_t>(), fr.filtered.step, fr.filtered.cols,
                                                           fr.filtered.rows, f.obstacle_config);
    benchmark::DoNotOptimize(o.depth_m.data());
  });
}

void BM_Binning(benchmark::State& state)
{
  const Frames& f = frames();
  FastDepthDistance fast(f.intrinsics, f.distance);
  overFrames(state, [&](const Frame& fr) { fast.setObstacles(fr.obstacles); });
}

void BM_FastDistance(benchmark::State& state)
{
  const Frames& f = frames();
  // The bins of every frame made beforehand: this is compute() alone.
  std::map<const Frame*, std::unique_ptr<FastDepthDistance>> fast;
  for (const auto& fr : f.frames)
  {
    fast[&fr] = std::make_unique<FastDepthDistance>(f.intrinsics, f.distance);
    fast[&fr]->setObstacles(fr.obstacles);
  }
  overFrames(state, [&](const Frame& fr) {
    DistanceResult r = fast.at(&fr)->compute(fr.robot);
    benchmark::DoNotOptimize(r.distance_m);
  });
}

void BM_FastDistanceWithBinning(benchmark::State& state)
{
  const Frames& f = frames();
  FastDepthDistance fast(f.intrinsics, f.distance);
  overFrames(state, [&](const Frame& fr) {
    fast.setObstacles(fr.obstacles);
    DistanceResult r = fast.compute(fr.robot);
    benchmark::DoNotOptimize(r.distance_m);
  });
}

void BM_Reference(benchmark::State& state)
{
  const Frames& f = frames();
  overFrames(state, [&](const Frame& fr) {
    DistanceResult r = referenceDistance(f.intrinsics, f.distance, fr.obstacles, fr.robot);
    benchmark::DoNotOptimize(r.distance_m);
  });
}

void BM_Reprojection(benchmark::State& state)
{
  const Frames& f = frames();
  std::vector<RobotPoint> moved;
  overFrames(state, [&](const Frame& fr) {
    moveRobotPoints(f.intrinsics, fr.robot, fr.motion, moved);
    benchmark::DoNotOptimize(moved.data());
  });
}

#ifdef CELL_HAVE_PCL
Eigen::Vector3f backProject(const PinholeIntrinsics& k, float u, float v, float z)
{
  return { static_cast<float>((u - k.cx) * z / k.fx), static_cast<float>((v - k.cy) * z / k.fy), z };
}

// What a ROS user would write: the obstacle pixels as a point cloud, a KD-tree over it, the
// nearest obstacle of every robot point; the minimum is the distance (no occlusion rule, no rho).
double kdTreeDistance(const PinholeIntrinsics& k, const Frame& fr)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(fr.obstacles.depth_m.size() / 8);
  for (int v = 0; v < fr.obstacles.height; ++v)
    for (int u = 0; u < fr.obstacles.width; ++u)
    {
      const float z = fr.obstacles.at(u, v);
      if (z > 0.0f)
      {
        const Eigen::Vector3f p = backProject(k, static_cast<float>(u), static_cast<float>(v), z);
        cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
      }
    }
  if (cloud->empty())
    return std::numeric_limits<double>::infinity();
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> index(1);
  std::vector<float> d2(1);
  float best = std::numeric_limits<float>::infinity();
  for (const auto& r : fr.robot)
  {
    const Eigen::Vector3f p = backProject(k, r.u, r.v, r.depth);
    if (tree.nearestKSearch(pcl::PointXYZ(p.x(), p.y(), p.z()), 1, index, d2) > 0)
      best = std::min(best, d2[0]);
  }
  return std::sqrt(static_cast<double>(best));
}

void BM_PclKdTree(benchmark::State& state)
{
  const Frames& f = frames();
  overFrames(state, [&](const Frame& fr) {
    double d = kdTreeDistance(f.intrinsics, fr);
    benchmark::DoNotOptimize(d);
  });
}
#endif

// Collects each benchmark's time per iteration for the ratios printed after the table.
class RatioReporter : public benchmark::ConsoleReporter
{
public:
  void ReportRuns(const std::vector<Run>& runs) override
  {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs)
      if (r.iterations > 0)
        ms_[r.benchmark_name()] = r.GetAdjustedRealTime() * 1e3 / benchmark::GetTimeUnitMultiplier(r.time_unit);
  }
  double ms(const std::string& name) const
  {
    auto it = ms_.find(name);
    return it == ms_.end() ? std::nan("") : it->second;
  }

private:
  std::map<std::string, double> ms_;
};

}  // namespace

BENCHMARK(BM_Filter)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Obstacles)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Binning)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastDistance)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FastDistanceWithBinning)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reference)->Unit(benchmark::kMillisecond)->Iterations(30);
BENCHMARK(BM_Reprojection)->Unit(benchmark::kMillisecond);
#ifdef CELL_HAVE_PCL
BENCHMARK(BM_PclKdTree)->Unit(benchmark::kMillisecond);
#endif

int main(int argc, char** argv)
{
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  const Frames& f = frames();
  if (f.frames.empty())
  {
    std::fprintf(stderr, "bench_kernels: no frame with a person near the robot\n");
    return 1;
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  // The fast distance equals the reference on these frames (the test_depth_distance property).
  std::size_t agree = 0;
  for (const auto& fr : f.frames)
  {
    FastDepthDistance fast(f.intrinsics, f.distance);
    fast.setObstacles(fr.obstacles);
    const DistanceResult a = fast.compute(fr.robot), b = referenceDistance(f.intrinsics, f.distance, fr.obstacles, fr.robot);
    agree += (a.found == b.found && (!a.found || std::abs(a.distance_m - b.distance_m) < 1e-6)) ? 1 : 0;
  }
  const double fast_ms = reporter.ms("BM_FastDistanceWithBinning");
  std::printf("\nper frame, one core: fast distance (binning + compute) %.3f ms; reference %.1f ms: %.0fx; fast = reference on %zu of %zu frames\n",
              fast_ms, reporter.ms("BM_Reference/iterations:30"), reporter.ms("BM_Reference/iterations:30") / fast_ms, agree,
              f.frames.size());
#ifdef CELL_HAVE_PCL
  std::printf("PCL KD-tree peer (cloud, tree, nearest of every robot point) %.3f ms: the fast distance is %.1fx faster\n",
              reporter.ms("BM_PclKdTree"), reporter.ms("BM_PclKdTree") / fast_ms);
#else
  std::printf("PCL KD-tree peer: not built (PCL not found; ./cell bench installs libpcl-dev)\n");
#endif
  return agree == f.frames.size() ? 0 : 1;
}
