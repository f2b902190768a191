// The controller emulation: table 1-2 delays, latching, resume, path invariance, programs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <algorithm>

#include "cell_model/resource_path.h"
#include "cell_sim/robot_controller.h"

using namespace cell_sim;

namespace
{

const cell_model::CellModel& cell()
{
  static const cell_model::CellModel model =
      cell_model::CellModel::fromFile(cell_model::resolveResourceUri("package://cell_description/urdf/cell.urdf"));
  return model;
}

ProgramWaypoint joints(std::vector<double> axes, double speed_mm_s = 100.0)
{
  ProgramWaypoint w;
  w.axes = std::move(axes);
  w.tcp_speed_mm_s = speed_mm_s;
  return w;
}

// A long, slow sweep of joint_1: the TCP moves ~1.4 m on an arc, plenty for every test.
std::shared_ptr<RobotProgram> sweep(double speed_mm_s, bool loop = true)
{
  return std::make_shared<RobotProgram>(
      cell(), "tool_mount", Eigen::Isometry3d::Identity(),
      std::vector<ProgramWaypoint>{ joints({ 0, -0.8, 0.3, -0.2, 0, 1.0, 0 }), joints({ 0, 0.8, 0.3, -0.2, 0, 1.0, 0 }, speed_mm_s) },
      loop);
}

const double kDt = 0.001;

// Steps until `done(state)` or `limit_s` more seconds; returns the time it became true (or NaN).
template <typename Predicate>
double runUntil(RobotController& c, Predicate done, double limit_s)
{
  const double end = c.state().time_s + limit_s;
  for (double t = c.state().time_s + kDt; t <= end + 1e-12; t += kDt)
    if (done(c.step(t)))
      return t;
  return std::nan("");
}

SpeedRequest run(double scaling = 1.0, double limit = 0.0) { return { SpeedRequest::Mode::Run, scaling, limit }; }
SpeedRequest stz() { return { SpeedRequest::Mode::ProtectiveStop, 1.0, 0.0 }; }
SpeedRequest sst() { return { SpeedRequest::Mode::EmergencyStop, 1.0, 0.0 }; }

double settle(RobotController& c, double seconds)
{
  runUntil(c, [](const ControllerState&) { return false; }, seconds);
  return c.state().tcp_speed_mm_s;
}

}  // namespace

TEST(RobotController, ReproducesTable1SlowDownFrom100To20)
{
  RobotController c(sweep(100.0), ControllerTiming());
  EXPECT_NEAR(settle(c, 1.0), 100.0, 1e-6);
  const double t0 = c.state().time_s;
  c.command(run(0.2), t0);
  const double t = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s <= 20.0 + 1e-9; }, 2.0);
  EXPECT_NEAR(t - t0, 0.553, 0.05 * 0.553);
  EXPECT_NEAR(settle(c, 0.5), 20.0, 1e-6);
}

TEST(RobotController, ReproducesTable1SlowDownFrom50To20)
{
  RobotController c(sweep(50.0), ControllerTiming());
  EXPECT_NEAR(settle(c, 1.0), 50.0, 1e-6);
  const double t0 = c.state().time_s;
  c.command(run(1.0, 20.0), t0);  // the constant v_slow of the experiments, as a speed limit
  const double t = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s <= 20.0 + 1e-9; }, 2.0);
  EXPECT_NEAR(t - t0, 0.537, 0.05 * 0.537);
}

TEST(RobotController, ReproducesTable1ProtectiveStopFrom20)
{
  RobotController c(sweep(50.0), ControllerTiming());
  c.command(run(1.0, 20.0), 0.0);
  EXPECT_NEAR(settle(c, 2.0), 20.0, 1e-6);
  const double t0 = c.state().time_s;
  c.command(stz(), t0);
  const double t = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s <= 0.0; }, 2.0);
  EXPECT_NEAR(t - t0, 0.339, 0.05 * 0.339);
  EXPECT_EQ(c.state().mode, ControllerState::Mode::ProtectiveStop);
  EXPECT_TRUE(c.state().motors_on) << "Safe Tool Zone keeps the power on";
  EXPECT_FALSE(c.state().brakes_engaged);
}

