// The speed override from the safety manager's command, and the watch on the safe I/O image.
#include <gtest/gtest.h>

#include <cmath>

#include "robot_interface/speed_override.h"

using namespace robot_interface;

namespace
{

SpeedCommand run(double scaling, double limit_mm_s = 0.0)
{
  SpeedCommand c;
  c.mode = SpeedCommand::Mode::Run;
  c.scaling = scaling;
  c.speed_limit_active = limit_mm_s > 0.0;
  c.speed_limit_mm_s = limit_mm_s;
  return c;
}

SpeedCommand stop(SpeedCommand::Mode mode = SpeedCommand::Mode::ProtectiveStop)
{
  SpeedCommand c;
  c.mode = mode;
  return c;
}

SafeIOImage io(bool protective = false, bool emergency = false, double limit_mm_s = 0.0)
{
  SafeIOImage i;
  i.protective_stop = protective;
  i.emergency_stop = emergency;
  i.speed_limit_active = limit_mm_s > 0.0;
  i.speed_limit_mm_s = limit_mm_s;
  return i;
}

bool mentions(const OverrideDecision& d, const std::string& what)
{
  for (const auto& f : d.faults)
    if (f.find(what) != std::string::npos)
      return true;
  return false;
}

}  // namespace

TEST(OverrideAdapter, TheRatioIsTheScalingRoundedDownAndZeroForEveryStop)
{
  OverrideAdapter a{ OverrideConfig() };
  EXPECT_EQ(a.ratioFor(run(1.0)), 100);
  EXPECT_EQ(a.ratioFor(run(0.6)), 60);
  EXPECT_EQ(a.ratioFor(run(0.599)), 59) << "never faster than commanded";
  EXPECT_EQ(a.ratioFor(run(1.7)), 100);
  EXPECT_EQ(a.ratioFor(run(-0.2)), 0);
  EXPECT_EQ(a.ratioFor(run(std::nan(""))), 0);
  EXPECT_EQ(a.ratioFor(stop()), 0);
  EXPECT_EQ(a.ratioFor(stop(SpeedCommand::Mode::EmergencyStop)), 0);
  // A cap is SafeMove's; with the programmed speed known it holds on the network side too.
  EXPECT_EQ(a.ratioFor(run(1.0, 250.0)), 100);
  OverrideConfig c;
  c.programmed_speed_mm_s = 400.0;
  EXPECT_EQ(OverrideAdapter(c).ratioFor(run(1.0, 250.0)), 62);  // 250 / 400 = 62.5 %, down
  EXPECT_EQ(OverrideAdapter(c).ratioFor(run(0.5, 250.0)), 50);
  c.max_ratio_percent = 80;
  EXPECT_EQ(OverrideAdapter(c).ratioFor(run(1.0)), 80);
}

TEST(OverrideAdapter, NoCommandOrNoSafeIOMeansZeroAndAFault)
{
  OverrideAdapter a{ OverrideConfig() };
  OverrideDecision d = a.decide(0.0);
  EXPECT_EQ(d.ratio_percent, 0);
  EXPECT_TRUE(mentions(d, "no speed command yet"));
  EXPECT_TRUE(mentions(d, "no safe I/O image yet"));
  a.onCommand(run(0.8), 1.0);
  a.onSafeIO(io(), 1.0);
  d = a.decide(1.05);
  EXPECT_TRUE(d.ok()) << d.faults.front();
  EXPECT_EQ(d.ratio_percent, 80);
  // The command goes stale (0.15 s): 0, whatever it said.
  a.onSafeIO(io(), 1.2);
  d = a.decide(1.2);
  EXPECT_EQ(d.ratio_percent, 0);
  EXPECT_TRUE(mentions(d, "no speed command for 0.200 s"));
  a.onCommand(run(0.8), 1.25);
  EXPECT_EQ(a.decide(1.3).ratio_percent, 80);
  // The safe I/O goes stale (0.2 s): the stops cannot be confirmed.
  a.onCommand(run(0.8), 1.45);
  d = a.decide(1.5);
  EXPECT_EQ(d.ratio_percent, 0);
  EXPECT_TRUE(mentions(d, "safe I/O image 0.300 s old"));
}

