// Every rule of the safety manager's state machine, one transition at a time, with conflicting
// inputs (the stricter wins), watchdogs and the reset.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "safety_manager/safety_logic.h"

using namespace safety_manager;
using Mode = Decision::Mode;

namespace
{

// A cell whose every input is fresh, at time `t`, with the given distance and scanner view.
struct Cell
{
  SafetyConfig config;
  SafetyLogic logic{ config };
  double t = 100.0;
  double distance = 1.0;
  bool distance_valid = true, discontinuity = false;
  std::size_t persons = 0;
  bool protective = false, scanners_ok = true, doors_closed = true, estop = false;
  bool feed_distance = true, feed_scanners = true, feed_cell = true, feed_joints = true;

  // Without the start-up's settle time unless asked (its own test below).
  static SafetyConfig instantStart()
  {
    SafetyConfig c;
    c.start_settle_s = 0.0;
    return c;
  }
  explicit Cell(SafetyConfig c = instantStart()) : config(c), logic(c) {}

  Decision step(double dt = 0.03)
  {
    t += dt;
    if (feed_distance)
    {
      DistanceInput d;
      d.stamp_s = t;  // data time = steady time here
      d.valid = distance_valid;
      d.distance_m = distance;
      d.alpha = std::clamp((distance - config.d_min_m) / (config.d_max_m - config.d_min_m), 0.0, 1.0);
      d.discontinuity = discontinuity;
      logic.onDistance(d, t);
    }
    if (feed_scanners)
    {
      ScannerInput s;
      s.ok = scanners_ok;
      s.persons_in_cabin = persons;
      s.protective_intruded = protective;
      logic.onScanners(s, t);
    }
    if (feed_cell)
      logic.onCell({ doors_closed, false, estop }, t);
    if (feed_joints)
      logic.onJointStates(t);
    return logic.evaluate(t);
  }

  // Steps for `seconds` and returns the last decision.
  Decision run(double seconds)
  {
    Decision d;
    for (double s = 0.0; s < seconds; s += 0.03)
      d = step();
    return d;
  }

  void start()
  {
    ASSERT_TRUE(logic.onCommand(Command::ActivateCommunication, t));
    std::string why;
    ASSERT_TRUE(logic.onCommand(Command::StartMotion, t, &why)) << why;
    run(1.2);  // from the start-up's stop up to full speed: two dwell times
  }
};

}  // namespace

