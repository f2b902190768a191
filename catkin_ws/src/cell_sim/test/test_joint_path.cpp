#include <gtest/gtest.h>

#include <cmath>

#include "cell_sim/joint_path.h"

using cell_sim::JointPath;
using cell_sim::JointWaypoint;

TEST(JointPath, VisitsWaypointsAndLoops)
{
  JointPath path({ "a", "b" }, { 1.0, 0.5 }, { { { 0.0, 0.0 }, 1.0 }, { { 1.0, -0.5 }, 0.0 } }, 1.0);
  // Segment time: 1.5 * max(1/1, 0.5/0.5) = 1.5 s each way, plus 1 s dwell at the first waypoint.
  EXPECT_DOUBLE_EQ(path.loopDuration(), 4.0);
  EXPECT_EQ(path.positionsAt(0.5), (std::vector<double>{ 0.0, 0.0 }));
  const auto mid = path.positionsAt(1.0 + 0.75);
  EXPECT_NEAR(mid[0], 0.5, 1e-12);
  EXPECT_NEAR(mid[1], -0.25, 1e-12);
  const auto at_second = path.positionsAt(2.5);
  EXPECT_NEAR(at_second[0], 1.0, 1e-12);
  EXPECT_NEAR(path.positionsAt(4.0 + 0.5)[0], 0.0, 1e-12);  // looped
}

TEST(JointPath, NeverExceedsTheSpeedLimits)
{
  const std::vector<double> limits{ 3.054, 1.0, 6.283 };
  JointPath path({ "j1", "track", "j6" }, limits,
                 { { { 0.0, -1.5, 0.0 }, 0.5 }, { { 2.0, 1.5, -3.0 }, 0.0 }, { { -1.0, 0.0, 1.0 }, 0.2 } }, 0.5);
  const double dt = 1e-4;
  double worst = 0.0;
  for (double t = 0.0; t < path.loopDuration(); t += dt)
  {
    const auto a = path.positionsAt(t);
    const auto b = path.positionsAt(t + dt);
    for (std::size_t j = 0; j < limits.size(); ++j)
      worst = std::max(worst, std::abs(b[j] - a[j]) / dt / limits[j]);
  }
  EXPECT_LE(worst, 0.5 + 1e-3);
  EXPECT_GT(worst, 0.45);  // and the limiting joint really runs near the allowed fraction
}

TEST(JointPath, RejectsBadInput)
{
  EXPECT_THROW(JointPath({ "a" }, { 1.0 }, {}, 1.0), std::invalid_argument);
  EXPECT_THROW(JointPath({ "a" }, { 0.0 }, { { { 0.0 }, 0.0 } }, 1.0), std::invalid_argument);
  EXPECT_THROW(JointPath({ "a" }, { 1.0 }, { { { 0.0, 1.0 }, 0.0 } }, 1.0), std::invalid_argument);
  EXPECT_THROW(JointPath({ "a" }, { 1.0 }, { { { NAN }, 0.0 } }, 1.0), std::invalid_argument);
  EXPECT_THROW(JointPath({ "a" }, { 1.0 }, { { { 0.0 }, 0.0 } }, 1.5), std::invalid_argument);
  EXPECT_THROW(JointPath({ "a" }, { 1.0 }, { { { 0.0 }, -1.0 } }, 1.0), std::invalid_argument);
}