TEST(OverrideAdapter, AStopTheSafeIODoesNotShowIsAFaultAfterTheConfirmTime)
{
  OverrideAdapter a{ OverrideConfig() };  // stop_confirm_s 0.1
  a.onCommand(run(1.0), 0.0);
  a.onSafeIO(io(), 0.0);
  a.onCommand(stop(), 0.05);
  a.onSafeIO(io(), 0.1);
  OverrideDecision d = a.decide(0.1);
  EXPECT_TRUE(d.ok()) << "within the PLC's reaction time";
  EXPECT_EQ(d.ratio_percent, 0);
  a.onCommand(stop(), 0.16);
  a.onSafeIO(io(), 0.16);
  d = a.decide(0.16);
  EXPECT_TRUE(mentions(d, "protective stop (Safe Tool Zone) since 0.110 s and the safe I/O does not show it")) << d.faults.size();
  // Shown: no fault.
  a.onSafeIO(io(true), 0.17);
  EXPECT_TRUE(a.decide(0.17).ok());
  // An emergency stop needs Safe Stand Still, a protective stop shown is not enough.
  a.onCommand(stop(SpeedCommand::Mode::EmergencyStop), 0.2);
  a.onSafeIO(io(true), 0.35);
  a.onCommand(stop(SpeedCommand::Mode::EmergencyStop), 0.35);
  EXPECT_TRUE(mentions(a.decide(0.35), "emergency stop (Safe Stand Still) since 0.150 s"));
  a.onSafeIO(io(false, true), 0.36);
  EXPECT_TRUE(a.decide(0.36).ok());
  // Run again: nothing to confirm.
  a.onCommand(run(0.5), 0.4);
  a.onSafeIO(io(), 0.4);
  EXPECT_TRUE(a.decide(0.6 - 0.15).ok());
}

TEST(OverrideAdapter, ACapTheSafeIODoesNotSuperviseIsAFault)
{
  OverrideAdapter a{ OverrideConfig() };
  a.onCommand(run(1.0, 250.0), 0.0);
  a.onSafeIO(io(false, false, 250.0), 0.0);
  a.onCommand(run(1.0, 250.0), 0.12);
  a.onSafeIO(io(false, false, 250.0), 0.12);
  EXPECT_TRUE(a.decide(0.12).ok());
  a.onSafeIO(io(false, false, 400.0), 0.13);  // a higher limit supervised than commanded
  EXPECT_TRUE(mentions(a.decide(0.13), "speed limit of 250"));
  a.onSafeIO(io(), 0.14);
  EXPECT_TRUE(mentions(a.decide(0.14), "speed limit of 250"));
}

TEST(OverrideAdapter, SendsOnChangeOnStopsAndForRefresh)
{
  OverrideConfig c;
  c.min_step_percent = 2;
  c.refresh_s = 1.0;
  OverrideAdapter a(c);
  a.onSafeIO(io(), 0.0);
  a.onCommand(run(0.8), 0.0);
  OverrideDecision d = a.decide(0.0);
  EXPECT_TRUE(d.send) << "nothing sent yet";
  a.onSent(80, true, 0.0);
  a.onCommand(run(0.81), 0.05);
  EXPECT_FALSE(a.decide(0.05).send) << "1 % is below the step";
  a.onCommand(run(0.83), 0.1);
  EXPECT_TRUE(a.decide(0.1).send);
  a.onSent(83, true, 0.1);
  a.onCommand(run(0.01), 0.15);
  d = a.decide(0.15);
  EXPECT_TRUE(d.send);
  a.onSent(1, true, 0.15);
  a.onCommand(stop(), 0.2);
  a.onSafeIO(io(true), 0.2);
  d = a.decide(0.2);
  EXPECT_EQ(d.ratio_percent, 0);
  EXPECT_TRUE(d.send) << "0 is always sent, however small the step";
  a.onSent(0, true, 0.2);
  a.onCommand(stop(), 1.1);
  a.onSafeIO(io(true), 1.1);
  EXPECT_FALSE(a.decide(1.1).send);
  a.onCommand(stop(), 1.2);
  a.onSafeIO(io(true), 1.2);
  EXPECT_TRUE(a.decide(1.2).send) << "refreshed after refresh_s";
  a.onSent(0, false, 1.2);
  EXPECT_TRUE(a.decide(1.21).send) << "not accepted: sent again";
}

TEST(OverrideConfig, BadValuesNameTheField)
{
  OverrideConfig c;
  c.max_ratio_percent = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = OverrideConfig();
  c.command_max_age_s = 0.0;
  try
  {
    c.validate();
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("command_max_age_s"), std::string::npos);
  }
}
