// The gesture tracker's acceptance on the simulator, a reduced set that runs in about a minute
// (the whole grid and the 2-hour passers-by run: gesture_eval, figures in README).
#include <gtest/gtest.h>

#include "sim_gesture_run.h"

using namespace gesture_tracking;
using namespace gesture_tracking::testing;

namespace
{

double handStateCorrect(const RunReport& r, double up_to_m)
{
  std::size_t right = 0, all = 0;
  for (std::size_t k = 0; k < kBands; ++k)
  {
    if (kBandStart + k * kBandWidth >= up_to_m - 1e-9)
      break;
    const auto& c = r.hand_confusion[k];
    right += c[0][0] + c[1][1];
    all += c[0][0] + c[0][1] + c[0][2] + c[1][0] + c[1][1] + c[1][2];
  }
  return all ? static_cast<double>(right) / all : std::nan("");
}

}  // namespace

TEST(GesturesOnSimulator, RaisedHandsAndElbowsWithin10cmAndHandStatesUpTo2_5m)
{
  struct Case
  {
    human_model::Sex sex;
    double percentile, distance;
    bool sitting;
  };
  const Case cases[] = { { human_model::Sex::Female, 5, 1.5, false },
                         { human_model::Sex::Male, 95, 2.0, true },
                         { human_model::Sex::Male, 50, 2.4, false },
                         { human_model::Sex::Female, 50, 3.4, true } };
  std::uint32_t seed = 40;
  for (const Case& c : cases)
  {
    const RunReport r = runScenario(accuracyScenario(c.sex, c.percentile, c.distance, c.sitting, ++seed));
    SCOPED_TRACE(::testing::Message() << "P" << c.percentile << " at " << c.distance << " m, "
                                    << (c.sitting ? "seated" : "standing"));
    EXPECT_GT(r.matched_person_frames, 0.99 * r.person_frames);
    ASSERT_FALSE(r.raised_hand_error_m.empty());
    EXPECT_GE(fractionBelow(r.raised_hand_error_m, 0.1), 0.9);
    EXPECT_GE(fractionBelow(r.raised_elbow_error_m, 0.1), 0.9);
    if (c.distance <= 2.5)
    {
      EXPECT_GE(handStateCorrect(r, 2.5), 0.95);
    }
    for (human_model::Joint j : { human_model::Joint::Head, human_model::Joint::Neck, human_model::Joint::ShoulderLeft,
                                  human_model::Joint::ShoulderRight, human_model::Joint::SpineMid })
      EXPECT_GE(fractionBelow(r.joint_error_m[static_cast<std::size_t>(j)], 0.1), 0.9) << human_model::jointName(j);
  }
}

TEST(GesturesOnSimulator, TheScriptedCommandsAndNothingElse)
{
  const RunReport r = runScenario(commandScenario(human_model::Sex::Female, 50, 2.0, false, 11));
  const CommandScore s = scoreCommands(r);
  for (const std::string& w : s.wrong)
    ADD_FAILURE() << "wrong command: " << w;
  for (std::size_t i = 0; i < kCommands; ++i)
  {
    EXPECT_EQ(s.reference[i], 1u) << commandName(static_cast<Command>(i));
    EXPECT_EQ(s.matched[i], s.reference[i]) << commandName(static_cast<Command>(i));
  }
  for (double l : s.latency_s)
    EXPECT_LT(l, 0.5);
}

TEST(GesturesOnSimulator, PassersByActivateNothing)
{
  const RunReport r = runScenario(passersByScenario(120.0, 4, 77));
  EXPECT_GT(r.person_frames, 3000u);  // they were in view
  for (const CommandEvent& e : r.tracked)
    ADD_FAILURE() << commandName(e.command) << " at " << e.stamp_s << " s from " << e.camera << "/" << e.person;
}

TEST(GesturesOnSimulator, PassersByCloseTogetherActivateNothing)
{
  // The moments of the 2-hour passers-by run (seed 900) where earlier versions sent an
  // activation: two people standing 0.3-0.46 m apart, one group on the floor grid, the other's
  // head taken for a raised hand; the first two at the side of the right camera's image, their
  // heads out of view. Each frozen for 2.5 s (the activation's hold is 1.5 s).
  const cell_sim::Scenario passers_by = passersByScenario(7200.0, 4, 900);
  for (double at_s : { 1256.5, 3971.2, 1442.2, 4635.0, 6393.7 })
  {
    const RunReport r = runScenario(frozenScenario(passers_by, at_s, 2.5));
    EXPECT_GT(r.person_frames, 100u) << "at " << at_s << " s";  // they were in view
    for (const CommandEvent& e : r.tracked)
      ADD_FAILURE() << "at " << at_s << " s: " << commandName(e.command) << " from " << e.camera << "/" << e.person;
  }
}
