// Fusion over cameras, eq. 10, ISO/TS 15066 S_p, the discontinuity detector, the joint history.
#include <gtest/gtest.h>

#include <cmath>

#include "depth_safety/distance_fusion.h"
#include "depth_safety/joint_history.h"

using namespace depth_safety;

namespace
{

FusionConfig twoCameras()
{
  FusionConfig c;
  c.cameras = { "left", "right" };
  return c;
}

CameraSample sample(double stamp, double distance, double arrival, bool valid = true)
{
  CameraSample s;
  s.stamp_s = stamp;
  s.frame_stamp_s = stamp;
  s.arrival_steady_s = arrival;
  s.valid = valid;
  s.reason = valid ? "" : "no frame";
  s.distance_m = distance;
  return s;
}

}  // namespace

TEST(ProtectiveSeparation, IsTheConstantSpeedFormula)
{
  SeparationConfig c;
  // At rest: v_h (T_R + T_S) + Z_d + Z_r.
  EXPECT_NEAR(protectiveSeparation(c, 0.0), 1.6 * (0.1 + 0.339) + 0.03, 1e-12);
  // At 0.25 m/s: + v_r T_R + v_r T_S / 2.
  EXPECT_NEAR(protectiveSeparation(c, 0.25), 1.6 * 0.439 + 0.25 * 0.1 + 0.25 * 0.339 / 2 + 0.03, 1e-12);
  EXPECT_DOUBLE_EQ(protectiveSeparation(c, NAN), protectiveSeparation(c, 0.0));
  c.human_speed_mps = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(DistanceFusion, MinimumOverWorkingCamerasSaysWhich)
{
  DistanceFusion f(twoCameras());
  f.onHealth(0, true, "", 0.0);
  f.onHealth(1, true, "", 0.0);
  f.onSample(0, sample(1.0, 0.30, 0.0));
  f.onSample(1, sample(1.0, 0.12, 0.0));
  FusedResult r = f.fuse(0.01);
  ASSERT_TRUE(r.valid);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.12);
  EXPECT_EQ(r.camera, 1);
  EXPECT_EQ(r.camera_used, (std::vector<bool>{ true, true }));
  // The right camera turns unhealthy: by default that is a camera-side fault (what only the
  // right camera sees is unwatched); the left camera's minimum is still given for display.
  f.onHealth(1, false, "frame rate 10 Hz", 0.02);
  r = f.fuse(0.03);
  EXPECT_FALSE(r.valid);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.30);
  EXPECT_EQ(r.camera_used, (std::vector<bool>{ true, false }));
  ASSERT_EQ(r.reasons.size(), 2u);
  EXPECT_NE(r.reasons[0].find("frame rate"), std::string::npos);
  EXPECT_NE(r.reasons[1].find("only 1 of 2 cameras"), std::string::npos);
}

TEST(DistanceFusion, WithoutRequireAllCamerasTheWorkingOnesDecide)
{
  FusionConfig c = twoCameras();
  c.require_all_cameras = false;
  DistanceFusion f(c);
  f.onHealth(0, true, "", 0.0);
  f.onHealth(1, false, "frame rate 10 Hz", 0.0);
  f.onSample(0, sample(1.0, 0.30, 0.0));
  f.onSample(1, sample(1.0, 0.12, 0.0));
  const FusedResult r = f.fuse(0.03);
  ASSERT_TRUE(r.valid);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.30) << "the unhealthy camera's nearer value is not used";
  EXPECT_EQ(r.camera, 0);
  EXPECT_EQ(r.camera_used, (std::vector<bool>{ true, false }));
  ASSERT_FALSE(r.reasons.empty());
  EXPECT_NE(r.reasons[0].find("frame rate"), std::string::npos);
}

TEST(DistanceFusion, NothingUsableIsInvalidNeverClear)
{
  DistanceFusion f(twoCameras());
  FusedResult r = f.fuse(0.0);
  EXPECT_FALSE(r.valid) << "no health, no samples";
  EXPECT_TRUE(std::isnan(r.distance_m));
  f.onHealth(0, true, "", 0.0);
  f.onHealth(1, true, "", 0.0);
  f.onSample(0, sample(1.0, INFINITY, 0.0));
  f.onSample(1, sample(1.0, INFINITY, 0.0, false));
  r = f.fuse(0.05);
  EXPECT_FALSE(r.valid) << "the right camera's sample is not valid";
  f.onSample(1, sample(1.0, INFINITY, 0.0));
  r = f.fuse(0.05);
  ASSERT_TRUE(r.valid) << "both cameras see nothing within rho: that is a valid answer";
  EXPECT_TRUE(std::isinf(r.distance_m));
  EXPECT_EQ(r.camera, -1);
  // Stale sample (steady time) and stale health.
  r = f.fuse(0.2);
  EXPECT_FALSE(r.valid);
  f.onSample(0, sample(1.2, 0.4, 0.6));
  r = f.fuse(0.61);
  EXPECT_FALSE(r.valid) << "health 0.61 s old";
}