TEST(RobotController, ReproducesTable2EmergencyStopFrom100)
{
  RobotController c(sweep(100.0), ControllerTiming());
  EXPECT_NEAR(settle(c, 1.0), 100.0, 1e-6);
  const double t0 = c.state().time_s;
  c.command(sst(), t0);
  const double t = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s <= 0.0; }, 1.0);
  EXPECT_NEAR(t - t0, 0.081, 0.05 * 0.081);
  EXPECT_EQ(c.state().mode, ControllerState::Mode::EmergencyStop);
  EXPECT_FALSE(c.state().motors_on);
  EXPECT_TRUE(c.state().brakes_engaged);
}

TEST(RobotController, EmergencyStopLatchesUntilResetAndResetAloneDoesNotMove)
{
  RobotController c(sweep(100.0), ControllerTiming());
  settle(c, 1.0);
  c.command(sst(), c.state().time_s);
  settle(c, 0.01);
  EXPECT_FALSE(c.reset(c.state().time_s)) << "no reset while still moving";
  settle(c, 0.5);
  c.command(run(), c.state().time_s);  // ignored while latched
  EXPECT_EQ(settle(c, 2.0), 0.0);
  const double frozen = c.state().path.distance_m;
  EXPECT_TRUE(c.reset(c.state().time_s));
  EXPECT_TRUE(c.state().motors_on);
  EXPECT_FALSE(c.state().brakes_engaged);
  EXPECT_EQ(settle(c, 2.0), 0.0) << "a reset restores permission, not motion";
  EXPECT_DOUBLE_EQ(c.state().path.distance_m, frozen);
  c.command(run(), c.state().time_s);
  EXPECT_NEAR(settle(c, 1.0), 100.0, 1e-6);
  EXPECT_EQ(c.state().mode, ControllerState::Mode::Running);
}

TEST(RobotController, ProtectiveStopResumesWhenReleased)
{
  ControllerTiming timing;
  RobotController c(sweep(100.0), timing);
  settle(c, 1.0);
  c.command(stz(), c.state().time_s);
  EXPECT_EQ(settle(c, 1.0), 0.0);
  const double t0 = c.state().time_s;
  c.command(run(), t0);
  const double t = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s > 0.0; }, 2.0);
  EXPECT_NEAR(t - t0, timing.resume_delay_s, 2 * kDt);
  EXPECT_NEAR(settle(c, 1.0), 100.0, 1e-6);
}

TEST(RobotController, AStopOvertakesASlowerSpeedChangeStillInItsDelay)
{
  const ControllerTiming timing;
  RobotController c(sweep(100.0), timing);
  settle(c, 1.0);
  const double t0 = c.state().time_s;
  c.command(run(0.5), t0);  // would start ramping down at t0 + speed_change_delay_s
  settle(c, 0.05);
  const double t_stop = c.state().time_s;
  ASSERT_LT(t_stop + timing.protective_stop_delay_s, t0 + timing.speed_change_delay_s) << "the stop comes first";
  c.command(stz(), t_stop);
  // Braking from full speed starts after the stop's own delay; the speed change never acts.
  const double t_brake = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s < 100.0 - 1e-9; }, 2.0);
  EXPECT_NEAR(t_brake - t_stop, timing.protective_stop_delay_s, 2 * kDt);
  const double t = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s <= 0.0; }, 2.0);
  EXPECT_NEAR(t - t_stop, timing.protective_stop_delay_s + 100.0 / timing.deceleration_mm_s2, 2 * kDt);
  EXPECT_EQ(c.state().mode, ControllerState::Mode::ProtectiveStop);
  EXPECT_EQ(settle(c, 1.0), 0.0) << "the earlier speed change must not release the stop";
  EXPECT_EQ(c.effectiveRequest().mode, SpeedRequest::Mode::ProtectiveStop);
}

