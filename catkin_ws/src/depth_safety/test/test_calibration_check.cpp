// The calibration check (issue 18 item 6) on the simulator's frames: a camera knocked by 2 cm or
// 1 degree is flagged with its pose error, an untouched one is not, also while the robot works and
// people walk through its view; the pose error found is the drift applied.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "cell_model/conversions.h"
#include "cell_sim/cell_simulator.h"
#include "depth_safety/calibration_check.h"
#include "sim_depth_pipeline.h"

using namespace depth_safety;

namespace
{

using depth_safety::testing::simAxes;

const std::string& package() { return depth_safety::testing::cellPackage(); }
const cell_model::CellModel& cell() { return depth_safety::testing::cellModel(); }

struct Drift
{
  const char* name;
  Eigen::Vector3d xyz, rpy;
};

struct Figures
{
  std::size_t checks = 0, decided = 0, failed = 0;
  double max_residual_mm = 0.0, max_translation_mm = 0.0, max_rotation_deg = 0.0;
  double min_translation_mm = std::numeric_limits<double>::infinity(), min_rotation_deg = std::numeric_limits<double>::infinity();
  Eigen::Vector3d last_t = Eigen::Vector3d::Zero(), last_r = Eigen::Vector3d::Zero();
};

cell_sim::Scenario scenarioFor(const std::string& file, const std::string& camera, const Drift* drift, double duration_s)
{
  cell_sim::Scenario scenario = cell_sim::loadScenario(package() + "/config/scenarios/" + file);
  scenario.duration_s = duration_s;
  scenario.sensors.cameras = { camera };
  scenario.faults.clear();
  if (drift)
  {
    cell_sim::FaultSpec f;
    f.type = cell_sim::FaultSpec::Type::CameraDrift;
    f.target = camera;
    f.at_s = 0.0;
    f.xyz = drift->xyz;
    f.rpy = drift->rpy;
    scenario.faults.push_back(f);
  }
  return scenario;
}

// Every n-th frame of one camera checked against the static cell rendered at its calibrated pose.
Figures run(const cell_sim::Scenario& scenario, const std::string& camera, int every = 5,
            const CalibrationConfig& config = CalibrationConfig())
{
  const auto sensors = cell_sim::loadSensorsConfig(package() + "/config/sensors.yaml");
  cell_sim::CellSimulator sim(cell(), sensors, scenario, depth_safety::testing::withoutSafetyManager());
  const cell_sim::CameraConfig* config_of = nullptr;
  for (const auto& c : sensors.cameras)
    if (c.name == camera)
      config_of = &c;
  EXPECT_NE(config_of, nullptr);
  depth_safety::testing::SimCameraPipeline pipeline(*config_of, sim.calibratedCameraPose(camera));
  Figures f;
  int frame_index = 0;
  cv::Mat exact, robot;
  cell_model::JointPositions q;  // robot and doors, as the joint states last said
  while (!sim.finished())
  {
    const auto out = sim.step();
    depth_safety::testing::updateJoints(q, out, sim);  // the robot exactly at the frame's instant
    for (const auto& frame : out.depth_frames)
    {
      if (frame.camera != camera || frame_index++ % every != 0 || q.size() <= simAxes(sim).size())
        continue;
      pipeline.model.renderBackground(pipeline.pinhole, pipeline.pose, q, scenario.robot.tool, exact);
      pipeline.model.render(pipeline.pinhole, pipeline.pose, q, scenario.robot.tool, robot);
      const CalibrationResult r = checkCalibration(frame.image.ptr<std::uint16_t>(), frame.image.step, exact.ptr<float>(),
                                                   robot.ptr<float>(), pipeline.intrinsics, config);
      ++f.checks;
      if (!r.decided)
        continue;
      ++f.decided;
      f.failed += r.ok ? 0 : 1;
      f.max_residual_mm = std::max(f.max_residual_mm, r.residual_mm);
      f.max_translation_mm = std::max(f.max_translation_mm, r.translation_mm);
      f.max_rotation_deg = std::max(f.max_rotation_deg, r.rotation_deg);
      f.min_translation_mm = std::min(f.min_translation_mm, r.translation_mm);
      f.min_rotation_deg = std::min(f.min_rotation_deg, r.rotation_deg);
      f.last_t = r.correction.translation();
      f.last_r = Eigen::AngleAxisd(r.correction.linear()).axis() * Eigen::AngleAxisd(r.correction.linear()).angle();
    }
  }
  return f;
}

void print(const std::string& what, const Figures& f)
{
  std::printf("[calibration] %-48s checks %zu decided %zu failed %zu | residual max %.1f mm | pose error %.1f-%.1f mm, "
              "%.3f-%.3f deg | last t [%.1f %.1f %.1f] mm\n",
              what.c_str(), f.checks, f.decided, f.failed, f.max_residual_mm, f.min_translation_mm, f.max_translation_mm,
              f.min_rotation_deg, f.max_rotation_deg, 1000 * f.last_t.x(), 1000 * f.last_t.y(), 1000 * f.last_t.z());
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;
const char* kCameras[] = { "kinect_inner_left", "kinect_inner_right" };

}  // namespace

TEST(CalibrationCheck, AnUntouchedCameraPassesWhileTheRobotWorksAndPeopleWalkThrough)
{
  for (const char* camera : kCameras)
    for (const char* file : { "default.yaml", "side_door_approach.yaml" })
    {
      const Figures f = run(scenarioFor(file, camera, nullptr, 6.0), camera);
      print(std::string(camera) + " untouched, " + file, f);
      EXPECT_GT(f.checks, 25u);
      EXPECT_EQ(f.decided, f.checks) << "the static scene is always visible enough to decide";
      EXPECT_EQ(f.failed, 0u);
      // Well inside the limits: the noise does not get near them.
      EXPECT_LT(f.max_translation_mm, CalibrationConfig().max_translation_mm / 2);
      EXPECT_LT(f.max_rotation_deg, CalibrationConfig().max_rotation_deg / 2);
    }
}

TEST(CalibrationCheck, ACameraMovedBy2cmOr1DegreeIsFlaggedWithThePoseErrorApplied)
{
  const Drift drifts[] = {
    { "2 cm along x", { 0.02, 0, 0 }, { 0, 0, 0 } },  { "2 cm along y", { 0, 0.02, 0 }, { 0, 0, 0 } },
    { "2 cm along z", { 0, 0, 0.02 }, { 0, 0, 0 } },  { "1 deg about x", { 0, 0, 0 }, { 1 * kDeg, 0, 0 } },
    { "1 deg about y", { 0, 0, 0 }, { 0, 1 * kDeg, 0 } }, { "1 deg about z", { 0, 0, 0 }, { 0, 0, 1 * kDeg } },
  };
  for (const char* camera : kCameras)
    for (const Drift& d : drifts)
    {
      const Figures f = run(scenarioFor("default.yaml", camera, &d, 1.5), camera);
      print(std::string(camera) + " moved " + d.name, f);
      EXPECT_GT(f.decided, 5u);
      EXPECT_EQ(f.failed, f.decided) << camera << " moved " << d.name << " must fail every check";
      // The correction maps the live points back onto the model: it is the drift itself.
      const Eigen::Isometry3d drift = cell_model::fromXyzRpy(d.xyz, d.rpy);
      if (d.rpy.norm() > 0)
      {
        EXPECT_NEAR(f.min_rotation_deg, 1.0, 0.15);
        EXPECT_NEAR(f.max_rotation_deg, 1.0, 0.15);
      }
      else
      {
        EXPECT_NEAR(f.min_translation_mm, 1000.0 * drift.translation().norm(), 5.0);
        EXPECT_NEAR(f.max_translation_mm, 1000.0 * drift.translation().norm(), 5.0);
        EXPECT_LT(f.max_rotation_deg, 0.2);
      }
    }
}

TEST(CalibrationMonitor, FaultsAfterConfirmChecksInARowAndClearsOnAPass)
{
  CalibrationConfig config;
  config.confirm_checks = 2;
  config.period_s = 0.5;
  CalibrationMonitor m(config);
  CalibrationResult pass, fail, undecided;
  pass.decided = fail.decided = true;
  fail.ok = false;
  fail.reason = "moved 48 mm (limit 10)";
  fail.translation_mm = 48.0;
  undecided.reason = "undecided: 12 static-scene points seen (300 needed)";
  EXPECT_TRUE(m.due(10.0));
  m.onResult(10.0, pass);
  EXPECT_FALSE(m.due(10.4));
  EXPECT_TRUE(m.due(10.5));
  EXPECT_TRUE(m.due(8.0)) << "a stamp a second back (a looping bag) restarts the cadence";
  m.onResult(10.5, fail);
  EXPECT_FALSE(m.faulted()) << "one failing check is not yet a fault";
  m.onResult(11.0, undecided);
  EXPECT_FALSE(m.faulted()) << "an undecided check changes nothing";
  m.onResult(11.5, fail);
  EXPECT_TRUE(m.faulted());
  EXPECT_NE(m.reason().find("moved 48 mm"), std::string::npos) << m.reason();
  m.onResult(12.0, undecided);
  EXPECT_TRUE(m.faulted()) << "an undecided check does not clear it either";
  m.onResult(12.5, pass);
  EXPECT_FALSE(m.faulted());
  EXPECT_EQ(m.reason(), "");
  EXPECT_EQ(m.checks(), 6u);
  config.enabled = false;
  EXPECT_FALSE(CalibrationMonitor(config).due(100.0));
  config.confirm_checks = 0;
  EXPECT_THROW(CalibrationMonitor{ config }, std::invalid_argument);
}

TEST(CalibrationCheck, NothingStaticInViewIsUndecidedNotAFault)
{
  PinholeIntrinsics k;
  k.width = 64;
  k.height = 48;
  k.fx = k.fy = 50.0;
  k.cx = 32.0;
  k.cy = 24.0;
  std::vector<float> model(64 * 48, 2.0f), live(64 * 48, 1.0f);  // a wall at 2 m, hidden by something at 1 m
  const CalibrationResult r = checkCalibration(live.data(), 64 * sizeof(float), model.data(), nullptr, k, CalibrationConfig());
  EXPECT_FALSE(r.decided);
  EXPECT_TRUE(r.ok);
  EXPECT_NE(r.reason.find("undecided"), std::string::npos) << r.reason;
  // The wall seen where it is: decided and passing, residual 0.
  CalibrationConfig config;
  config.pixel_step = 1;
  const CalibrationResult seen = checkCalibration(model.data(), 64 * sizeof(float), model.data(), nullptr, k, config);
  EXPECT_TRUE(seen.decided) << seen.reason;
  EXPECT_TRUE(seen.ok) << seen.reason;
  EXPECT_NEAR(seen.residual_mm, 0.0, 1e-3);
  // 3 cm further than the model: the residual says so (a wall alone cannot tell a move along it).
  std::vector<float> farther(64 * 48, 2.03f);
  const CalibrationResult off = checkCalibration(farther.data(), 64 * sizeof(float), model.data(), nullptr, k, config);
  EXPECT_TRUE(off.decided);
  EXPECT_NEAR(off.residual_mm, 30.0, 0.5);
  EXPECT_FALSE(off.ok) << describe(off);
}
