// Every rule of the safety manager's state machine, one transition at a time, with conflicting
// inputs (the stricter wins), watchdogs and the reset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unistd.h>

#include "safety_manager/safety_logic.h"
#include "safety_manager/state_file.h"

using namespace safety_manager;
using Mode = Decision::Mode;

namespace
{

// The robot's joints as the simulator publishes them: the required ones and the four doors.
const std::vector<std::string> kJointNames{ "track_joint", "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6",
                                            "sliding_door_left", "sliding_door_right", "hinged_door_left", "hinged_door_right" };
const std::vector<double> kJointPositions(kJointNames.size(), 0.0);

void feedJoints(SafetyLogic& logic, double t) { ASSERT_EQ(logic.onJointStates(kJointNames, kJointPositions, t), ""); }

// A cell whose every input is fresh, at time `t`, with the given distance and scanner view.
struct Cell
{
  SafetyConfig config;
  SafetyLogic logic{ config };
  double t = 100.0;
  double distance = 1.0;
  bool distance_valid = true, discontinuity = false;
  double fused_d_min = 0.0;  // the fusion's d_min in force (S_p with use_for_d_min)
  double rho = 0.5;          // the fusion's surveillance half side
  std::size_t persons = 0;
  bool protective = false, scanners_ok = true, doors_closed = true, estop = false, spindle = false;
  bool feed_distance = true, feed_scanners = true, feed_cell = true, feed_joints = true;

  // Without the start-up's settle time unless asked (its own test below).
  static SafetyConfig instantStart()
  {
    SafetyConfig c;
    c.start_settle_s = 0.0;
    return c;
  }
  explicit Cell(SafetyConfig c = instantStart(), const std::optional<PersistedState>& previous = std::nullopt)
    : config(c), logic(c, previous)
  {
  }