TEST(DistanceFusion, DiscontinuityIsFlaggedAndTheStricterValueKept)
{
  DistanceFusion f(twoCameras());
  f.onHealth(0, true, "", 0.0);
  f.onHealth(1, true, "", 0.0);
  double t = 1.0;
  for (int i = 0; i < 10; ++i, t += 1.0 / 30)
  {
    f.onSample(0, sample(t, 0.40 - 0.01 * i, 0.0));  // 0.3 m/s approach: plausible
    f.onSample(1, sample(t, INFINITY, 0.0));
  }
  FusedResult r = f.fuse(0.0);
  EXPECT_FALSE(r.discontinuity);
  // The left distance jumps from 0.31 to 0.02 in one frame (8.7 m/s).
  f.onSample(0, sample(t, 0.02, 0.0));
  r = f.fuse(0.0);
  EXPECT_TRUE(r.discontinuity);
  EXPECT_NE(r.discontinuity_reason.find("left"), std::string::npos);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.02) << "the stricter value stays";
  // Held for hold_s of data time, then cleared.
  f.onSample(0, sample(t + 0.5, 0.03, 0.0));
  EXPECT_TRUE(f.fuse(0.0).discontinuity);
  f.onSample(0, sample(t + 1.2, 0.04, 0.0));
  EXPECT_FALSE(f.fuse(0.0).discontinuity);
}

TEST(DiscontinuityDetector, EnteringTheRegionAtItsBoundaryIsNoJump)
{
  DiscontinuityDetector d(DiscontinuityConfig(), 0.5);
  EXPECT_FALSE(d.update(0.0, INFINITY));
  EXPECT_FALSE(d.update(0.033, 0.45)) << "from rho to 0.45";
  EXPECT_FALSE(d.update(0.066, 0.35));
  EXPECT_FALSE(d.update(0.1, 0.25));
  EXPECT_TRUE(d.update(0.133, INFINITY)) << "0.25 -> nothing within rho (0.5) in one frame: 0.25 m > 4 m/s * 33 ms + 0.1 m";
  d.reset();
  EXPECT_FALSE(d.update(0.0, INFINITY));
  EXPECT_TRUE(d.update(0.033, 0.05)) << "appearing 5 cm from the robot";
  EXPECT_FALSE(d.update(-1.0, 0.05)) << "time going backwards restarts";
}

TEST(DiscontinuityDetector, ThePersonSteppingBetweenCameraAndRobotIsTheOcclusionRuleNotAFault)
{
  // A person walks into the camera's view of the robot: the closest obstacle point jumps from
  // their body's edge (0.45 m from the robot) onto the robot's side of their shadow (0.30 m),
  // 0.6 m behind their surface as the camera sees it. Results 4 ms apart (joint states at 250 Hz):
  // 0.15 m in 4 ms > 4 m/s * 4 ms + 0.1 m.
  DiscontinuityDetector d(DiscontinuityConfig(), 0.5);
  EXPECT_FALSE(d.update(1.000, 0.45));
  EXPECT_FALSE(d.update(1.004, 0.30, 0.6)) << "into the occlusion";
  EXPECT_FALSE(d.update(1.008, 0.29, 0.6));
  EXPECT_FALSE(d.update(1.012, 0.45)) << "out of it";
  EXPECT_EQ(d.occlusionJumps(), 2u);
  // The same drop with the obstacle point taken only 5 cm behind the measured surface: a
  // mis-filtered robot surface (a moved camera), flagged.
  EXPECT_FALSE(d.update(1.016, 0.45));
  EXPECT_TRUE(d.update(1.020, 0.30, 0.05));
  d.reset();
  // An occluded sample does not excuse a jump the other way: down from an occluded 0.45 to a
  // 0.30 that is not occluded, or up into an occluded sample from one that was not.
  EXPECT_FALSE(d.update(2.000, 0.45, 0.6));
  EXPECT_TRUE(d.update(2.004, 0.30));
  d.reset();
  EXPECT_FALSE(d.update(3.000, 0.10));
  EXPECT_TRUE(d.update(3.004, 0.30, 0.6));
  EXPECT_EQ(d.occlusionJumps(), 2u);
}