TEST(RobotController, ARunShortlyAfterAProtectiveStopDoesNotCancelIt)
{
  const ControllerTiming timing;
  RobotController c(sweep(100.0), timing);
  EXPECT_NEAR(settle(c, 1.0), 100.0, 1e-6);
  const double t0 = c.state().time_s;
  c.command(stz(), t0);
  settle(c, 0.03);
  const double t_run = c.state().time_s;
  // The case that matters: the Run's own delay would end before the stop's.
  ASSERT_LT(t_run + timing.resume_delay_s, t0 + timing.protective_stop_delay_s);
  c.command(run(), t_run);
  // The stop happens as if the Run had not come: braking after its delay, down to standstill.
  const double t_still = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s <= 0.0; }, 2.0);
  ASSERT_FALSE(std::isnan(t_still)) << "the robot never stopped";
  EXPECT_NEAR(t_still - t0, timing.protective_stop_delay_s + 100.0 / timing.deceleration_mm_s2, 2 * kDt);
  EXPECT_EQ(c.state().mode, ControllerState::Mode::ProtectiveStop);
  EXPECT_TRUE(c.state().motors_on);
  // The Run then releases it, its resume delay counted from when the stop took effect.
  const double t_move = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s > 0.0; }, 2.0);
  EXPECT_NEAR(t_move - t0, timing.protective_stop_delay_s + timing.resume_delay_s, 2 * kDt);
  EXPECT_NEAR(settle(c, 1.0), 100.0, 1e-6);
  EXPECT_EQ(c.state().mode, ControllerState::Mode::Running);
}

TEST(RobotController, AFasterRunShortlyAfterASpeedReductionDoesNotCancelIt)
{
  // Both kinds of reduction: a lower scaling and a lower speed limit, to 20 mm/s.
  for (const SpeedRequest& reduced : { run(0.2), run(1.0, 20.0) })
  {
    SCOPED_TRACE(reduced.speed_limit_mm_s > 0.0 ? "speed limit" : "scaling");
    const ControllerTiming timing;
    RobotController c(sweep(100.0), timing);
    EXPECT_NEAR(settle(c, 1.0), 100.0, 1e-6);
    const double t0 = c.state().time_s;
    c.command(reduced, t0);
    settle(c, 0.1);
    const double t_run = c.state().time_s;
    ASSERT_LT(t_run + timing.resume_delay_s, t0 + timing.speed_change_delay_s);
    c.command(run(), t_run);
    const double t_slow = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s <= 20.0 + 1e-9; }, 2.0);
    ASSERT_FALSE(std::isnan(t_slow)) << "the robot never slowed down";
    EXPECT_NEAR(t_slow - t0, timing.speed_change_delay_s + 80.0 / timing.deceleration_mm_s2, 2 * kDt);
    EXPECT_NEAR(c.state().tcp_speed_mm_s, 20.0, 1e-6) << "slows to the reduced speed, not below";
    const double t_faster = runUntil(c, [](const ControllerState& s) { return s.tcp_speed_mm_s > 20.0 + 1e-9; }, 2.0);
    EXPECT_NEAR(t_faster - t0, timing.speed_change_delay_s + timing.resume_delay_s, 2 * kDt);
    EXPECT_NEAR(settle(c, 1.0), 100.0, 1e-6);
  }
}