  Decision step(double dt = 0.03)
  {
    t += dt;
    if (feed_distance)
    {
      DistanceInput d;
      d.stamp_s = t;  // data time = steady time here
      d.valid = distance_valid;
      d.distance_m = distance;
      d.rho_m = rho;
      d.discontinuity = discontinuity;
      d.d_min_m = fused_d_min;
      logic.onDistance(d, t, t);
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
      logic.onCell({ doors_closed, spindle, estop }, t);
    if (feed_joints)
      feedJoints(logic, t);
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

  // Steps (dt each) until `until` holds for the decision, for at most `max_s`; returns the time
  // of that step (NaN: it never did) and leaves its decision in `last`.
  template <class Until>
  double stepUntil(Until until, double max_s, Decision* last = nullptr, double dt = 0.03)
  {
    for (const double end = t + max_s; t < end;)
    {
      const Decision d = step(dt);
      if (last)
        *last = d;
      if (until(d))
        return t;
    }
    return std::numeric_limits<double>::quiet_NaN();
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
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (const double bad : { -0.1, inf, nan })
  {
    EXPECT_NE(error([&](SafetyConfig& c) { c.min_stop_s = bad; }).find("min_stop_s"), std::string::npos) << bad;
    EXPECT_NE(error([&](SafetyConfig& c) { c.max_future_stamp_s = bad; }).find("max_future_stamp_s"), std::string::npos) << bad;
    EXPECT_NE(error([&](SafetyConfig& c) { c.max_stamp_step_back_s = bad; }).find("max_stamp_step_back_s"), std::string::npos) << bad;
  }
  EXPECT_EQ(error([](SafetyConfig& c) { c.min_stop_s = 0.0; }), "accepted");
  EXPECT_NE(error([](SafetyConfig& c) { c.required_joints.clear(); }).find("required_joints"), std::string::npos);
  EXPECT_NE(error([](SafetyConfig& c) { c.required_joints.push_back("joint_1"); }).find("required_joints"), std::string::npos);
  // The defaults the issue asks for.
  const SafetyConfig defaults;
  EXPECT_EQ(defaults.min_stop_s, 0.5);
  EXPECT_EQ(defaults.max_future_stamp_s, 0.05);
  EXPECT_EQ(defaults.max_stamp_step_back_s, 0.1);
  EXPECT_EQ(defaults.required_joints,
            (std::vector<std::string>{ "track_joint", "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6" }));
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
  logic.onDistance({ 1.0, false, 0.0, 0.0, false, { "cameras settling" } }, 1.0, 1.0);
  feedJoints(logic, 1.0);
  d = logic.evaluate(1.01);
  EXPECT_EQ(d.state, "STARTING");
  // Once the scanners, the cell I/O and the joint states are good, the cameras are not waited
  // for; losing an input afterwards is a fault like any other (here: latched, since the cameras
  // are gone and the scanners too).
  auto feed = [&](double t) {
    logic.onScanners({ true, 0, false, {} }, t);
    logic.onCell({ true, false, false }, t);
    feedJoints(logic, t);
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
  // A simulator behind real time (or a replay slower than it was made) must decide as the live
  // run did: the person has to stay away for resume_dwell_s of data time, not less and not more.
  // Here the data advance a third of the steady time, so min_stop_s (steady) is long passed.
  Cell c;
  c.start();
  const double dwell = c.config.resume_dwell_s, data_step = 0.01, steady_step = 0.03;
  ASSERT_GT(dwell, 0.05);
  ASSERT_LE(c.config.min_stop_s, dwell * steady_step / data_step) << "min_stop_s would decide, not the dwell";
  c.distance = 0.03;
  ASSERT_EQ(c.step().state, "PROTECTIVE_STOP");
  double data = c.t;
  auto feed = [&](double distance) {
    c.t += steady_step;
    data += data_step;
    DistanceInput in;
    in.stamp_s = data;
    in.valid = true;
    in.distance_m = distance;
    c.logic.onDistance(in, c.t, data);
    c.logic.onScanners({ true, 0, false, {} }, c.t);
    c.logic.onCell({ true, false, false }, c.t);
    feedJoints(c.logic, c.t);
    return c.logic.evaluate(c.t);
  };
  // Clear from this sample on: the dwell counts from its stamp; the next level's from the stamp
  // of the sample that went up.
  Decision d = feed(1.0);
  double clear_from = data;
  for (const auto& [from, to] : { std::pair<const char*, const char*>{ "PROTECTIVE_STOP", "REDUCED_SPEED" }, { "REDUCED_SPEED", "FULL_SPEED" } })
  {
    int before = 0;
    while (data - clear_from < dwell)
    {
      ASSERT_EQ(d.state, from) << "data time " << data - clear_from << " s of the " << dwell << " s dwell";
      ++before;
      d = feed(1.0);
    }
    EXPECT_GE(before, static_cast<int>(dwell / data_step) - 1) << "the dwell was watched, not skipped";
    EXPECT_EQ(d.state, to) << "up a level once the dwell is over (" << data - clear_from << " s of data time)";
    clear_from = data;
  }
}

TEST(SafetyLogic, AStopLastsMinStopSEvenWhenTheDataRunAhead)
{
  // A replay three times faster than real time: the data-time dwell passes in a third of the
  // steady time, but each level (the stop, and the reduced speed below full speed) lasts
  // min_stop_s of steady time.
  Cell c;
  c.start();
  const double min_stop = c.config.min_stop_s, steady_step = 0.03, data_step = 0.09;
  ASSERT_GT(min_stop, 0.1);
  ASSERT_LT(c.config.resume_dwell_s * steady_step / data_step, min_stop - 2 * steady_step) << "the dwell would decide";
  double data = c.t;
  auto feed = [&](double distance) {
    c.t += steady_step;
    data += data_step;
    DistanceInput in;
    in.stamp_s = data;
    in.valid = true;
    in.distance_m = distance;
    c.logic.onDistance(in, c.t, data);
    c.logic.onScanners({ true, 0, false, {} }, c.t);
    c.logic.onCell({ true, false, false }, c.t);
    feedJoints(c.logic, c.t);
    return c.logic.evaluate(c.t);
  };
  ASSERT_EQ(feed(0.03).state, "PROTECTIVE_STOP");  // one sample within d_min
  for (const auto& [from, to] : { std::pair<const char*, const char*>{ "PROTECTIVE_STOP", "REDUCED_SPEED" }, { "REDUCED_SPEED", "FULL_SPEED" } })
  {
    const double since = c.t;
    Decision d = feed(1.0);
    while (c.t - since < min_stop)
    {
      ASSERT_EQ(d.state, from) << c.t - since << " s of steady time into " << from;
      d = feed(1.0);
    }
    EXPECT_EQ(d.state, to) << "after min_stop_s (" << c.t - since << " s)";
  }
}

TEST(VelocityScaling, IsEquation10)
{
  EXPECT_DOUBLE_EQ(velocityScaling(0.0, 0.05, 0.25), 0.0);
  EXPECT_DOUBLE_EQ(velocityScaling(0.05, 0.05, 0.25), 0.0);
  EXPECT_DOUBLE_EQ(velocityScaling(0.15, 0.05, 0.25), 0.5);
  EXPECT_DOUBLE_EQ(velocityScaling(0.25, 0.05, 0.25), 1.0);
  EXPECT_DOUBLE_EQ(velocityScaling(0.3, 0.05, 0.25), 1.0);
  EXPECT_DOUBLE_EQ(velocityScaling(INFINITY, 0.05, 0.25), 1.0);
  EXPECT_DOUBLE_EQ(velocityScaling(NAN, 0.05, 0.25), 0.0) << "unknown is not far";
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

TEST(SafetyLogic, NothingWithinRhoIsRhoNotFar)
{
  // The fusion saw nothing within rho = 0.5 m while S_p (0.8 m) raises d_min beyond it (a
  // configuration that should have rho beyond S_p): the
  // distance is "at least 0.5 m", which is inside d_min.
  Cell c;
  c.start();
  c.fused_d_min = 0.8;
  c.distance = INFINITY;
  EXPECT_EQ(c.step().state, "PROTECTIVE_STOP");
  c.fused_d_min = 0.0;
  for (int i = 0; i < 40; ++i)
    c.step();
  EXPECT_EQ(c.step().state, "FULL_SPEED") << "rho 0.5 m is beyond d_max 0.25 m";
}

TEST(SafetyLogic, ARhoBelowDMaxIsAConfigurationFault)
{
  // d_max belongs to the safety manager, rho to the depth pipeline: should the two files
  // disagree (rho 0.2 m, d_max 0.25 m), a person at 0.22 m would read as nobody.
  Cell c;
  c.start();
  c.rho = 0.2;
  c.distance = INFINITY;
  const Decision d = c.step();
  EXPECT_EQ(d.state, "PROTECTIVE_STOP");
  EXPECT_NE(d.rule.find("configuration mismatch"), std::string::npos) << d.rule;
  EXPECT_NE(d.rule.find("0.2 m"), std::string::npos) << d.rule;
  c.rho = 0.28;
  c.step();
  EXPECT_NE(c.step().rule.find("configuration mismatch"), std::string::npos)
      << "up to d_max plus the hysteresis: full speed could never resume";
  c.rho = 0.29;
  for (int i = 0; i < 60; ++i)
    c.step();
  EXPECT_EQ(c.step().state, "FULL_SPEED") << "rho beyond d_max plus the hysteresis (0.28 m)";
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
  c.protective = false;  // in the cabin but away from the robot: the cameras decide, once the
                         // intrusion has been gone for fault_clear_s
  const double gone_at = c.t;
  const double full_at = c.stepUntil([](const Decision& x) { return x.state != "PROTECTIVE_STOP"; }, 3.0, &d);
  EXPECT_EQ(d.state, "FULL_SPEED");
  EXPECT_GE(full_at - gone_at, c.config.fault_clear_s);
  EXPECT_LT(full_at - gone_at, c.config.fault_clear_s + 0.031);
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
  EXPECT_FALSE(c.logic.requestReset(c.t, &why)) << "the person is held for fault_clear_s";
  EXPECT_NE(why.find("person"), std::string::npos) << why;
  EXPECT_NE(why.find("fault_clear_s"), std::string::npos) << why;
  c.run(c.config.fault_clear_s + 0.05);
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
  d = c.step();
  EXPECT_FALSE(d.spindle_allowed) << "the door closed only now: held for fault_clear_s";
  EXPECT_EQ(d.limit_mm_s, 250.0);
  c.run(c.config.fault_clear_s + 0.05);
  c.persons = 1;
  d = c.step();
  EXPECT_FALSE(d.spindle_allowed) << "nor with a person inside";
  EXPECT_FALSE(c.logic.onCommand(Command::SpeedLimitOff, c.t, &why));
  EXPECT_NE(why.find("empty"), std::string::npos) << why;
  c.persons = 0;
  d = c.step();
  EXPECT_FALSE(d.spindle_allowed) << "the person left only now: held for fault_clear_s";
  d = c.run(c.config.fault_clear_s + 0.05);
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
  EXPECT_FALSE(c.logic.requestReset(c.t, &why)) << "AF: the door closed only now";
  EXPECT_NE(why.find("door"), std::string::npos) << why;
  c.run(c.config.fault_clear_s + 0.05);
  ASSERT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  ASSERT_TRUE(c.logic.onCommand(Command::StartMotion, c.t, &why));
  EXPECT_EQ(c.run(1.5).state, "FULL_SPEED");
  // FP with a person in the cell.
  c.logic.setPhase(Phase::FP, c.t);
  c.persons = 1;
  EXPECT_EQ(c.step().mode, Mode::EmergencyStop);
  // Collaborative phases allow a request to enter, which turns the speed limitation on.
  c.persons = 0;
  c.run(c.config.fault_clear_s + 0.05);
  ASSERT_TRUE(c.logic.requestReset(c.t, &why)) << why;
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
  EXPECT_FALSE(c.logic.requestReset(c.t, &why)) << "released only now: held for fault_clear_s";
  EXPECT_NE(why.find("fault_clear_s"), std::string::npos) << why;
  c.run(c.config.fault_clear_s + 0.05);
  EXPECT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  c.step();
  const std::vector<Event> events = c.logic.takeEvents();
  ASSERT_GE(events.size(), 3u);
  EXPECT_EQ(events[0].from, "FULL_SPEED");
  EXPECT_EQ(events[0].to, "EMERGENCY_STOP");
  EXPECT_EQ(events[0].cause, "emergency-stop button pressed");
  EXPECT_TRUE(c.logic.takeEvents().empty());
}

TEST(SafetyLogic, AOneSampleIntrusionIsHeldForFaultClearAndMinStop)
{
  // One scan with a person in the protective zone is a stop of fault_clear_s after it, never of
  // one sample; with fault_clear_s 0 it still lasts min_stop_s.
  for (const bool without_fault_clear : { false, true })
  {
    SafetyConfig config = Cell::instantStart();
    if (without_fault_clear)
      config.fault_clear_s = 0.0;
    const double hold = without_fault_clear ? config.min_stop_s : config.fault_clear_s;
    ASSERT_GT(hold, 0.1);
    Cell c(config);
    c.start();
    ASSERT_EQ(c.step().state, "FULL_SPEED");
    c.persons = 1;
    c.protective = true;
    Decision d = c.step();
    ASSERT_EQ(d.rule, "scanners: a person in the protective zone");
    const double seen = c.t;
    c.persons = 0;
    c.protective = false;
    const double ended = c.stepUntil([](const Decision& x) { return x.state != "PROTECTIVE_STOP"; }, 3.0, &d);
    EXPECT_EQ(d.state, "FULL_SPEED") << "fault_clear_s " << config.fault_clear_s;
    EXPECT_GE(ended - seen, hold) << "fault_clear_s " << config.fault_clear_s;
    EXPECT_LT(ended - seen, hold + 0.031) << "fault_clear_s " << config.fault_clear_s;
  }
}

TEST(SafetyLogic, ACellIOGapIsHeldForFaultClear)
{
  Cell c;
  c.start();
  c.feed_cell = false;
  Decision d = c.run(0.5);
  ASSERT_EQ(d.mode, Mode::ProtectiveStop);
  const double last_stale = c.t;
  c.feed_cell = true;
  d = c.step();
  EXPECT_EQ(d.state, "PROTECTIVE_STOP") << "back for one sample: held";
  EXPECT_NE(d.rule.find("fault_clear_s"), std::string::npos) << d.rule;
  const double ended = c.stepUntil([](const Decision& x) { return x.state != "PROTECTIVE_STOP"; }, 3.0, &d);
  EXPECT_EQ(d.state, "FULL_SPEED");
  EXPECT_GE(ended - last_stale, c.config.fault_clear_s);
  EXPECT_LT(ended - last_stale, c.config.fault_clear_s + 0.031);
}

TEST(SafetyLogic, EachLatchCauseMustBeGoneForFaultClearBeforeTheReset)
{
  // One sample of each cause latches; a reset is accepted only once the cause has been gone for
  // fault_clear_s (a release for one sample, or a person missed for one scan, is not "gone").
  struct Cause
  {
    const char* name;
    const char* rule;
    void (*set)(Cell&, bool);
  };
  const Cause causes[] = {
    { "button", "emergency-stop button pressed", [](Cell& c, bool on) { c.estop = on; } },
    { "person in AF", "phase AF: the cell is not empty", [](Cell& c, bool on) { c.persons = on ? 1 : 0; } },
    { "door in AF", "phase AF: a door is open", [](Cell& c, bool on) { c.doors_closed = !on; } },
    { "spindle", "spindle running with a door open", [](Cell& c, bool on) { c.doors_closed = !on; } },
  };
  for (const Cause& cause : causes)
  {
    Cell c;
    c.start();
    const bool automatic = std::string(cause.name).find("AF") != std::string::npos;
    c.spindle = std::string(cause.name) == "spindle";
    c.logic.setPhase(automatic ? Phase::AF : Phase::MF, c.t);
    ASSERT_EQ(c.step().state, "FULL_SPEED") << cause.name;
    cause.set(c, true);
    Decision d = c.step();
    ASSERT_EQ(d.mode, Mode::EmergencyStop) << cause.name;
    EXPECT_EQ(d.rule, cause.rule);
    // Gone for one sample, back for one: the hold counts from the last one.
    cause.set(c, false);
    c.step();
    cause.set(c, true);
    c.step();
    const double last_seen = c.t;
    cause.set(c, false);
    std::string why;
    const double accepted = c.stepUntil([&](const Decision&) { return c.logic.requestReset(c.t, &why); }, 3.0);
    EXPECT_GE(accepted - last_seen, c.config.fault_clear_s) << cause.name;
    EXPECT_LT(accepted - last_seen, c.config.fault_clear_s + 0.031) << cause.name;
    EXPECT_EQ(c.step().state, "STOPPED") << cause.name;
  }
  // With fault_clear_s 0 the emergency stop still lasts min_stop_s.
  SafetyConfig config = Cell::instantStart();
  config.fault_clear_s = 0.0;
  ASSERT_GT(config.min_stop_s, 0.1);
  Cell c(config);
  c.start();
  c.estop = true;
  ASSERT_EQ(c.step().mode, Mode::EmergencyStop);
  const double latched_at = c.t;
  c.estop = false;
  std::string why;
  const double accepted = c.stepUntil([&](const Decision&) { return c.logic.requestReset(c.t, &why); }, 3.0);
  EXPECT_GE(accepted - latched_at, config.min_stop_s);
  EXPECT_LT(accepted - latched_at, config.min_stop_s + 0.031);
}

TEST(SafetyLogic, TheSpindleRunsOnlyWithTheDoorsClosedAndNobodyInside)
{
  // README: "The spindle is allowed only with the doors closed and nobody inside". Running
  // otherwise is an emergency stop (the robot carries it: Safe Stand Still), latched.
  {
    Cell c;
    c.start();
    c.logic.setPhase(Phase::MF, c.t);  // a collaborative phase: a person inside is allowed ...
    c.spindle = true;
    Decision d = c.step();
    EXPECT_EQ(d.state, "FULL_SPEED") << "doors closed, nobody inside: the spindle may run";
    EXPECT_TRUE(d.spindle_allowed);
    c.persons = 1;  // ... but not with the spindle running
    d = c.step();
    EXPECT_EQ(d.mode, Mode::EmergencyStop);
    EXPECT_EQ(d.rule, "spindle running with a person in the cabin");
    EXPECT_FALSE(d.spindle_allowed);
    EXPECT_TRUE(d.reset_needed);
    c.persons = 0;
    c.spindle = false;
    c.run(c.config.fault_clear_s + 0.05);
    std::string why;
    EXPECT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  }
  {
    Cell c;  // the same person without the spindle: no emergency stop (the spindle made it)
    c.start();
    c.logic.setPhase(Phase::MF, c.t);
    c.persons = 1;
    const Decision d = c.step();
    EXPECT_EQ(d.mode, Mode::Run);
    EXPECT_FALSE(d.spindle_allowed);
  }
  {
    Cell c;
    c.start();
    c.logic.setPhase(Phase::MF, c.t);
    c.doors_closed = false;  // a door open without the spindle: the cap only
    Decision d = c.step();
    EXPECT_EQ(d.mode, Mode::Run);
    EXPECT_FALSE(d.spindle_allowed);
    c.spindle = true;  // the spindle running with the door open
    d = c.step();
    EXPECT_EQ(d.mode, Mode::EmergencyStop);
    EXPECT_EQ(d.rule, "spindle running with a door open");
    c.doors_closed = true;  // the door closed, the spindle still running: allowed again ...
    c.run(c.config.fault_clear_s + 0.05);
    std::string why;
    EXPECT_TRUE(c.logic.requestReset(c.t, &why)) << why;
    c.doors_closed = false;  // ... a reset with the violation back is refused
    c.step();
    EXPECT_FALSE(c.logic.requestReset(c.t, &why));
    EXPECT_NE(why.find("spindle"), std::string::npos) << why;
  }
}

TEST(SafetyLogic, ACameraFaultDoesNotLiftADistanceStop)
{
  // The cameras saw a person within d_min, then failed with the scanners seeing an empty cell: the
  // distance rule has not been clear for its dwell, so the stop stays (without this, the
  // collaborative cap would let the robot go on at 250 mm/s next to that person).
  Cell c;
  c.start();
  c.distance = 0.03;
  ASSERT_EQ(c.step().state, "PROTECTIVE_STOP");
  c.distance_valid = false;
  Decision d = c.run(2.0);
  EXPECT_EQ(d.state, "PROTECTIVE_STOP");
  EXPECT_NE(d.rule.find("d_min"), std::string::npos) << d.rule;
  // The cameras back with the person gone: up again through the held fault and the dwells.
  c.distance_valid = true;
  c.distance = 1.0;
  EXPECT_EQ(c.run(c.config.fault_clear_s + 0.1).state, "PROTECTIVE_STOP");
  EXPECT_EQ(c.run(1.2).state, "FULL_SPEED");
  // Within d_max, then the fault: v_slow stays, not the collaborative cap's 250 mm/s.
  c.distance = 0.2;
  ASSERT_EQ(c.step().state, "REDUCED_SPEED");
  c.distance_valid = false;
  d = c.run(0.5);
  EXPECT_EQ(d.mode, Mode::Run);
  EXPECT_EQ(d.state, "COLLABORATIVE_CAP");
  EXPECT_EQ(d.limit_mm_s, c.config.v_slow_mm_s);
}

TEST(SafetyLogic, AFutureStampedDistanceNeverAdvancesTheDwell)
{
  // Only the dwell may hold the stop here (no min_stop_s): a distance stamped 100 s ahead of the
  // receiver's clock, had it counted, would end the dwell at once.
  SafetyConfig config = Cell::instantStart();
  config.min_stop_s = 0.0;
  Cell c(config);
  c.start();
  c.distance = 0.03;
  ASSERT_EQ(c.step().state, "PROTECTIVE_STOP");
  c.distance = 1.0;
  ASSERT_EQ(c.step().state, "PROTECTIVE_STOP");  // clear: the dwell begins
  c.t += 0.03;
  DistanceInput future;
  future.stamp_s = c.t + 100.0;
  future.valid = true;
  future.distance_m = 1.0;
  c.logic.onDistance(future, c.t, c.t);
  c.logic.onScanners({ true, 0, false, {} }, c.t);
  c.logic.onCell({ true, false, false }, c.t);
  feedJoints(c.logic, c.t);
  Decision d = c.logic.evaluate(c.t);
  EXPECT_EQ(d.state, "PROTECTIVE_STOP");
  const auto has = [](const Decision& x, const std::string& text) {
    return std::any_of(x.reasons.begin(), x.reasons.end(), [&](const std::string& r) { return r.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(has(d, "distance: stamp in the future by 100")) << ::testing::PrintToString(d.reasons);
  // Normal stamps again: the camera-side fault is held, then the way up from a stop, each level
  // after its dwell.
  const double fault_at = c.t;
  const double up = c.stepUntil([](const Decision& x) { return x.state != "PROTECTIVE_STOP"; }, 5.0, &d);
  EXPECT_EQ(d.state, "REDUCED_SPEED");
  EXPECT_GE(up - fault_at, config.fault_clear_s + config.resume_dwell_s);
  // Within the tolerance a stamp ahead is accepted.
  c.t += 0.03;
  future.stamp_s = c.t + 0.8 * config.max_future_stamp_s;
  c.logic.onDistance(future, c.t, c.t);
  EXPECT_FALSE(has(c.logic.evaluate(c.t), "stamp in the future"));
}

TEST(SafetyLogic, ADistanceStampGoingBackIsInvalidUnlessTheDataClockWentBackToo)
{
  Cell c;
  c.start();
  const auto feed = [&](double stamp, double clock) {
    c.t += 0.03;
    DistanceInput in;
    in.stamp_s = stamp;
    in.valid = true;
    in.distance_m = 1.0;
    c.logic.onDistance(in, c.t, clock);
    c.logic.onScanners({ true, 0, false, {} }, c.t);
    c.logic.onCell({ true, false, false }, c.t);
    feedJoints(c.logic, c.t);
    return c.logic.evaluate(c.t);
  };
  const auto has = [](const Decision& x, const std::string& text) {
    return std::any_of(x.reasons.begin(), x.reasons.end(), [&](const std::string& r) { return r.find(text) != std::string::npos; });
  };
  double data = c.t;
  ASSERT_EQ(feed(data, data).state, "FULL_SPEED");
  // A few ms back: a frame's result after newer joint states', accepted.
  Decision d = feed(data - 0.5 * c.config.max_stamp_step_back_s, data);
  EXPECT_EQ(d.state, "FULL_SPEED");
  // More than max_stamp_step_back_s back with the clock going on: invalid.
  d = feed(data - 2 * c.config.max_stamp_step_back_s, data + 0.03);
  EXPECT_EQ(d.state, "COLLABORATIVE_CAP");
  EXPECT_TRUE(has(d, "distance: stamp went back by 0.2")) << ::testing::PrintToString(d.reasons);
  // The data clock itself back by 50 s (a looping bag): the stamps start afresh, valid.
  data -= 50.0;
  d = feed(data, data);
  EXPECT_FALSE(has(d, "stamp went back")) << ::testing::PrintToString(d.reasons);
  EXPECT_TRUE(has(d, "held for fault_clear_s")) << "the earlier invalid distance is still held";
  for (int i = 0; i < 100; ++i)
  {
    data += 0.03;
    d = feed(data, data);
  }
  EXPECT_EQ(d.state, "FULL_SPEED");
}

TEST(JointStates, AMalformedJointStateIsRefusedAndNamedWhenTheWatchdogExpires)
{
  Cell c;
  c.start();
  ASSERT_EQ(c.step().state, "FULL_SPEED");
  c.feed_joints = false;
  Decision d;
  std::vector<double> positions = kJointPositions;
  positions[3] = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 10; ++i)
  {
    EXPECT_EQ(c.logic.onJointStates(kJointNames, positions, c.t), "joint 'joint_3' position not finite");
    d = c.step();
  }
  EXPECT_EQ(d.state, "COLLABORATIVE_CAP");
  EXPECT_TRUE(std::any_of(d.reasons.begin(), d.reasons.end(), [](const std::string& r) {
    return r.find("joint states: track_joint, joint_1, joint_2, joint_3, joint_4, joint_5, joint_6: none for") != std::string::npos &&
           r.find("the latest refused: joint 'joint_3' position not finite") != std::string::npos;
  })) << ::testing::PrintToString(d.reasons);
}

TEST(JointStates, SeparatePublishersAreMergedAndEachStoppingIsNamed)
{
  // The robot driver (its 7 joints, every step) and the door PLC (4 doors, every 4th step), as
  // separate messages: no fault. The doors are watched with their own, longer age.
  const std::vector<std::string> robot(kJointNames.begin(), kJointNames.begin() + 7);
  const std::vector<std::string> doors(kJointNames.begin() + 7, kJointNames.end());
  for (int stopping = 0; stopping < 2; ++stopping)
  {
    SafetyConfig config = Cell::instantStart();
    config.required_joints = kJointNames;
    for (const auto& door : doors)
      config.joint_max_age_s[door] = 0.3;
    Cell c(config);
    c.feed_joints = false;
    bool robot_on = true, doors_on = true;
    Decision d;
    auto run = [&](int steps) {
      for (int i = 0; i < steps; ++i)
      {
        if (robot_on)
          EXPECT_EQ(c.logic.onJointStates(robot, std::vector<double>(robot.size(), 0.0), c.t), "");
        if (doors_on && i % 4 == 0)
          EXPECT_EQ(c.logic.onJointStates(doors, std::vector<double>(doors.size(), 0.0), c.t), "");
        d = c.step();
      }
    };
    ASSERT_TRUE(c.logic.onCommand(Command::ActivateCommunication, c.t));
    std::string why;
    ASSERT_TRUE(c.logic.onCommand(Command::StartMotion, c.t, &why)) << why;
    run(60);  // 1.8 s: up to full speed
    EXPECT_EQ(d.state, "FULL_SPEED") << ::testing::PrintToString(d.reasons);
    (stopping == 0 ? robot_on : doors_on) = false;
    run(20);  // 0.6 s
    EXPECT_EQ(d.state, "COLLABORATIVE_CAP") << (stopping == 0 ? "robot" : "doors");
    const std::string expected = stopping == 0 ? "joint states: track_joint, joint_1, joint_2, joint_3, joint_4, joint_5, joint_6: none for"
                                               : "joint states: sliding_door_left, sliding_door_right, hinged_door_left, hinged_door_right: none for";
    EXPECT_TRUE(std::any_of(d.reasons.begin(), d.reasons.end(), [&](const std::string& r) { return r.find(expected) == 0; }))
        << expected << " not in " << ::testing::PrintToString(d.reasons);
    const std::string other = stopping == 0 ? "sliding_door_left" : "track_joint";
    EXPECT_FALSE(std::any_of(d.reasons.begin(), d.reasons.end(), [&](const std::string& r) { return r.find(other) != std::string::npos; }))
        << "only the stopped publisher's joints are named: " << ::testing::PrintToString(d.reasons);
  }
}

TEST(Restart, ALatchedEmergencyStopStaysLatchedOverARestart)
{
  SafetyConfig config = Cell::instantStart();
  config.motion_at_start = true;
  Cell c(config, PersistedState{ true, "emergency-stop button pressed", true });
  EXPECT_TRUE(c.logic.latched());
  Decision d = c.logic.evaluate(c.t);
  EXPECT_EQ(d.state, "EMERGENCY_STOP") << "before any input";
  EXPECT_TRUE(d.reset_needed);
  EXPECT_NE(d.rule.find("latched before the restart"), std::string::npos) << d.rule;
  EXPECT_NE(d.rule.find("emergency-stop button pressed"), std::string::npos) << d.rule;
  d = c.run(2.0);
  EXPECT_EQ(d.state, "EMERGENCY_STOP") << "every input good: still latched";
  EXPECT_EQ(c.logic.latchCause(), d.rule);
  EXPECT_EQ(c.logic.persisted().latch_cause, d.rule) << "saved again as it is, not prefixed twice on the next restart";
  Cell again(config, c.logic.persisted());
  EXPECT_EQ(again.logic.latchCause(), c.logic.latchCause());
  std::string why;
  ASSERT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  EXPECT_FALSE(c.logic.latched());
  EXPECT_EQ(c.step().state, "STOPPED") << "a reset never moves: a start is needed";
  // The same configuration with nothing latched and a clean end moves by itself (motion_at_start).
  Cell clean(config, PersistedState{ false, "", true });
  EXPECT_EQ(clean.run(1.5).state, "FULL_SPEED");
}

TEST(Restart, AResetIsRefusedWhileTheCellIsStillStarting)
{
  SafetyConfig config;  // with the start-up's settle time
  Cell c(config, PersistedState{ true, "x", true });
  c.step();
  std::string why;
  EXPECT_FALSE(c.logic.requestReset(c.t, &why));
  EXPECT_NE(why.find("starting"), std::string::npos) << why;
  c.run(config.start_settle_s + config.fault_clear_s + 0.1);
  EXPECT_TRUE(c.logic.requestReset(c.t, &why)) << why;
}

TEST(Restart, AfterAnUncleanEndTheRobotWaitsForAStartCommand)
{
  SafetyConfig config = Cell::instantStart();
  config.motion_at_start = true;
  Cell c(config, PersistedState{ false, "", false });
  EXPECT_FALSE(c.logic.latched());
  Decision d = c.run(1.5);
  EXPECT_EQ(d.state, "STOPPED") << "motion_at_start ignored";
  EXPECT_NE(d.rule.find("did not end cleanly"), std::string::npos) << d.rule;
  EXPECT_FALSE(d.reset_needed);
  ASSERT_TRUE(c.logic.onCommand(Command::ActivateCommunication, c.t));
  std::string why;
  ASSERT_TRUE(c.logic.onCommand(Command::StartMotion, c.t, &why)) << why;
  EXPECT_EQ(c.step().state, "FULL_SPEED") << "the start command gives the permission";
  // The first start ever (no state file) and a clean end both honour motion_at_start.
  EXPECT_EQ(Cell(config).run(1.5).state, "FULL_SPEED");
  EXPECT_EQ(Cell(config, PersistedState{ false, "", true }).run(1.5).state, "FULL_SPEED");
}

TEST(Restart, TheLatchGoesThroughTheStateFile)
{
  char folder[] = "/tmp/test_safety_logic_XXXXXX";
  ASSERT_NE(::mkdtemp(folder), nullptr);
  const StateFile file(std::string(folder) + "/state");
  EXPECT_FALSE(file.load().has_value()) << "the first start";
  {
    Cell c;
    c.start();
    EXPECT_FALSE(c.logic.latched());
    c.estop = true;
    c.step();
    ASSERT_TRUE(c.logic.latched());
    EXPECT_EQ(c.logic.latchCause(), "emergency-stop button pressed");
    file.save(c.logic.persisted());  // what the nodelet does on the change ... and then it crashes
  }
  const std::optional<PersistedState> loaded = file.load();
  ASSERT_TRUE(loaded.has_value());
  Cell c(Cell::instantStart(), loaded);
  const Decision d = c.step();
  EXPECT_EQ(d.state, "EMERGENCY_STOP");
  EXPECT_EQ(d.rule, "latched before the restart: emergency-stop button pressed");
  std::string why;
  ASSERT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  ASSERT_TRUE(c.logic.onCommand(Command::ActivateCommunication, c.t));
  ASSERT_TRUE(c.logic.onCommand(Command::StartMotion, c.t, &why)) << why;
  EXPECT_NE(c.run(1.5).state, "EMERGENCY_STOP");
  ::unlink(file.path().c_str());
  ::rmdir(folder);
}

TEST(Restart, AnOperatorsStartAtThePanelNeedsNoGestureButNeverOverridesALatch)
{
  SafetyConfig config = Cell::instantStart();
  Cell c(config, PersistedState{ false, "", false });  // after an unclean end: stopped
  EXPECT_EQ(c.run(1.5).state, "STOPPED");
  EXPECT_FALSE(c.logic.communicationActive());
  std::string why;
  EXPECT_TRUE(c.logic.requestStart(c.t, &why)) << why;
  EXPECT_EQ(c.step().state, "FULL_SPEED") << "the panel's start gives the permission without communication";
  // Latched: refused, and still latched after it.
  c.estop = true;
  EXPECT_EQ(c.run(0.3).state, "EMERGENCY_STOP");
  c.estop = false;
  EXPECT_FALSE(c.logic.requestStart(c.t, &why));
  EXPECT_NE(why.find("latched"), std::string::npos) << why;
  EXPECT_EQ(c.step().state, "EMERGENCY_STOP");
  // The reset, then the start.
  c.run(config.fault_clear_s + 0.1);
  ASSERT_TRUE(c.logic.requestReset(c.t, &why)) << why;
  EXPECT_EQ(c.step().state, "STOPPED") << "a reset never gives motion";
  EXPECT_TRUE(c.logic.requestStart(c.t, &why)) << why;
  EXPECT_NE(c.run(1.2).state, "STOPPED");
}

TEST(Restart, AnOperatorsRequestToEnterNeedsNoGestureAndNeverInAnAutomaticPhase)
{
  SafetyConfig config = Cell::instantStart();
  Cell c(config, PersistedState{ false, "", false });
  c.run(1.5);
  ASSERT_FALSE(c.logic.communicationActive());
  std::string why;
  c.logic.setPhase(Phase::AF, c.t);
  c.logic.takeEvents();
  EXPECT_FALSE(c.logic.requestEnter(c.t, &why)) << "AF: nobody may come in";
  EXPECT_EQ(why, "phase AF does not allow a person in the cell");
  EXPECT_FALSE(c.logic.enterRequested());
  std::vector<Event> events = c.logic.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].cause, "enter refused: phase AF does not allow a person in the cell");
  // A collaborative phase: granted without communication (the panel's request is signed).
  c.logic.setPhase(Phase::MF, c.t);
  c.logic.takeEvents();
  why.clear();
  EXPECT_TRUE(c.logic.requestEnter(c.t, &why)) << why;
  EXPECT_TRUE(why.empty());
  EXPECT_TRUE(c.logic.enterRequested());
  EXPECT_TRUE(c.logic.speedLimitRequested());
  events = c.logic.takeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].cause, "enter requested: speed limit on");
  // It lapses when the phase allows nobody in.
  c.logic.setPhase(Phase::AF, c.t);
  EXPECT_FALSE(c.logic.enterRequested());
  c.logic.setPhase(Phase::MF, c.t);
  // It lifts no stop: a latched emergency stop stays latched.
  c.estop = true;
  EXPECT_EQ(c.run(0.3).state, "EMERGENCY_STOP");
  c.estop = false;
  EXPECT_TRUE(c.logic.requestEnter(c.t, &why));
  EXPECT_EQ(c.run(config.fault_clear_s + 0.1).state, "EMERGENCY_STOP");
}

TEST(SafetyLogic, TheFusionsProtectiveDistanceRaisesDMinWhenItIsInForce)
{
  // With separation/use_for_d_min the fusion puts d_min at S_p (e.g. 0.7 m at 250 mm/s): a person
  // at 0.6 m must stop the robot, although the configured d_min (0.05 m) and d_max (0.25 m) alone
  // would give full speed.
  Cell c;
  c.rho = 1.0;  // the fusion's rho beyond S_p (as the configuration must then have it)
  c.distance = 0.6;
  c.start();
  EXPECT_EQ(c.run(0.3).state, "FULL_SPEED") << "without S_p in force";
  c.fused_d_min = 0.7;
  Decision d = c.run(0.3);
  EXPECT_EQ(d.state, "PROTECTIVE_STOP");
  EXPECT_NE(d.rule.find("d_min"), std::string::npos) << d.rule;
  // Back above S_p plus the hysteresis: up again after the dwell (reduced first: d_max is raised
  // to d_min too, so no reduced band is left and it goes on to full speed).
  c.distance = 0.7 + c.config.hysteresis_m + 0.01;
  EXPECT_EQ(c.run(c.config.resume_dwell_s * 2 + c.config.min_stop_s + 0.2).state, "FULL_SPEED");
}

TEST(SafetyLogic, AnAutomaticPhaseIsGrantedOnlyToAClosedEmptyCell)
{
  Cell c;
  c.start();
  c.run(0.5);
  std::string why;
  // A door open: AF refused, the phase unchanged.
  c.logic.setPhase(Phase::QA, c.t);
  c.doors_closed = false;
  c.step();
  EXPECT_FALSE(c.logic.requestPhase(Phase::AF, c.t, &why));
  EXPECT_EQ(why, "a door is open");
  EXPECT_EQ(c.logic.phase(), Phase::QA);
  // A person inside: FP refused.
  c.doors_closed = true;
  c.persons = 1;
  c.step();
  EXPECT_FALSE(c.logic.requestPhase(Phase::FP, c.t, &why));
  EXPECT_EQ(why, "1 person(s) in the cell");
  // The scanners not trusted: refused.
  c.persons = 0;
  c.scanners_ok = false;
  c.step();
  EXPECT_FALSE(c.logic.requestPhase(Phase::AF, c.t, &why));
  EXPECT_EQ(why, "the scanners are not trusted");
  // The cell I/O silent longer than its watchdog: refused.
  c.scanners_ok = true;
  c.feed_cell = false;
  c.run(c.config.cell_io.max_age_s + 0.1);
  EXPECT_FALSE(c.logic.requestPhase(Phase::AF, c.t, &why));
  EXPECT_EQ(why, "the cell I/O is not known");
  c.feed_cell = true;
  c.step();
  // Closed and empty: granted.
  EXPECT_TRUE(c.logic.requestPhase(Phase::AF, c.t, &why)) << why;
  EXPECT_EQ(c.logic.phase(), Phase::AF);
  // Collaborative phases always; Unknown never.
  c.doors_closed = false;
  c.persons = 2;
  c.step();
  EXPECT_TRUE(c.logic.requestPhase(Phase::MF, c.t, &why)) << why;
  EXPECT_FALSE(c.logic.requestPhase(Phase::Unknown, c.t, &why));
}

TEST(SafetyLogic, AStopRequestStopsUntilAStart)
{
  Cell c;
  c.start();
  EXPECT_EQ(c.run(1.5).state, "FULL_SPEED");
  c.logic.requestStop(c.t, "the process layer");
  Decision d = c.step();
  EXPECT_EQ(d.mode, Mode::ProtectiveStop);
  EXPECT_EQ(c.run(2.0).mode, Mode::ProtectiveStop) << "a stop sticks until a start";
  std::string why;
  ASSERT_TRUE(c.logic.requestStart(c.t, &why)) << why;
  EXPECT_EQ(c.run(1.5).state, "FULL_SPEED");
}