TEST(DiscontinuityDetector, ANewFramesResultIsJudgedOverTheTimeSinceTheLastFrame)
{
  // Joint-state results of the frame of 0.967 s at 1.000 and 1.005 s (0.30 m); then the new
  // frame's result, stamped 1.000 s: the person moved for the 33 ms between the frames, so 0.13 m
  // (4 m/s * 33 ms + 0.1 m = 0.233 m allowed) is no jump, though its stamp is 5 ms from the last.
  DiscontinuityDetector d(DiscontinuityConfig(), 0.5);
  EXPECT_FALSE(d.update(1.000, 0.30, 0.0, 0.967));
  EXPECT_FALSE(d.update(1.005, 0.30, 0.0, 0.967));
  EXPECT_FALSE(d.update(1.000, 0.17, 0.0, 1.000));
  // The same drop between two results of one frame is one (0.13 m in 5 ms).
  EXPECT_FALSE(d.update(1.005, 0.17, 0.0, 1.000));
  EXPECT_TRUE(d.update(1.010, 0.04, 0.0, 1.000));
  d.reset();
  // A knocked camera: 0.49 m between two frames 33 ms apart is still one.
  EXPECT_FALSE(d.update(2.000, 0.50, 0.0, 2.000));
  EXPECT_TRUE(d.update(2.033, 0.01, 0.0, 2.033));
}

TEST(DistanceFusion, OcclusionDepthOfASampleReachesItsCamerasDetector)
{
  DistanceFusion f(twoCameras());
  f.onHealth(0, true, "", 0.0);
  f.onHealth(1, true, "", 0.0);
  f.onSample(0, sample(1.0, 0.45, 0.0));
  f.onSample(1, sample(1.0, INFINITY, 0.0));
  CameraSample s = sample(1.004, 0.30, 0.0);
  s.occlusion_depth_m = 0.6;
  f.onSample(0, s);
  EXPECT_FALSE(f.fuse(0.0).discontinuity);
  EXPECT_EQ(f.occlusionJumps(0), 1u);
  EXPECT_EQ(f.occlusionJumps(1), 0u);
  DiscontinuityConfig bad;
  bad.occlusion_margin_m = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(DiscontinuityDetector, FrameResultsArrivingAfterNewerJointStatesStillCount)
{
  // Joint-state results at 3.000 and 3.005 s (nothing within rho), then the frame of 3.001 s,
  // processed meanwhile, says 0.026 m: the calibration fault of a knocked camera.
  DiscontinuityDetector d(DiscontinuityConfig(), 0.5);
  EXPECT_FALSE(d.update(3.000, INFINITY));
  EXPECT_FALSE(d.update(3.005, INFINITY));
  EXPECT_TRUE(d.update(3.001, 0.026));
  EXPECT_TRUE(d.flagged(3.010));
}

TEST(FusionConfig, RejectsBadValuesNamingThem)
{
  FusionConfig c = twoCameras();
  c.rho_m = 0.0;
  try
  {
    c.validate();
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("rho_m"), std::string::npos);
  }
  c = twoCameras();
  c.cameras = { "a", "a" };
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = twoCameras();
  c.max_sample_age_s = 0.0;
  EXPECT_THROW(DistanceFusion f(c), std::invalid_argument);
}

TEST(DistanceFusion, ProtectiveDistanceIsAlwaysComputed)
{
  FusionConfig c = twoCameras();
  c.rho_m = 1.0;
  DistanceFusion f(c);
  f.onRobotSpeed(0.25);
  EXPECT_DOUBLE_EQ(f.fuse(0.0).protective_distance_m, protectiveSeparation(c.separation, 0.25)) << "at the robot's speed";
}