TEST(SafetyConfig, ABadConfigurationNamesTheField)
{
  auto error = [](auto change) {
    SafetyConfig c;
    change(c);
    try
    {
      c.validate();
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error([](SafetyConfig& c) { c.d_min_m = 0.3; }).find("d_min_m"), std::string::npos);
  EXPECT_NE(error([](SafetyConfig& c) { c.hysteresis_m = 0.5; }).find("hysteresis_m"), std::string::npos);
  EXPECT_NE(error([](SafetyConfig& c) { c.collaborative_cap_mm_s = 400; }).find("collaborative_cap_mm_s"), std::string::npos);
  EXPECT_NE(error([](SafetyConfig& c) { c.v_slow_mm_s = 0; }).find("v_slow_mm_s"), std::string::npos);
  EXPECT_NE(error([](SafetyConfig& c) { c.scanners.max_age_s = 0; }).find("inputs.scanners.max_age_s"), std::string::npos);
  EXPECT_NE(error([](SafetyConfig& c) { c.resume_dwell_s = -1; }).find("resume_dwell_s"), std::string::npos);
  EXPECT_NE(error([](SafetyConfig& c) { c.start_settle_s = -1; }).find("start_settle_s"), std::string::npos);
  EXPECT_EQ(error([](SafetyConfig&) {}), "accepted");
}

TEST(SafetyLogic, NothingYetIsAStopNeverClear)
{
  SafetyLogic logic{ SafetyConfig() };
  Decision d = logic.evaluate(1.0);
  EXPECT_EQ(d.mode, Mode::ProtectiveStop);
  EXPECT_EQ(d.state, "STARTING");
  EXPECT_FALSE(d.reset_needed) << "a cell coming up needs no reset";
  EXPECT_FALSE(d.reasons.empty());
  EXPECT_FALSE(d.spindle_allowed);
  // Some inputs only, or not good yet: still starting, never moving.
  logic.onScanners({ false, 0, false, { "scanner_1: scan rate not known yet" } }, 1.0);
  logic.onCell({ true, false, false }, 1.0);
  logic.onDistance({ 1.0, false, 0.0, 0.0, false, { "cameras settling" } }, 1.0);
  logic.onJointStates(1.0);
  d = logic.evaluate(1.01);
  EXPECT_EQ(d.state, "STARTING");
  // Once the scanners, the cell I/O and the joint states are good, the cameras are not waited
  // for; losing an input afterwards is a fault like any other (here: latched, since the cameras
  // are gone and the scanners too).
  auto feed = [&](double t) {
    logic.onScanners({ true, 0, false, {} }, t);
    logic.onCell({ true, false, false }, t);
    logic.onJointStates(t);
    return logic.evaluate(t + 0.001);
  };
  double t = 1.02;
  for (; t < 1.02 + 0.95; t += 0.03)
    ASSERT_EQ(feed(t).state, "STARTING") << "settling (start_settle_s 1 s), at " << t;
  // A flicker of the scanners restarts the settle time: no emergency stop, still starting.
  logic.onScanners({ false, 0, false, { "scanner_2: its newest scan is 0.079 s older" } }, t);
  d = logic.evaluate(t + 0.001);
  EXPECT_EQ(d.state, "STARTING");
  EXPECT_NE(d.mode, Mode::EmergencyStop);
  t += 0.03;
  for (const double end = t + 0.95; t < end; t += 0.03)
    ASSERT_EQ(feed(t).state, "STARTING") << "the settle time starts again after the flicker, at " << t;
  for (const double end = t + 0.1; t < end; t += 0.03)
    d = feed(t);
  EXPECT_EQ(d.state, "STOPPED") << "settled; the cameras are not waited for";
  // Losing an input afterwards is a fault like any other (here: latched, since the cameras are
  // gone and now the scanners too).
  EXPECT_EQ(logic.evaluate(t + 1.0).mode, Mode::EmergencyStop);
}

TEST(Commands, EachHasItsOwnNameAndKeyInTheMessagesNumbering)
{
  EXPECT_STREQ(commandName(Command::ActivateCommunication), "activate communication");
  EXPECT_STREQ(commandKey(Command::RequestEnter), "request_enter");
  EXPECT_EQ(static_cast<int>(Command::RequestEnter), 6);  // cell_msgs/SafetyCommand REQUEST_ENTER
  EXPECT_STREQ(commandName(static_cast<Command>(kCommands)), "unknown");
  EXPECT_STREQ(commandKey(static_cast<Command>(kCommands)), "unknown");
  for (std::size_t i = 0; i < kCommands; ++i)
    for (std::size_t j = 0; j < i; ++j)
    {
      EXPECT_STRNE(commandName(static_cast<Command>(i)), commandName(static_cast<Command>(j)));
      EXPECT_STRNE(commandKey(static_cast<Command>(i)), commandKey(static_cast<Command>(j)));
    }
}

TEST(SafetyLogic, MotionNeedsAStartAndCommandsNeedCommunication)
{
  Cell c;
  EXPECT_EQ(c.step().state, "STOPPED");
  std::string why;
  EXPECT_FALSE(c.logic.onCommand(Command::StartMotion, c.t, &why));
  EXPECT_NE(why.find("communication"), std::string::npos);
  EXPECT_EQ(c.step().state, "STOPPED");
  c.start();
  const Decision d = c.step();
  EXPECT_EQ(d.mode, Mode::Run);
  EXPECT_EQ(d.state, "FULL_SPEED");
  EXPECT_TRUE(d.limit_active) << "the speed limitation is on until switched off";
  EXPECT_EQ(d.limit_mm_s, 250.0);
  EXPECT_TRUE(c.logic.onCommand(Command::StopMotion, c.t));
  EXPECT_EQ(c.step().state, "STOPPED");
  EXPECT_TRUE(c.logic.onCommand(Command::DeactivateCommunication, c.t));
  EXPECT_FALSE(c.logic.onCommand(Command::StartMotion, c.t)) << "deactivated: ignored";
  EXPECT_EQ(c.step().state, "STOPPED");
}

TEST(SafetyLogic, SpeedAndSeparationSlowStopAndResumeWithHysteresisAndDwell)
{
  Cell c;
  c.start();
  EXPECT_EQ(c.step().state, "FULL_SPEED");
  c.distance = 0.20;  // within d_max
  Decision d = c.step();
  EXPECT_EQ(d.state, "REDUCED_SPEED");
  EXPECT_EQ(d.mode, Mode::Run);
  EXPECT_TRUE(d.limit_active);
  EXPECT_EQ(d.limit_mm_s, 20.0) << "v_slow";
  c.distance = 0.05;  // at d_min
  d = c.step();
  EXPECT_EQ(d.mode, Mode::ProtectiveStop);
  EXPECT_EQ(d.state, "PROTECTIVE_STOP");
  EXPECT_FALSE(d.reset_needed) << "STZ resumes by itself";
  c.distance = 0.07;  // above d_min, but within the hysteresis (0.08)
  EXPECT_EQ(c.run(2.0).state, "PROTECTIVE_STOP");
  c.distance = 0.10;
  EXPECT_EQ(c.run(0.3).state, "PROTECTIVE_STOP") << "not yet held for the dwell time";
  EXPECT_EQ(c.run(0.4).state, "REDUCED_SPEED");
  c.distance = 0.27;  // above d_max, within the hysteresis (0.28)
  EXPECT_EQ(c.run(2.0).state, "REDUCED_SPEED");
  c.distance = 0.5;
  EXPECT_EQ(c.run(0.3).state, "REDUCED_SPEED");
  EXPECT_EQ(c.run(0.4).state, "FULL_SPEED");
  // Straight from full speed to a stop, and back up one level at a time.
  c.distance = 0.02;
  EXPECT_EQ(c.step().state, "PROTECTIVE_STOP");
  c.distance = 1.0;
  EXPECT_EQ(c.run(0.6).state, "REDUCED_SPEED");
  EXPECT_EQ(c.run(0.6).state, "FULL_SPEED");
  // A dip during the dwell starts it again.
  c.distance = 0.2;
  c.step();
  c.distance = 1.0;
  c.run(0.3);
  c.distance = 0.26;
  c.step();
  c.distance = 1.0;
  EXPECT_EQ(c.run(0.3).state, "REDUCED_SPEED");
  EXPECT_EQ(c.run(0.3).state, "FULL_SPEED");
}

TEST(SafetyLogic, TheResumeDwellCountsInDataTime)
{
  // A replay delivering data faster than it was made (or a simulator behind real time) must
  // decide as the live run did: the person has to stay away for resume_dwell_s of data time.
  Cell c;
  c.start();
  c.distance = 0.03;
  EXPECT_EQ(c.step().state, "PROTECTIVE_STOP");
  c.distance = 1.0;
  double data = c.t;
  Decision d;
  for (int i = 0; i < 40; ++i)  // 1.2 s of steady time, 0.4 s of data time
  {
    c.t += 0.03;
    data += 0.01;
    DistanceInput in;
    in.stamp_s = data;
    in.valid = true;
    in.distance_m = 1.0;
    in.alpha = 1.0;
    c.logic.onDistance(in, c.t);
    c.logic.onScanners({ true, 0, false, {} }, c.t);
    c.logic.onCell({ true, false, false }, c.t);
    c.logic.onJointStates(c.t);
    d = c.logic.evaluate(c.t);
  }
  EXPECT_EQ(d.state, "PROTECTIVE_STOP") << "0.4 s of data time is not the 0.5 s dwell";
  c.feed_distance = true;
}

TEST(SafetyLogic, ContinuousScalingUsesAlpha)
{
  SafetyConfig config = Cell::instantStart();
  config.continuous_scaling = true;
  Cell c(config);
  c.start();
  c.distance = 0.15;
  const Decision d = c.step();
  EXPECT_EQ(d.state, "REDUCED_SPEED");
  EXPECT_NEAR(d.scaling, 0.5, 1e-9) << "eq. 10 half-way between d_min and d_max";
  EXPECT_EQ(d.limit_mm_s, 250.0) << "only the speed limitation caps it";
}

TEST(SafetyLogic, ConflictingChannelsTheStricterWins)
{
  Cell c;
  c.start();
  c.distance = 2.0;  // the cameras see nobody near ...
  c.persons = 1;     // ... the scanners see a person in the protective zone
  c.protective = true;
  Decision d = c.step();
  EXPECT_EQ(d.mode, Mode::ProtectiveStop);
  EXPECT_EQ(d.rule, "scanners: a person in the protective zone");
  c.protective = false;  // in the cabin but away from the robot: the cameras decide
  EXPECT_EQ(c.step().state, "FULL_SPEED");
  // The cameras see someone close, the scanners nobody: the cameras win.
  c.persons = 0;
  c.distance = 0.03;
  EXPECT_EQ(c.step().mode, Mode::ProtectiveStop);
}

TEST(SafetyLogic, CameraFaultsFallBackOnTheScanners)
{
  for (int fault = 0; fault < 4; ++fault)
  {
    Cell c;
    c.start();
    EXPECT_EQ(c.step().state, "FULL_SPEED");
    if (fault == 0)
      c.distance_valid = false;  // frame rate, invalid pixels, stale frames: DistanceFusion says invalid
    if (fault == 1)
      c.discontinuity = true;
    if (fault == 2)
      c.feed_distance = false;  // the fused distance stops coming
    if (fault == 3)
      c.feed_joints = false;  // the joint states stop
    Decision d = c.run(0.3);
    EXPECT_EQ(d.mode, Mode::Run) << "fault " << fault << ": nobody inside, work goes on";
    EXPECT_EQ(d.state, "COLLABORATIVE_CAP") << "fault " << fault;
    EXPECT_TRUE(d.limit_active);
    EXPECT_EQ(d.limit_mm_s, 250.0);
    c.persons = 1;  // a person comes in
    d = c.step();
    EXPECT_EQ(d.mode, Mode::EmergencyStop) << "fault " << fault;
    EXPECT_TRUE(d.reset_needed);
    // Latched: the person leaves, the cameras recover, still stopped until the reset.
    c.persons = 0;
    c.distance_valid = true;
    c.discontinuity = false;
    c.feed_distance = c.feed_joints = true;
    EXPECT_EQ(c.run(0.5).mode, Mode::EmergencyStop) << "fault " << fault;
    std::string why;
    EXPECT_FALSE(c.logic.requestReset(c.t, &why)) << "the camera fault is held for fault_clear_s";
    EXPECT_NE(why.find("fault_clear_s"), std::string::npos) << why;
    EXPECT_EQ(c.run(0.7).mode, Mode::EmergencyStop) << "fault " << fault;
    EXPECT_FALSE(c.logic.onCommand(Command::StartMotion, c.t, &why)) << "a start does not override it";
    EXPECT_TRUE(c.logic.requestReset(c.t, &why)) << why;
    d = c.step();
    EXPECT_EQ(d.state, "STOPPED") << "a reset restores permission, not motion";
    EXPECT_TRUE(c.logic.onCommand(Command::StartMotion, c.t, &why)) << why;
    EXPECT_EQ(c.run(1.5).state, "FULL_SPEED");
  }
}

TEST(SafetyLogic, AFlappingFaultIsHeldUntilGoneForFaultClear)
{
  Cell c;
  c.start();
  // A camera at the edge of its limits: the distance valid every other time.
  for (int i = 0; i < 40; ++i)
  {
    c.distance_valid = i % 2 == 1;
    const Decision d = c.step();
    ASSERT_EQ(d.state, "COLLABORATIVE_CAP") << "step " << i << ": " << d.rule;
  }
  c.distance_valid = true;
  Decision d = c.run(0.9);
  EXPECT_EQ(d.state, "COLLABORATIVE_CAP") << "gone 0.9 s: still held";
  d = c.run(0.2);
  EXPECT_EQ(d.state, "PROTECTIVE_STOP") << "gone over fault_clear_s: the way up starts from a stop";
  EXPECT_EQ(c.run(1.2).state, "FULL_SPEED");
  // A scanner flapping: a protective stop throughout (the cameras work), not flapping with it.
  for (int i = 0; i < 40; ++i)
  {
    c.scanners_ok = i % 2 == 1;
    ASSERT_EQ(c.step().state, "PROTECTIVE_STOP") << "step " << i;
  }
  c.scanners_ok = true;
  EXPECT_EQ(c.run(0.9).state, "PROTECTIVE_STOP");
  EXPECT_EQ(c.run(1.3).state, "FULL_SPEED");
}

TEST(SafetyLogic, TheResetNeedsTheCellClearAndEveryFaultGone)
{
  Cell c;
  c.start();
  c.distance_valid = false;
  c.persons = 1;
  EXPECT_EQ(c.step().mode, Mode::EmergencyStop);
  std::string why;
  EXPECT_FALSE(c.logic.requestReset(c.t, &why));
  EXPECT_NE(why.find("person"), std::string::npos) << why;
  c.persons = 0;
  c.step();
  EXPECT_FALSE(c.logic.requestReset(c.t, &why));
  EXPECT_NE(why.find("camera"), std::string::npos) << why;
  c.distance_valid = true;
  c.scanners_ok = false;
  c.step();
  EXPECT_FALSE(c.logic.requestReset(c.t, &why));
  EXPECT_NE(why.find("scanners"), std::string::npos) << why;
  c.scanners_ok = true;
  c.step();
  EXPECT_FALSE(c.logic.requestReset(c.t, &why)) << "the faults are held for fault_clear_s";
  EXPECT_NE(why.find("fault_clear_s"), std::string::npos) << why;
  c.run(1.1);
  EXPECT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  EXPECT_EQ(c.step().state, "STOPPED");
}

TEST(SafetyLogic, ScannerAndCellFaultsStopWithWorkingCameras)
{
  Cell c;
  c.start();
  c.scanners_ok = false;
  Decision d = c.step();
  EXPECT_EQ(d.mode, Mode::ProtectiveStop) << "cameras fine, scanners not: no diverse channel";
  EXPECT_EQ(d.rule, "the scanners are not trusted");
  c.scanners_ok = true;
  EXPECT_EQ(c.run(1.5).state, "FULL_SPEED");
  c.feed_scanners = false;
  EXPECT_EQ(c.run(0.3).mode, Mode::ProtectiveStop) << "scanners silent";
  c.feed_scanners = true;
  c.run(1.5);
  c.feed_cell = false;
  d = c.run(0.5);
  EXPECT_EQ(d.mode, Mode::ProtectiveStop) << "cell I/O silent";
  EXPECT_NE(d.rule.find("cell I/O"), std::string::npos) << d.rule;
  EXPECT_FALSE(d.spindle_allowed);
  // Both channels gone: emergency stop.
  c.feed_cell = true;
  c.feed_scanners = false;
  c.feed_distance = false;
  EXPECT_EQ(c.run(0.3).mode, Mode::EmergencyStop);
}

TEST(SafetyLogic, DoorsToolsAndPhases)
{
  Cell c;
  c.start();
  c.doors_closed = false;
  Decision d = c.step();
  EXPECT_TRUE(d.limit_active);
  EXPECT_EQ(d.limit_mm_s, 250.0) << "any open door: SafeMove on";
  EXPECT_FALSE(d.spindle_allowed) << "the spindle cannot run with a door open";
  std::string why;
  EXPECT_FALSE(c.logic.onCommand(Command::SpeedLimitOff, c.t, &why));
  EXPECT_NE(why.find("door"), std::string::npos);
  c.doors_closed = true;
  c.persons = 1;
  d = c.step();
  EXPECT_FALSE(d.spindle_allowed) << "nor with a person inside";
  EXPECT_FALSE(c.logic.onCommand(Command::SpeedLimitOff, c.t, &why));
  EXPECT_NE(why.find("empty"), std::string::npos);
  c.persons = 0;
  d = c.step();
  EXPECT_TRUE(d.spindle_allowed);
  EXPECT_TRUE(c.logic.onCommand(Command::SpeedLimitOff, c.t, &why)) << why;
  d = c.step();
  EXPECT_FALSE(d.limit_active) << "SafeMove off: doors closed, cell verified empty";
  // Automatic phases: a door opened stops the robot.
  c.logic.setPhase(Phase::AF, c.t);
  EXPECT_EQ(c.step().state, "FULL_SPEED");
  EXPECT_FALSE(c.logic.onCommand(Command::RequestEnter, c.t, &why)) << "AF: nobody may come in";
  c.doors_closed = false;
  d = c.step();
  EXPECT_EQ(d.mode, Mode::EmergencyStop);
  EXPECT_NE(d.rule.find("door"), std::string::npos);
  c.doors_closed = true;
  c.step();
  ASSERT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  ASSERT_TRUE(c.logic.onCommand(Command::StartMotion, c.t, &why));
  EXPECT_EQ(c.run(1.5).state, "FULL_SPEED");
  // FP with a person in the cell.
  c.logic.setPhase(Phase::FP, c.t);
  c.persons = 1;
  EXPECT_EQ(c.step().mode, Mode::EmergencyStop);
  // Collaborative phases allow a request to enter, which turns the speed limitation on.
  c.persons = 0;
  c.step();
  c.logic.requestReset(c.t);
  c.logic.setPhase(Phase::MF, c.t);
  EXPECT_TRUE(c.logic.onCommand(Command::RequestEnter, c.t, &why)) << why;
  EXPECT_TRUE(c.logic.enterRequested());
  EXPECT_TRUE(c.logic.speedLimitRequested());
  EXPECT_TRUE(isCollaborative(Phase::SO) && isCollaborative(Phase::QA) && !isCollaborative(Phase::AF) &&
              !isCollaborative(Phase::Unknown));
  EXPECT_EQ(parsePhase("FP"), Phase::FP);
  EXPECT_EQ(parsePhase("xx"), Phase::Unknown);
}

TEST(SafetyLogic, TheEmergencyButtonLatchesAndEveryChangeIsAnEvent)
{
  Cell c;
  c.start();
  c.step();
  c.logic.takeEvents();
  c.estop = true;
  EXPECT_EQ(c.step().mode, Mode::EmergencyStop);
  std::string why;
  EXPECT_FALSE(c.logic.requestReset(c.t, &why));
  EXPECT_NE(why.find("button"), std::string::npos);
  c.estop = false;
  c.step();
  EXPECT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  c.step();
  const std::vector<Event> events = c.logic.takeEvents();
  ASSERT_GE(events.size(), 3u);
  EXPECT_EQ(events[0].from, "FULL_SPEED");
  EXPECT_EQ(events[0].to, "EMERGENCY_STOP");
  EXPECT_EQ(events[0].cause, "emergency-stop button pressed");
  EXPECT_TRUE(c.logic.takeEvents().empty());
}
