// RAPID moves to the controller's program, the TCP's contact strokes on the part, and the
// simulated part that the programs polish and the QA head measures.
#include <gtest/gtest.h>

#include <cmath>

#include "cell_process/simulated_part.h"
#include "cell_process/toolpath.h"

using namespace cell_process;

namespace
{

rapid::CellMove line(double x, double y, double z, double v, std::optional<double> track = std::nullopt)
{
  rapid::CellMove m;
  m.type = rapid::MoveType::MoveL;
  m.tcp_in_world = Eigen::Translation3d(x, y, z) * Eigen::Quaterniond(0, 1, 0, 0);
  m.tcp_speed_mm_s = v;
  m.track_m = track;
  return m;
}

const std::string kConfigDir = std::string(CELL_PROCESS_SOURCE_DIR) + "/../cell_description/config/process/";

}  // namespace

TEST(ProgramFromMoves, TheTrackCarriesOverAnUnusedAxis)
{
  const auto p = programFromMoves({ line(0.1, 0.5, 1.0, 100, 0.25), line(0.2, 0.5, 1.0, 50), line(0.3, 0.5, 1.0, 50, -0.5) }, 0.0);
  ASSERT_EQ(p.points.size(), 3u);
  EXPECT_DOUBLE_EQ(p.points[0].track_m, 0.25);
  EXPECT_DOUBLE_EQ(p.points[1].track_m, 0.25) << "9E9: the track stays where it was";
  EXPECT_DOUBLE_EQ(p.points[2].track_m, -0.5);
  EXPECT_TRUE(p.points[1].linear);
  EXPECT_DOUBLE_EQ(p.points[1].tcp_speed_mm_s, 50);
  EXPECT_DOUBLE_EQ(programFromMoves({ line(0, 0, 1, 100) }, 0.7).points[0].track_m, 0.7);
}