TEST(JointHistory, InterpolatesAndRefusesWhatItCannotKnow)
{
  JointHistory h;
  EXPECT_THROW(h.at(0.0, 0.1), std::runtime_error);
  h.add({ 1.0, { "a", "b" }, { 0.0, 1.0 } });
  h.add({ 1.1, { "a", "b" }, { 1.0, 1.0 } });
  EXPECT_NEAR(h.at(1.025, 0.0).at("a"), 0.25, 1e-12);
  EXPECT_NEAR(h.at(1.11, 0.02).at("a"), 1.0, 1e-12);
  EXPECT_THROW(h.at(1.2, 0.02), std::runtime_error);
  EXPECT_THROW(h.at(0.9, 0.02), std::runtime_error);
  EXPECT_THROW(h.add({ 1.2, { "a" }, { 0.0, 1.0 } }), std::invalid_argument);
  h.add({ 0.5, { "a", "b" }, { 7.0, 2.0 } });  // time went backwards (a looping bag)
  EXPECT_NEAR(h.at(0.5, 0.0).at("a"), 7.0, 1e-12);
}

TEST(JointHistory, SeparatePublishersAreMergedPerJointWithTheirOwnStamps)
{
  // The robot driver at 200 Hz, the door PLC at 10 Hz, stamps interleaved.
  JointHistory h;
  h.setMaxHold({ { "door", 0.15 } });
  for (int i = 0; i <= 40; ++i)
  {
    const double t = 1.0 + 0.005 * i;
    h.add({ t, { "j1" }, { t } });
    if (i % 20 == 0)
      h.add({ t - 0.002, { "door" }, { 0.1 * i } });  // stamped a little earlier than the robot's newest
  }
  // j1 interpolated on its own series; the door (newest at 1.198) held, never "closed".
  const auto q = h.at(1.1975, 0.02);
  EXPECT_NEAR(q.at("j1"), 1.1975, 1e-12);
  EXPECT_NEAR(q.at("door"), 2.0 + 2.0 * 0.0995 / 0.1, 1e-9) << "interpolated between its own two samples at 1.098 and 1.198";
  EXPECT_NEAR(h.at(1.21, 0.02).at("door"), 4.0, 1e-12) << "held within its own 0.15 s";
  EXPECT_NEAR(h.heldAt(1.2, 0.0).at("door"), 4.0, 1e-12);
  // The PLC stops: past its hold the door is named, the robot (still coming) is not.
  h.add({ 1.35, { "j1" }, { 1.35 } });
  try
  {
    h.at(1.35, 0.02);
    FAIL() << "a door 0.152 s old was given";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_EQ(std::string(e.what()), "joint states: door: the newest state is older than the instant by more than 0.15 s") << e.what();
  }
  // The robot driver stops too: both named, each with its own limit.
  try
  {
    h.at(1.40, 0.02);
    FAIL();
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("door: the newest state is older than the instant by more than 0.15 s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("j1: the newest state is older than the instant by more than 0.02 s"), std::string::npos) << e.what();
  }
  EXPECT_EQ(h.missing({ "j1", "door", "hinge" }), "joint states: no hinge yet");
  EXPECT_TRUE(h.settledAt(1.29)) << "every joint's next state is due after it";
  EXPECT_FALSE(h.settledAt(1.35)) << "the door's next state, due at 1.298, may still come";
}

TEST(JointHistory, HeldAtDependsOnlyOnEarlierSamplesAndSaysWhenItIsFinal)
{
  JointHistory h;
  EXPECT_THROW(h.heldAt(1.0, 0.1), std::runtime_error);
  EXPECT_FALSE(h.settledAt(1.0));
  h.add({ 1.000, { "a" }, { 0.0 } });
  h.add({ 1.005, { "a" }, { 1.0 } });
  // The next sample is due at 1.010: 1.008 is settled, 1.012 is not.
  EXPECT_TRUE(h.settledAt(1.008));
  EXPECT_FALSE(h.settledAt(1.012));
  EXPECT_NEAR(h.heldAt(1.008, 0.02).at("a"), 1.0, 1e-12);
  h.add({ 1.010, { "a" }, { 2.0 } });
  EXPECT_NEAR(h.heldAt(1.008, 0.02).at("a"), 1.0, 1e-12) << "a later sample must not change it";
  EXPECT_NEAR(h.at(1.0075, 0.02).at("a"), 1.5, 1e-12) << "unlike interpolation";
  EXPECT_NEAR(h.heldAt(1.005, 0.0).at("a"), 1.0, 1e-12) << "a sample at the instant itself counts";
  EXPECT_TRUE(h.settledAt(1.010));
  EXPECT_THROW(h.heldAt(1.2, 0.02), std::runtime_error);
  EXPECT_THROW(h.heldAt(0.9, 0.02), std::runtime_error);
}
