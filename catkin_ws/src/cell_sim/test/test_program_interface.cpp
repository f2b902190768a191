// The controller's program interface (what RWS is to an ABB controller) in the simulator core:
// programs loaded at run time, the program stop, tool changes through the depot slots, and
// people who walk in when a door opens for them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cell_sim/cell_simulator.h"
#include "cell_sim/shipped_cell.h"

using namespace cell_sim;

namespace
{

const cell_model::CellModel& cell() { return shippedCellModel(); }

const SensorsConfig& sensors()
{
  static const SensorsConfig config = loadSensorsConfig(shippedCellPath() + "/config/sensors.yaml");
  return config;
}

// The robot at rest at the start of a program that ends at once.
Scenario scenario(const std::string& tool, const std::string& extra, double duration)
{
  return parseScenario("name: program_interface\nduration_s: " + std::to_string(duration) + R"(
robot:
  tool: )" + tool + R"(
  loop: false
  program:
    - {axes: [0.0, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.0]}
    - {axes: [0.0, 1.5708, 0.42, -0.30, 0.0, 1.45, 0.01], speed_mm_s: 100}
)" + extra,
                       "test");
}

CellSimulatorOptions withoutSafety()
{
  CellSimulatorOptions o;
  o.robot_without_safety = true;  // the core alone: no safety manager sends speed commands
  return o;
}

// No camera is rendered (nobody looks: the program interface is what is tested).
void noCameras(CellSimulator& sim)
{
  for (const auto& c : sim.sensors().cameras)
    sim.setCameraRendered(c.name, false);
}

// Steps until `done` or the scenario's end; returns whether `done` came.
template <class F>
bool stepUntil(CellSimulator& sim, F done)
{
  while (!sim.finished())
  {
    sim.step();
    if (done())
      return true;
  }
  return false;
}

// A straight line of `dy_m` along y from where the TCP is, at 100 mm/s.
ProgramWaypoint lineAlongY(const CellSimulator& sim, double dy_m)
{
  ProgramWaypoint w;
  w.motion = ProgramWaypoint::Motion::Linear;
  w.tcp_in_cell = sim.tcpInCell();
  w.tcp_in_cell.translation().y() += dy_m;
  w.tcp_speed_mm_s = 100.0;
  return w;
}

}  // namespace

TEST(ProgramInterface, ALoadedLineEndsAtItsTarget)
{
  CellSimulator sim(cell(), sensors(), scenario("spindle", "", 30.0), withoutSafety());
  noCameras(sim);
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.programStatus().state == ProgramStatus::State::Ended; }));
  const Eigen::Isometry3d start = sim.tcpInCell();
  // 0.10 m straight down and 0.05 m along y from where the TCP is, the orientation kept.
  ProgramWaypoint w;
  w.motion = ProgramWaypoint::Motion::Linear;
  w.tcp_in_cell = start;
  w.tcp_in_cell.translation() += Eigen::Vector3d(0.0, 0.05, -0.10);
  w.track_m = 0.0;
  w.tcp_speed_mm_s = 100.0;
  std::string why;
  ASSERT_TRUE(sim.loadProgram(7, "line", { w }, "AF", { { "spindle_speed_rpm", 6000 } }, &why)) << why;
  EXPECT_EQ(sim.programStatus().state, ProgramStatus::State::Running);
  EXPECT_EQ(sim.programStatus().id, 7u);
  // A second load while it moves is refused and leaves the running program alone.
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.controller().state().tcp_speed_mm_s > 10.0; }));
  EXPECT_FALSE(sim.loadProgram(8, "other", { w }, "", {}, &why));
  EXPECT_EQ(why, "the robot is moving");
  EXPECT_EQ(sim.programStatus().id, 7u);
  double max_off_line = 0.0;
  const Eigen::Vector3d a = start.translation(), b = w.tcp_in_cell.translation();
  ASSERT_TRUE(stepUntil(sim, [&] {
    const Eigen::Vector3d p = sim.tcpInCell().translation();
    const Eigen::Vector3d ab = (b - a).normalized();
    max_off_line = std::max(max_off_line, ((p - a) - ab.dot(p - a) * ab).norm());
    return sim.programStatus().state == ProgramStatus::State::Ended;
  }));
  EXPECT_NEAR((sim.tcpInCell().translation() - b).norm(), 0.0, 1e-3);
  EXPECT_LT(max_off_line, 1e-3);  // MoveL: a straight TCP line
  EXPECT_DOUBLE_EQ(sim.programStatus().progress, 1.0);
}