TEST(ProgramFromMoves, MoveCIsTwoLinesThroughItsCirclePointAndSaysHowFarFromTheArc)
{
  // A half circle of radius 0.1 m: from (0,0) via (0.1,0.1) to (0.2,0).
  rapid::CellMove arc = line(0.2, 0.0, 1.0, 100);
  arc.type = rapid::MoveType::MoveC;
  arc.via_in_world = Eigen::Isometry3d(Eigen::Translation3d(0.1, 0.1, 1.0));
  const auto p = programFromMoves({ line(0.0, 0.0, 1.0, 100), arc }, 0.0);
  ASSERT_EQ(p.points.size(), 3u);
  EXPECT_NEAR((p.points[1].tcp_in_cell.translation() - Eigen::Vector3d(0.1, 0.1, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(p.points[1].linear && p.points[2].linear);
  EXPECT_NEAR(p.points[1].zone_m, 0.0293, 1e-4) << "the circle point is blended within the sagitta, not a stop";
  ASSERT_EQ(p.notes.size(), 1u);
  // Each chord spans 90 deg of a 0.1 m circle: sagitta r (1 - cos 45 deg) = 29.3 mm.
  EXPECT_NE(p.notes[0].find("29.2"), std::string::npos) << p.notes[0];
}

TEST(ProgramFromMoves, MoveAbsJAndATimedMove)
{
  rapid::CellMove j;
  j.type = rapid::MoveType::MoveAbsJ;
  j.joints_rad = { 0.1, 0.2, 0.3, 0.4, 0.5, 0.6 };
  j.track_m = 1.0;
  j.tcp_speed_mm_s = 500;
  rapid::CellMove timed = line(0.3, 0.0, 1.0, 100);
  timed.time_s = 2.0;
  const auto p = programFromMoves({ line(0.1, 0.0, 1.0, 100), timed, j }, 0.0);
  EXPECT_NEAR(p.points[1].tcp_speed_mm_s, 100.0, 1e-9) << "0.2 m in 2 s";
  ASSERT_EQ(p.points[2].axes.size(), 7u);
  EXPECT_DOUBLE_EQ(p.points[2].axes[0], 1.0);
  EXPECT_DOUBLE_EQ(p.points[2].axes[6], 0.6);
  EXPECT_FALSE(p.points[2].linear);
  rapid::CellMove zero = line(0, 0, 1, 0);
  EXPECT_THROW(programFromMoves({ zero }, 0.0), std::invalid_argument);
}

TEST(StrokeRecorder, StrokesAreTheContactStretchesInsideThePart)
{
  PartPlacement placement;
  placement.origin_in_cell = Eigen::Vector3d(-0.2, 0.35, 0.85);
  StrokeRecorder r(placement, 0.4, 0.3, -0.003, 0.003);
  // In contact along y = 0.1 in the part, lifted, then in contact again, then off the part.
  for (double x = 0.0; x <= 0.2 + 1e-9; x += 0.05)
    r.add(Eigen::Vector3d(-0.2 + x, 0.45, 0.851));
  r.add(Eigen::Vector3d(0.0, 0.45, 0.9));  // lifted
  for (double x = 0.2; x <= 0.3 + 1e-9; x += 0.05)
    r.add(Eigen::Vector3d(-0.2 + x, 0.45, 0.849));
  r.add(Eigen::Vector3d(0.5, 0.45, 0.85));   // beyond the part's edge
  r.add(Eigen::Vector3d(0.55, 0.45, 0.85));  // ... a stroke of its own would be off the part
  const auto strokes = r.take();
  ASSERT_EQ(strokes.size(), 2u);
  EXPECT_EQ(strokes[0].size(), 5u);
  EXPECT_NEAR(strokes[0].front().x(), 0.0, 1e-12);
  EXPECT_NEAR(strokes[0].back().x(), 0.2, 1e-12);
  EXPECT_NEAR(strokes[0].front().y(), 0.1, 1e-12);
  EXPECT_EQ(strokes[1].size(), 3u);
  EXPECT_TRUE(r.take().empty());
}

TEST(SimulatedPart, AnAfProgramLowersSaWhereItTouchedAndQaMeasuresIt)
{
  const QaModelConfig model = loadQaModelConfig(kConfigDir + "qa_model.yaml");
  const Thresholds thresholds = loadThresholds(kConfigDir + "thresholds.yaml");
  const PartThresholds& part = thresholds.part("mould_insert_A");
  PartPlacement placement;
  placement.origin_in_cell = Eigen::Vector3d(-0.2, 0.35, 0.85);
  SimulatedPart sim(part, model, placement, 42);
  const int rows = part.geometry.grid_rows, cols = part.geometry.grid_cols;
  const QaMeasurement before = sim.measure(rows, cols);
  ASSERT_EQ(before.patches.size(), static_cast<std::size_t>(rows * cols));
  // AF strokes over the first patch row, 10 mm apart (the pad's radius is larger: no gaps),
  // lifted between strokes.
  ParameterValues af{ { "spindle_speed_rpm", 6000 }, { "feed_mm_s", 40 }, { "contact_force_n", 20 }, { "abrasive_grade", 400 }, { "passes", 1 } };
  ASSERT_GT(model.process.af.footprint_radius_mm, 5.0);
  sim.beginProgram("AF", af);
  const double patch_y = part.geometry.size_y_m / rows;
  for (double y = 0.0; y <= patch_y + 1e-9; y += 0.010)
  {
    for (double x = 0.0; x <= part.geometry.size_x_m + 1e-9; x += 0.002)
      sim.sample(placement.origin_in_cell + Eigen::Vector3d(x, y, 0.0));
    sim.sample(placement.origin_in_cell + Eigen::Vector3d(0.2, y, 0.1));  // lifted off
  }
  const auto outcome = sim.endProgram();
  ASSERT_TRUE(outcome);
  EXPECT_GT(outcome->cells_covered, 0);
  const QaMeasurement after = sim.measure(rows, cols);
  for (int c = 0; c < cols; ++c)
  {
    EXPECT_LT(after.patches[c].sa_um, 0.8 * before.patches[c].sa_um) << "patch (0, " << c << ") was polished";
    // The far row was never touched: the same surface, only the measurement noise differs.
    const std::size_t far = static_cast<std::size_t>((rows - 1) * cols + c);
    EXPECT_NEAR(after.patches[far].sa_um, before.patches[far].sa_um, 0.1 * before.patches[far].sa_um) << "patch " << far;
  }
  // QA and motion-only programs do nothing to the part.
  sim.beginProgram("QA", {});
  sim.sample(placement.origin_in_cell);
  EXPECT_FALSE(sim.endProgram());
  EXPECT_THROW(sim.beginProgram("LP", {}), std::invalid_argument);
  EXPECT_THROW(sim.beginProgram("AF", { { "feed_mm_s", 40 } }), std::invalid_argument);
}