TEST(RobotController, KeepsTheGeometricPathUnderAnySpeedProfile)
{
  // Same program, two very different speed histories: the TCP visits the same points.
  auto program = sweep(100.0);
  RobotController a(program, ControllerTiming()), b(program, ControllerTiming());
  std::vector<Eigen::Vector3d> path_a;
  for (double t = kDt; t < 8.0; t += kDt)
    path_a.push_back(a.step(t).path.tcp);
  b.command(run(0.3), 0.5);
  b.command(stz(), 2.0);
  b.command(run(1.0, 20.0), 3.0);
  b.command(run(0.8), 5.0);
  double worst = 0.0;
  for (double t = kDt; t < 8.0; t += kDt)
  {
    const Eigen::Vector3d p = b.step(t).path.tcp;
    double nearest = 1e9;
    for (std::size_t i = 0; i + 1 < path_a.size(); ++i)
    {
      const Eigen::Vector3d d = path_a[i + 1] - path_a[i];
      const double len2 = d.squaredNorm();
      const double u = len2 > 0 ? std::clamp((p - path_a[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
      nearest = std::min(nearest, (path_a[i] + u * d - p).norm());
    }
    worst = std::max(worst, nearest);
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(RobotController, ReportedSpeedIsTheTcpSpeed)
{
  RobotController c(sweep(100.0), ControllerTiming());
  settle(c, 1.0);
  const Eigen::Vector3d p0 = c.state().path.tcp;
  settle(c, 0.5);
  const double measured = (c.state().path.tcp - p0).norm() / 0.5 * 1000.0;  // chord of a large arc
  EXPECT_NEAR(measured, 100.0, 2.0);
}

TEST(RobotProgram, CartesianWaypointsAndStraightLines)
{
  // Two TCP poses 0.4 m apart in front of the robot, tool pointing down.
  const auto start = joints({ 0.0, 0.0, 0.4, -0.3, 0.0, 1.3, 0.0 });
  RobotProgram probe(cell(), "tool_mount", Eigen::Isometry3d::Identity(), { start, joints({ 0.0, 0.1, 0.4, -0.3, 0.0, 1.3, 0.0 }) }, false);
  ProgramWaypoint goal;
  goal.motion = ProgramWaypoint::Motion::Linear;
  goal.track_m = 0.2;
  goal.tcp_speed_mm_s = 50.0;
  const Eigen::Vector3d p_start = probe.tcpPosition(start.axes);
  goal.tcp_in_cell.translation() = p_start + Eigen::Vector3d(0.2, 0.3, -0.1);
  const auto poses = cell().linkPoses({ { "track_joint", 0.0 }, { "joint_1", 0.0 }, { "joint_2", 0.4 }, { "joint_3", -0.3 },
                                        { "joint_4", 0.0 }, { "joint_5", 1.3 }, { "joint_6", 0.0 } }, true);
  goal.tcp_in_cell.linear() = poses.at("tool_mount").linear();
  RobotProgram program(cell(), "tool_mount", Eigen::Isometry3d::Identity(), { start, goal }, false);
  const PathPoint end = program.at(0, 1.0);
  EXPECT_LT((end.tcp - goal.tcp_in_cell.translation()).norm(), 1e-4);
  EXPECT_NEAR(end.axes[0], 0.2, 1e-9);
  EXPECT_NEAR(program.segmentLength(0), (goal.tcp_in_cell.translation() - p_start).norm(), 1e-3);
  for (double f = 0.0; f <= 1.0; f += 0.01)
  {
    const Eigen::Vector3d p = program.at(0, f).tcp;
    const Eigen::Vector3d line = goal.tcp_in_cell.translation() - p_start;
    const double u = (p - p_start).dot(line) / line.squaredNorm();
    EXPECT_LT((p_start + u * line - p).norm(), 1e-3) << "fraction " << f;
  }
}

namespace
{

// An L of two straight TCP lines, 0.15 m along x then 0.15 m along y, tool pointing down, with
// `zone` at the corner; run at 100 mm/s. Returns the closest the TCP came to the corner and the
// lowest TCP speed within 2 cm of it.
struct CornerRun
{
  double closest_m = std::numeric_limits<double>::infinity();
  double slowest_mm_s = std::numeric_limits<double>::infinity();
  double max_turn_deg_per_mm = 0.0;  // direction change of the path per mm travelled
  double max_deceleration_mm_s2 = 0.0;
  std::size_t segments = 0;
  bool blend = false;
};

CornerRun runCorner(std::optional<double> zone)
{
  const auto start = joints({ 0.0, 0.0, 0.4, -0.3, 0.0, 1.3, 0.0 });
  RobotProgram probe(cell(), "tool_mount", Eigen::Isometry3d::Identity(), { start, joints({ 0.0, 0.1, 0.4, -0.3, 0.0, 1.3, 0.0 }) }, false);
  const Eigen::Vector3d p0 = probe.tcpPosition(start.axes);
  const auto poses = cell().linkPoses({ { "track_joint", 0.0 }, { "joint_1", 0.0 }, { "joint_2", 0.4 }, { "joint_3", -0.3 },
                                        { "joint_4", 0.0 }, { "joint_5", 1.3 }, { "joint_6", 0.0 } }, true);
  auto line = [&](const Eigen::Vector3d& to, std::optional<double> z) {
    ProgramWaypoint w;
    w.motion = ProgramWaypoint::Motion::Linear;
    w.tcp_speed_mm_s = 100.0;
    w.tcp_in_cell.linear() = poses.at("tool_mount").linear();
    w.tcp_in_cell.translation() = to;
    w.zone_m = z;
    return w;
  };
  const Eigen::Vector3d corner = p0 + Eigen::Vector3d(0.15, 0.0, 0.0);
  const Eigen::Vector3d end = corner + Eigen::Vector3d(0.0, 0.15, 0.0);
  auto program = std::make_shared<RobotProgram>(cell(), "tool_mount", Eigen::Isometry3d::Identity(),
                                                std::vector<ProgramWaypoint>{ start, line(corner, zone), line(end, zone ? std::optional<double>(0.0) : std::nullopt) },
                                                false);
  CornerRun r;
  r.segments = program->segmentCount();
  for (std::size_t i = 0; i < r.segments; ++i)
    r.blend = r.blend || program->isBlend(i);
  RobotController c(program, ControllerTiming());
  Eigen::Vector3d last = c.state().path.tcp, last_dir = Eigen::Vector3d::Zero();
  double since_dir_m = 0.0, last_speed = 0.0;
  runUntil(c, [&](const ControllerState& s) {
    const Eigen::Vector3d p = s.path.tcp;
    if (s.mode != ControllerState::Mode::ProgramEnd)
      r.max_deceleration_mm_s2 = std::max(r.max_deceleration_mm_s2, (last_speed - s.tcp_speed_mm_s) / kDt);
    last_speed = s.tcp_speed_mm_s;
    r.closest_m = std::min(r.closest_m, (p - corner).norm());
    if ((p - corner).norm() < 0.02)
      r.slowest_mm_s = std::min(r.slowest_mm_s, s.tcp_speed_mm_s);
    since_dir_m += (p - last).norm();
    if (since_dir_m >= 0.001)  // the direction over each millimetre
    {
      const Eigen::Vector3d dir = (p - last).normalized();
      if (last_dir.squaredNorm() > 0.0)
        r.max_turn_deg_per_mm = std::max(r.max_turn_deg_per_mm, std::acos(std::clamp(dir.dot(last_dir), -1.0, 1.0)) * 180.0 / M_PI /
                                                                    (since_dir_m * 1000.0));
      last_dir = dir;
      last = p;
      since_dir_m = 0.0;
    }
    return s.mode == ControllerState::Mode::ProgramEnd;
  }, 30.0);
  return r;
}

}  // namespace

TEST(RobotProgram, ZonesBlendCornersFinePointsStopAndUnsetRunsThrough)
{
  // z20: the corner is cut by a quadratic blend from 20 mm before to 20 mm after it; at a right
  // angle its middle passes r * sqrt(2) / 4 = 7.07 mm from the corner, at speed, turning smoothly.
  const CornerRun blended = runCorner(0.020);
  EXPECT_TRUE(blended.blend);
  EXPECT_EQ(blended.segments, 3u) << "start -> corner - r, the blend, corner + r -> end";
  EXPECT_NEAR(blended.closest_m, 0.020 * std::sqrt(2.0) / 4.0, 0.0005);
  EXPECT_GT(blended.slowest_mm_s, 90.0) << "a blended corner keeps the speed";
  EXPECT_LT(blended.max_turn_deg_per_mm, 6.0) << "no kink: at most the blend apex curvature sqrt(2) / r (4.05 deg/mm)";
  // fine: through the corner, at rest on it.
  const CornerRun fine = runCorner(0.0);
  EXPECT_FALSE(fine.blend);
  EXPECT_LT(fine.closest_m, 1e-4);
  EXPECT_LT(fine.slowest_mm_s, 1.5) << "a fine point is a stop";
  EXPECT_LE(fine.max_deceleration_mm_s2, ControllerTiming().deceleration_mm_s2 * 1.01 + 1.0 / kDt)
      << "braking for it at the controller's deceleration (one creep step of 1 mm/s at most more), never at once";
  // No zone (a scenario's waypoint): through the corner at speed, a kink.
  const CornerRun through = runCorner(std::nullopt);
  EXPECT_LT(through.closest_m, 1e-3);
  EXPECT_GT(through.slowest_mm_s, 90.0);
  EXPECT_GT(through.max_turn_deg_per_mm, 30.0) << "a kink: 90 degrees within two millimetres";
}

TEST(RobotProgram, CapsSpeedsToAxisLimitsAndRejectsBadWaypoints)
{
  // A pure joint_6 rotation: the TCP hardly moves, so the nominal length is used and joint_6's
  // 6.283 rad/s limit caps the speed.
  RobotProgram spin(cell(), "tool_mount", Eigen::Isometry3d::Identity(),
                    { joints({ 0, 0, 0, 0, 0, 0, 0 }), joints({ 0, 0, 0, 0, 0, 0, 3.0 }, 5000.0) }, false);
  EXPECT_DOUBLE_EQ(spin.segmentLength(0), RobotProgram::kMinSegmentLength);
  const double seconds = spin.segmentLength(0) / (spin.segmentSpeed(0) / 1000.0);
  EXPECT_GE(seconds, 3.0 / 6.283 - 1e-6);
  EXPECT_THROW(RobotProgram(cell(), "tool_mount", Eigen::Isometry3d::Identity(),
                            { joints({ 0, 0, 0, 0, 0, 0, 0 }), joints({ 0, 0, 3.0, 0, 0, 0, 0 }) }, false),
               ProgramError);  // joint_2 beyond 150 deg
  EXPECT_THROW(RobotProgram(cell(), "tool_mount", Eigen::Isometry3d::Identity(),
                            { joints({ 0, 0, 0, 0, 0, 0, 0 }), joints({ 0, 0, 0, 0, 0, 0 }) }, false),
               ProgramError);  // 6 values
  EXPECT_THROW(RobotProgram(cell(), "tool_mount", Eigen::Isometry3d::Identity(),
                            { joints({ 0, 0, 0, 0, 0, 0, 0 }), joints({ 0, 0.1, 0, 0, 0, 0, 0 }, 0.0) }, false),
               ProgramError);  // speed 0
  try
  {
    RobotProgram(cell(), "tool_mount", Eigen::Isometry3d::Identity(),
                 { joints({ 0, 0, 0, 0, 0, 0, 0 }), joints({ 5.0, 0, 0, 0, 0, 0, 0 }) }, false);
    FAIL();
  }
  catch (const ProgramError& e)
  {
    EXPECT_NE(std::string(e.what()).find("waypoint 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("track_joint"), std::string::npos) << e.what();
  }
}

TEST(RobotController, NonLoopingProgramEnds)
{
  RobotController c(sweep(200.0, false), ControllerTiming());
  const double t = runUntil(c, [](const ControllerState& s) { return s.mode == ControllerState::Mode::ProgramEnd; }, 30.0);
  EXPECT_FALSE(std::isnan(t));
  EXPECT_EQ(c.state().tcp_speed_mm_s, 0.0);
  EXPECT_NEAR(c.state().path.axes[1], 0.8, 1e-9) << "stops on the last waypoint";
}

TEST(RobotController, RejectsBadRequestsAndTiming)
{
  RobotController c(sweep(100.0), ControllerTiming());
  EXPECT_THROW(c.command(run(1.5), 0.0), std::invalid_argument);
  EXPECT_THROW(c.command(run(NAN), 0.0), std::invalid_argument);
  EXPECT_THROW(c.command(run(1.0, -5.0), 0.0), std::invalid_argument);
  ControllerTiming bad;
  bad.deceleration_mm_s2 = 0.0;
  EXPECT_THROW(RobotController(sweep(100.0), bad), std::invalid_argument);
}

TEST(SpeedRequest, InvalidReasonNamesEveryMalformedRequest)
{
  const double inf = std::numeric_limits<double>::infinity();
  SpeedRequest unknown_mode = run();
  unknown_mode.mode = static_cast<SpeedRequest::Mode>(3);
  const std::vector<std::pair<SpeedRequest, std::string>> bad = {
    { run(NAN), "scaling" },          { run(inf), "scaling" },         { run(-inf), "scaling" },
    { run(-0.01), "scaling" },        { run(1.01), "scaling" },        { { SpeedRequest::Mode::ProtectiveStop, NAN, 0.0 }, "scaling" },
    { run(1.0, NAN), "speed_limit" }, { run(1.0, inf), "speed_limit" }, { run(1.0, -inf), "speed_limit" },
    { run(1.0, -5.0), "speed_limit" }, { unknown_mode, "mode" },
  };
  RobotController c(sweep(100.0), ControllerTiming());
  for (const auto& [request, field] : bad)
  {
    const std::string reason = invalidReason(request);
    EXPECT_NE(reason.find(field), std::string::npos)
        << "mode " << static_cast<int>(request.mode) << " scaling " << request.scaling << " limit "
        << request.speed_limit_mm_s << ": '" << reason << "' does not name " << field;
    EXPECT_THROW(c.command(request, 0.0), std::invalid_argument) << reason;
  }
  EXPECT_EQ(c.effectiveRequest(), run()) << "a refused request changes nothing";
  for (const SpeedRequest& good : { run(), run(0.0), run(1.0, 20.0), run(0.5, 1e-3), stz(), sst() })
    EXPECT_EQ(invalidReason(good), "") << "mode " << static_cast<int>(good.mode) << " scaling " << good.scaling;
}

TEST(SpeedRequest, AMalformedCommandIsAProtectiveStopNeverGo)
{
  using Mode = SpeedRequest::Mode;
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  struct Case
  {
    unsigned mode;
    double scaling;
    unsigned active;
    double limit;
    const char* names;
  };
  // Each malformed run command: a protective stop naming the field.
  for (const Case& c : { Case{ 0, nan, 0, 0.0, "scaling" }, Case{ 0, 1.5, 0, 0.0, "scaling" }, Case{ 0, -0.1, 0, 0.0, "scaling" },
                         Case{ 0, inf, 0, 0.0, "scaling" }, Case{ 0, 1.0, 1, inf, "speed_limit" }, Case{ 0, 1.0, 1, nan, "speed_limit" },
                         Case{ 0, 1.0, 1, 0.0, "speed_limit" }, Case{ 0, 1.0, 1, -5.0, "speed_limit" }, Case{ 0, 1.0, 2, 100.0, "speed_limit_active" },
                         Case{ 7, 1.0, 0, 0.0, "mode" }, Case{ 255, 1.0, 0, 0.0, "mode" } })
  {
    std::string why;
    const SpeedRequest r = requestFromCommand(c.mode, c.scaling, c.active, c.limit, &why);
    EXPECT_EQ(r.mode, Mode::ProtectiveStop) << c.mode << " " << c.scaling << " " << c.active << " " << c.limit;
    EXPECT_NE(why.find(c.names), std::string::npos) << "'" << why << "' does not name " << c.names;
  }
  // A malformed emergency stop stays an emergency stop.
  std::string why;
  EXPECT_EQ(requestFromCommand(2, nan, 0, 0.0, &why).mode, Mode::EmergencyStop);
  EXPECT_FALSE(why.empty());
  // Good ones are what they say.
  const SpeedRequest run = requestFromCommand(0, 0.5, 1, 250.0, &why);
  EXPECT_TRUE(why.empty()) << why;
  EXPECT_EQ(run.mode, Mode::Run);
  EXPECT_EQ(run.scaling, 0.5);
  EXPECT_EQ(run.speed_limit_mm_s, 250.0);
  EXPECT_EQ(requestFromCommand(0, 1.0, 0, 123.0, &why).speed_limit_mm_s, 0.0) << "an inactive limit is none";
  EXPECT_EQ(requestFromCommand(1, 0.0, 0, 0.0, &why).mode, Mode::ProtectiveStop);
}