TEST(ProgramInterface, AHeldProgramStandsAndGoesOnWhenReleased)
{
  CellSimulator sim(cell(), sensors(), scenario("spindle", "", 30.0), withoutSafety());
  noCameras(sim);
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.programStatus().state == ProgramStatus::State::Ended; }));
  const ProgramWaypoint w = lineAlongY(sim, 0.2);
  std::string why;
  ASSERT_TRUE(sim.loadProgram(1, "line", { w }, "", {}, &why)) << why;
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.programStatus().progress > 0.3; }));
  sim.holdProgram(true);
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.controller().state().tcp_speed_mm_s == 0.0; }));
  const double held_at = sim.programStatus().progress;
  const double t = sim.time();
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.time() > t + 1.0; }));
  EXPECT_EQ(sim.programStatus().state, ProgramStatus::State::Held);
  EXPECT_DOUBLE_EQ(sim.programStatus().progress, held_at);
  sim.holdProgram(false);
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.programStatus().state == ProgramStatus::State::Ended; }));
}

TEST(ProgramInterface, AProgramBuiltAcrossAnAbortNeverStartsAndOneAcrossAHoldStartsHeld)
{
  // The session's intervention: the QA program is being built (on another thread) when the abort
  // comes. Built from the robot's start before the abort, it must not move the robot after it.
  CellSimulator sim(cell(), sensors(), scenario("spindle", "", 30.0), withoutSafety());
  noCameras(sim);
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.programStatus().state == ProgramStatus::State::Ended; }));
  const ProgramWaypoint w = lineAlongY(sim, 0.2);
  CellSimulator::PreparedMotion built = sim.prepareProgram(sim.motionStart(), { w });
  sim.abortProgram(2, "by the test");
  std::string why;
  EXPECT_FALSE(sim.startPrepared(1, "line", built, "", {}, &why));
  EXPECT_EQ(why, "aborted while it was being built");
  for (int i = 0; i < 100; ++i)
    sim.step();
  EXPECT_EQ(sim.controller().state().tcp_speed_mm_s, 0.0);
  EXPECT_EQ(sim.programStatus().id, 2u) << "the abort's status stands";
  // Built after the abort: it starts. Built across a program stop: it starts held.
  sim.holdProgram(true);
  built = sim.prepareProgram(sim.motionStart(), { w });
  ASSERT_TRUE(sim.startPrepared(3, "line", built, "", {}, &why)) << why;
  for (int i = 0; i < 100; ++i)
    sim.step();
  EXPECT_EQ(sim.programStatus().state, ProgramStatus::State::Held);
  EXPECT_EQ(sim.controller().state().tcp_speed_mm_s, 0.0);
  sim.holdProgram(false);
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.programStatus().state == ProgramStatus::State::Ended; }));
  EXPECT_NEAR((sim.tcpInCell().translation() - w.tcp_in_cell.translation()).norm(), 0.0, 1e-3);
}

TEST(ProgramInterface, AToolChangeGoesThroughBothSlots)
{
  CellSimulator sim(cell(), sensors(), scenario("spindle", "", 120.0), withoutSafety());
  noCameras(sim);
  ASSERT_TRUE(stepUntil(sim, [&] { return sim.programStatus().state == ProgramStatus::State::Ended; }));
  // The slots as the description places them (the tools hang in them at rest).
  const cell_model::LinkPoses rest = cell().linkPoses({}, true);
  const Eigen::Vector3d spindle_slot = rest.at("depot_slot_spindle").translation();
  const Eigen::Vector3d qa_slot = rest.at("depot_slot_qa_head").translation();
  std::string why;
  const double t0 = sim.time();
  ASSERT_TRUE(sim.changeTool(3, "qa_head", &why)) << why;
  EXPECT_EQ(sim.programStatus().state, ProgramStatus::State::ChangingTool);
  double closest_spindle_slot = 1e9, closest_qa_slot = 1e9;
  bool spindle_released_at_slot = false;
  ASSERT_TRUE(stepUntil(sim, [&] {
    // The mount frame, whatever tool is on it.
    cell_model::JointPositions q;
    const auto& axes = sim.controller().state().path.axes;
    for (std::size_t i = 0; i < robotAxisNames().size(); ++i)
      q[robotAxisNames()[i]] = axes[i];
    const Eigen::Vector3d mount = cell().linkPoses(q, true).at("tool_mount").translation();
    closest_spindle_slot = std::min(closest_spindle_slot, (mount - spindle_slot).norm());
    closest_qa_slot = std::min(closest_qa_slot, (mount - qa_slot).norm());
    if (sim.mountedTool().empty() && !spindle_released_at_slot)
      spindle_released_at_slot = (mount - spindle_slot).norm() < 1e-3;
    return sim.programStatus().state != ProgramStatus::State::ChangingTool;
  })) << "the tool change did not end within the scenario";
  std::printf("tool change spindle -> qa_head: %.1f s simulated\n", sim.time() - t0);
  EXPECT_EQ(sim.programStatus().state, ProgramStatus::State::Ended) << sim.programStatus().message;
  EXPECT_EQ(sim.mountedTool(), "qa_head");
  EXPECT_TRUE(spindle_released_at_slot);
  EXPECT_LT(closest_spindle_slot, 1e-3);
  EXPECT_LT(closest_qa_slot, 1e-3);
  // The TCP is now the QA head's.
  const Eigen::Isometry3d tool_T_tcp = cell_model::relativePose(rest, "qa_head", "qa_head_tcp");
  cell_model::JointPositions q;
  const auto& axes = sim.controller().state().path.axes;
  for (std::size_t i = 0; i < robotAxisNames().size(); ++i)
    q[robotAxisNames()[i]] = axes[i];
  const Eigen::Isometry3d expected = cell().linkPoses(q, true).at("tool_mount") * tool_T_tcp;
  EXPECT_NEAR((sim.tcpInCell().translation() - expected.translation()).norm(), 0.0, 1e-9);
  // An unknown tool is refused by name.
  EXPECT_FALSE(sim.changeTool(4, "polisher", &why));
  EXPECT_EQ(why, "no such tool 'polisher' in the depot");
}

TEST(ProgramInterface, APersonWaitsForTheirDoor)
{
  const std::string people = R"(
people:
  - name: operator
    start: {xy: [-3.2, 0.0], heading_deg: 0}
    start_when_open: sliding_door_left
    actions:
      - {at: 0.5, walk: {to: [[-1.5, 0.0]], speed_mps: 1.0}}
)";
  CellSimulator sim(cell(), sensors(), scenario("spindle", people, 12.0), withoutSafety());
  noCameras(sim);
  // The door stays closed for 3 s: the operator does not move.
  while (sim.time() < 3.0)
  {
    const StepOutputs out = sim.step();
    if (out.people_truth)
      for (const auto& p : out.people_truth->people)
        EXPECT_NEAR(p.instant.body.position_xy.x(), -3.2, 1e-9) << "at t = " << out.time_s;
  }
  ASSERT_TRUE(sim.commandDoor("sliding_door_left", true));
  double x = -3.2;
  while (!sim.finished())
  {
    const StepOutputs out = sim.step();
    if (out.people_truth)
      x = out.people_truth->people.at(0).instant.body.position_xy.x();
  }
  EXPECT_NEAR(x, -1.5, 1e-6);  // walked in once the door was open
}

TEST(ProgramInterface, ThePartAndTheDoorTriggerAreCheckedKeys)
{
  const Scenario s = scenario("spindle", "part: {name: mould_insert_A, origin: [-0.2, 0.35, 0.86], yaw_deg: 90, seed: 4}\n", 1.0);
  EXPECT_EQ(s.part.name, "mould_insert_A");
  EXPECT_NEAR(s.part.origin.y(), 0.35, 1e-12);
  EXPECT_NEAR(s.part.yaw_rad, M_PI / 2, 1e-12);
  EXPECT_EQ(s.part.seed, 4u);
  try
  {
    scenario("spindle", "part: {name: a, origin: [0, 0, 0], colour: red}\n", 1.0);
    ADD_FAILURE() << "an unknown key of part was taken";
  }
  catch (const ScenarioError& e)
  {
    EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos) << e.what();
  }
  const std::string people = "people:\n  - name: op\n    start: {xy: [-3.2, 0.0]}\n    start_when_open: garage_door\n";
  try
  {
    CellSimulator sim(cell(), sensors(), scenario("spindle", people, 1.0), withoutSafety());
    ADD_FAILURE() << "a trigger door that does not exist was taken";
  }
  catch (const ScenarioError& e)
  {
    EXPECT_NE(std::string(e.what()).find("start_when_open: no such door 'garage_door'"), std::string::npos) << e.what();
  }
}
