// The scanner core on synthetic input: geometry, scans, reference, clusters and persons, zone
// banks, the configuration, and the evaluation's fault handling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "scanner_zones/scanner_zones.h"

using namespace scanner_zones;

namespace
{

// A cabin 4 x 3 m with one wall segment inside at x = 1.5, and a "robot" (a box on a prismatic
// track along x) 0.4 x 0.4 m crossing the scan plane at 0.5 m.
const char* kUrdf = R"(<robot name="mini">
  <link name="cell"/>
  <link name="wall"><collision><origin xyz="1.5 0 0.5"/><geometry><box size="0.1 1.0 1.0"/></geometry></collision></link>
  <joint name="cell_to_wall" type="fixed"><parent link="cell"/><child link="wall"/></joint>
  <link name="carriage"><collision><origin xyz="0 -1.0 0.5"/><geometry><box size="0.4 0.4 1.0"/></geometry></collision></link>
  <joint name="track" type="prismatic"><parent link="cell"/><child link="carriage"/><axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>
</robot>)";

const char* kConfig = R"(
scanners: [s1]
reference: {tolerance_m: 0.05, resolution_m: 0.01, min_xy: [-3, -2], max_xy: [3, 2]}
cabin: [[-2, -1.5], [2, -1.5], [2, 1.5], [-2, 1.5]]
banks:
  - name: automatic
    phases: [AF, FP]
    protective: cabin
  - name: collaborative
    protective: [[-2, -1.5], [2, -1.5], [2, -0.5], [-2, -0.5]]
    warnings:
      - {name: near_robot, polygon: [[-2, -1.5], [2, -1.5], [2, 0.0], [-2, 0.0]]}
)";

ScannerConfig scanner()
{
  ScannerConfig s;
  s.name = "s1";
  s.angle_min_rad = -M_PI;
  s.angle_increment_rad = 2.0 * M_PI / 720.0;
  s.beams = 720;
  s.range_min_m = 0.05;
  s.range_max_m = 8.0;
  return s;
}

// Ranges of a scanner at `origin` (plane height) that sees circles (legs) of radius r and
// nothing else within range (the rest: +inf).
std::vector<float> scanOf(const ScannerConfig& s, const Eigen::Vector2d& origin, const std::vector<Eigen::Vector3d>& circles)
{
  static int calls = 0;  // a little noise, so that no two scans are identical (a frozen scanner)
  const float noise = 1e-4f * static_cast<float>(++calls % 7);
  std::vector<float> ranges(s.beams, std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < s.beams; ++i)
  {
    const double a = s.angle_min_rad + s.angle_increment_rad * static_cast<double>(i);
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    for (const auto& c : circles)
    {
      const Eigen::Vector2d oc = c.head<2>() - origin;
      const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - c.z() * c.z());
      if (disc >= 0 && b - std::sqrt(disc) > 0)
        ranges[i] = std::min(ranges[i], static_cast<float>(b - std::sqrt(disc)) + noise);
    }
  }
  return ranges;
}

struct Mini
{
  cell_model::CellModel model = cell_model::CellModel::fromString(kUrdf);
  cell_model::RobotParts robot{ model, { "carriage" }, {}, "carriage" };
  ScannerZonesConfig config = parseScannerZonesConfig(kConfig);
  Eigen::Isometry3d pose = Eigen::Isometry3d(Eigen::Translation3d(-1.9, 1.4, 0.5));
};

}  // namespace

TEST(Geometry, RegionsHullsAndBadPolygons)
{
  const Region square(Polygon{ { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } });
  EXPECT_TRUE(square.contains({ 0.5, 0.5 }));
  EXPECT_TRUE(square.contains({ 1.0, 0.5 })) << "the border counts";
  EXPECT_FALSE(square.contains({ 1.5, 0.5 }));
  EXPECT_NEAR(square.distanceTo({ 2.0, 0.5 }), 1.0, 1e-12);
  EXPECT_EQ(square.distanceTo({ 0.5, 0.5 }), 0.0);
  EXPECT_FALSE(Region().contains({ 0, 0 }));
  const Polygon hull = convexHull({ { 0, 0 }, { 2, 0 }, { 1, 1 }, { 2, 2 }, { 0, 2 }, { 1, 0.5 } });
  EXPECT_EQ(hull.size(), 4u);
  EXPECT_THROW(validatePolygon({ { 0, 0 }, { 1, 0 } }, "z"), std::invalid_argument);
  EXPECT_THROW(validatePolygon({ { 0, 0 }, { 1, 1 }, { 1, 0 }, { 0, 1 } }, "bow tie"), std::invalid_argument);
  EXPECT_THROW(validatePolygon({ { 0, 0 }, { 1, 0 }, { NAN, 1 } }, "nan"), std::invalid_argument);
}

TEST(Geometry, TheHullHoldsEveryPointAndIsMadeOfThem)
{
  // The hull is hand-written (for speed); boost::geometry's covered_by is the reference here.
  std::srand(5);
  for (int trial = 0; trial < 200; ++trial)
  {
    std::vector<Eigen::Vector2d> points;
    const int n = 3 + std::rand() % 60;
    for (int i = 0; i < n; ++i)
      points.emplace_back(std::rand() % 1000 / 100.0, std::rand() % 1000 / 100.0);  // on a grid: collinear and repeated points too
    const Polygon hull = convexHull(points);
    if (hull.size() < 3)
      continue;  // all collinear
    const Region region(hull);
    for (const auto& p : points)
      ASSERT_TRUE(region.contains(p)) << "trial " << trial;
    for (std::size_t i = 0; i < hull.size(); ++i)
    {
      ASSERT_TRUE(std::find(points.begin(), points.end(), hull[i]) != points.end());
      const Eigen::Vector2d a = hull[i], b = hull[(i + 1) % hull.size()], c = hull[(i + 2) % hull.size()];
      ASSERT_GT((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x(), 0.0) << "strictly convex, counter-clockwise";
    }
  }
}

TEST(ScanPoints, LayoutRep117SpecialValuesAndThePose)
{
  const ScannerConfig s = scanner();
  EXPECT_EQ(checkLayout(s, { s.angle_min_rad, s.angle_increment_rad, 720 }), "");
  EXPECT_NE(checkLayout(s, { s.angle_min_rad, s.angle_increment_rad, 719 }).find("719 beams"), std::string::npos);
  EXPECT_NE(checkLayout(s, { 0.0, s.angle_increment_rad, 720 }).find("starts at"), std::string::npos);
  EXPECT_NE(checkLayout(s, { s.angle_min_rad, 0.01, 720 }).find("step"), std::string::npos);
  std::vector<float> r(720, std::numeric_limits<float>::infinity());
  r[0] = std::numeric_limits<float>::quiet_NaN();
  r[1] = -std::numeric_limits<float>::infinity();
  r[2] = 0.01f;
  r[360] = 2.0f;  // angle 0: straight ahead
  r[3] = 9.0f;    // beyond range_max
  const Eigen::Isometry3d pose = Eigen::Translation3d(1, 2, 0.5) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  const ScanPoints p = scanPoints(s, r, pose);
  EXPECT_EQ(p.invalid, 1u);
  EXPECT_EQ(p.too_close, 2u);
  EXPECT_EQ(p.no_return, 716u);
  ASSERT_EQ(p.points.size(), 3u);
  EXPECT_NEAR((p.points[2] - Eigen::Vector2d(1, 4)).norm(), 0.0, 1e-9) << "2 m ahead of a scanner turned to +y";
  EXPECT_NEAR((p.points[0] - Eigen::Vector2d(1, 2)).norm(), 0.05, 1e-9) << "too close reads as range_min";
}

TEST(Detection, ClustersNarrowerThanTheCapabilityAreDroppedLegsArePaired)
{
  DetectionConfig c;
  std::vector<Eigen::Vector2d> points;
  auto arc = [&](Eigen::Vector2d centre, double radius, int n) {
    for (int i = 0; i < n; ++i)
    {
      const double a = M_PI * (0.1 + 0.8 * i / (n - 1));
      points.push_back(centre + radius * Eigen::Vector2d(std::cos(a), -std::sin(a)));
    }
  };
  arc({ 0.0, 0.0 }, 0.06, 8);   // a leg, 0.12 m
  arc({ 0.3, 0.0 }, 0.06, 8);   // the other leg
  arc({ 2.0, 0.0 }, 0.015, 6);  // 3 cm: below the detection capability
  arc({ -1.5, 1.0 }, 0.06, 8);  // a lone leg, another person
  points.push_back({ 5.0, 5.0 });  // a single stray point
  const auto clusters = clusterPoints(points, c);
  ASSERT_EQ(clusters.size(), 3u);
  for (const auto& cl : clusters)
    EXPECT_GE(cl.width_m, c.min_width_m);
  const auto persons = pairLegs(clusters, c);
  ASSERT_EQ(persons.size(), 2u);
  EXPECT_EQ(persons[0].clusters.size(), 2u);
  EXPECT_NEAR(persons[0].position.x(), 0.15, 0.01);
  EXPECT_EQ(persons[1].clusters.size(), 1u);
  EXPECT_NEAR(persons[1].position.x(), -1.5, 0.05);
  EXPECT_TRUE(clusterPoints({}, c).empty());
}

TEST(Zones, TheFirstBankThatAppliesIsActive)
{
  const ScannerZonesConfig c = parseScannerZonesConfig(kConfig);
  EXPECT_EQ(c.zones.select(false, "AF")->name, "automatic");
  EXPECT_EQ(c.zones.select(true, "QA")->name, "collaborative");
  EXPECT_EQ(c.zones.select(false, "")->name, "collaborative") << "no phase condition: also an unknown phase";
  ZoneConfig only_closed = c.zones;
  only_closed.banks.resize(1);
  only_closed.banks[0].phases.clear();
  only_closed.banks[0].doors = ZoneBank::Doors::Closed;
  EXPECT_EQ(only_closed.select(true, "SO"), nullptr);
}

TEST(Config, ABadConfigurationNamesTheKey)
{
  auto error = [](const std::string& yaml) {
    try
    {
      parseScannerZonesConfig(yaml);
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string base = kConfig;
  EXPECT_NE(error(base + "bogus: 1\n").find("bogus: unknown key"), std::string::npos);
  EXPECT_NE(error("scanners: [s1]\nbanks: []\ncabin: [[0,0],[1,0],[1,1]]\n").find("banks"), std::string::npos);
  EXPECT_NE(error("scanners: [s1]\ncabin: [[0,0],[1,0]]\nbanks: []\n").find("cabin"), std::string::npos);
  EXPECT_NE(error("scanners: [s1]\ncabin: cabin\nbanks: [{name: a, protective: cabin, doors: ajar}]\n").find("cabin"),
            std::string::npos);
  EXPECT_NE(error("scanners: [s1]\ncabin: [[0,0],[1,0],[1,1]]\nbanks: [{name: a, protective: cabin, doors: ajar}]\n").find(
                "banks[0].doors"),
            std::string::npos);
  EXPECT_NE(error("scanners: [s1]\ncabin: [[0,0],[1,0],[1,1]]\nbanks: [{name: a, protective: cabin, phases: [XX]}]\n").find(
                "banks[0].phases"),
            std::string::npos);
  EXPECT_NE(error(base + "detection: {min_width_m: -1}\n").find("min_width_m"), std::string::npos);
  EXPECT_NE(error(base + "health: {min_rate_hz: 0}\n").find("min_rate_hz"), std::string::npos);
}

TEST(CellReference, TheDescriptionCutAtTheScanPlaneFollowsTheJoints)
{
  Mini m;
  ReferenceConfig rc = m.config.reference;
  CellReference ref(m.model, m.robot, rc);
  EXPECT_TRUE(ref.isReference({ 1.5, 0.2 })) << "inside the wall";
  EXPECT_TRUE(ref.isReference({ 1.58, 0.2 })) << "on its face, within the tolerance";
  EXPECT_FALSE(ref.isReference({ 1.75, 0.2 }));
  EXPECT_FALSE(ref.isReference({ 10.0, 0.0 })) << "outside the raster";
  EXPECT_THROW(ref.update({}, ""), cell_model::ModelError) << "the track's position is missing";
  ref.update({ { "track", 0.0 } }, "");
  // The scanners see surfaces: the faces of the carriage's box (half-size 0.2 m), grown by the
  // tolerance, are reference.
  EXPECT_TRUE(ref.isReference({ 0.2, -1.0 }));
  EXPECT_TRUE(ref.isReference({ 0.24, -1.1 }));
  EXPECT_TRUE(ref.isReference({ 0.0, -0.78 }));
  EXPECT_FALSE(ref.isReference({ 0.3, -1.0 }));
  EXPECT_FALSE(ref.isReference({ 1.2, -1.0 }));
  ref.update({ { "track", 1.0 } }, "");
  EXPECT_FALSE(ref.isReference({ 0.2, -1.0 })) << "the carriage moved on";
  EXPECT_TRUE(ref.isReference({ 1.2, -1.0 }));
  const Region footprint(ref.robotFootprint());
  EXPECT_TRUE(footprint.contains({ 1.0, -1.0 }));
  EXPECT_NEAR(footprint.distanceTo({ 1.0, 0.0 }), 0.8, 1e-6);
}

TEST(CellReference, ADescriptionWhoseRootIsNotTheCellIsPlacedByItsRootPose)
{
  // The same cell, described as a stock support package would: its root `base` sits 0.7 m along
  // x and 0.4 m along y of the cell, turned by 90 degrees, and the geometry is given relative to
  // it. With the root's pose (the TF from cell to base) the cut must be the cell's, as above.
  const char* kMoved = R"(<?xml version="1.0"?>
<robot name="moved">
  <link name="base"/>
  <link name="wall"><collision><origin xyz="-0.4 -0.8 0.5"/><geometry><box size="1.0 0.1 1.0"/></geometry></collision></link>
  <joint name="base_to_wall" type="fixed"><parent link="base"/><child link="wall"/></joint>
  <link name="carriage"><collision><origin xyz="-1.4 0.7 0.5"/><geometry><box size="0.4 0.4 1.0"/></geometry></collision></link>
  <joint name="track" type="prismatic"><parent link="base"/><child link="carriage"/><axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>
</robot>)";
  const cell_model::CellModel model = cell_model::CellModel::fromString(kMoved);
  ASSERT_EQ(model.rootLink(), "base");
  const cell_model::RobotParts robot{ model, { "carriage" }, {}, "carriage" };
  Mini m;
  CellReference ref(model, robot, m.config.reference);
  const Eigen::Isometry3d cell_T_base = Eigen::Translation3d(0.7, 0.4, 0.0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(ref.isReference({ 1.5, 0.2 })) << "unplaced, the wall is elsewhere";
  ref.setRootPose(cell_T_base);
  EXPECT_TRUE(ref.isReference({ 1.5, 0.2 })) << "inside the wall";
  EXPECT_TRUE(ref.isReference({ 1.58, 0.2 }));
  EXPECT_FALSE(ref.isReference({ 1.75, 0.2 }));
  ref.update({ { "track", 1.0 } }, "");
  EXPECT_FALSE(ref.isReference({ 0.2, -1.0 }));
  EXPECT_TRUE(ref.isReference({ 1.2, -1.0 })) << "the carriage, moved along the cell's x";
  const Region footprint(ref.robotFootprint());
  EXPECT_TRUE(footprint.contains({ 1.0, -1.0 }));
  EXPECT_NEAR(footprint.distanceTo({ 1.0, 0.0 }), 0.8, 1e-6);
}

TEST(ScannerZones, APersonInTheCabinAndEveryFaultSaysNotOk)
{
  Mini m;
  const ScannerConfig s = scanner();
  ScannerZones zones(m.model, m.robot, m.config, { s });
  double t = 1000.0, now = 5.0;
  EXPECT_FALSE(zones.evaluate(now).ok) << "nothing yet";
  zones.setCellState(false, "");
  auto feed = [&](const std::vector<Eigen::Vector3d>& legs) {
    zones.onJoints({ { "track", 0.0 } }, "", now);
    zones.onScan(0, t, now, { s.angle_min_rad, s.angle_increment_rad, s.beams }, scanOf(s, { -1.9, 1.4 }, legs), m.pose);
    t += 0.03;
    now += 0.03;
  };
  // Empty (only the wall far away is not even in view of this scan model): ok, nobody.
  for (int i = 0; i < 3; ++i)
    feed({ { 0.0, 0.0, 0.0 } });
  Evaluation e = zones.evaluate(now);
  EXPECT_FALSE(e.ok) << "every beam +inf: no beam hit anything";
  // Two legs near the robot and a far "wall" post so that beams hit.
  const std::vector<Eigen::Vector3d> scene{ { 0.0, -0.6, 0.06 }, { 0.25, -0.6, 0.06 }, { -1.0, -1.0, 0.3 } };
  for (int i = 0; i < 3; ++i)
    feed(scene);
  e = zones.evaluate(now);
  EXPECT_TRUE(e.ok) << (e.reasons.empty() ? "" : e.reasons[0]);
  EXPECT_EQ(e.bank, "collaborative");
  ASSERT_EQ(e.persons.size(), 2u) << "the legs, and the post (an object: an intruder too)";
  const PersonReport& legs = e.persons[0].track.person.clusters.size() == 2 ? e.persons[0] : e.persons[1];
  EXPECT_TRUE(legs.inside_cabin);
  EXPECT_TRUE(legs.in_protective_zone) << "the leg points reach y = -0.54 ... -0.66: inside y <= -0.5";
  // d_0 to the carriage's footprint (top edge y = -0.8): the legs' nearest side (y = -0.66) is
  // hidden from this scanner, so between 0.14 m and the far side of the visible arc.
  EXPECT_GT(legs.robot_distance_m, 0.6 - 0.06 - 0.2 - 0.2 - 1e-6);
  EXPECT_LT(legs.robot_distance_m, 0.6 + 0.06 - 0.2 - 0.2);
  EXPECT_EQ(e.persons_in_cabin, 2u);
  ASSERT_EQ(e.warning_intruded.size(), 1u);
  EXPECT_TRUE(e.warning_intruded[0]);
  EXPECT_TRUE(e.protective_intruded);

  // Faults: a wrong beam count; no pose; stale; time backwards; joint states gone.
  zones.onScan(0, t, now, { s.angle_min_rad, s.angle_increment_rad, 700 }, std::vector<float>(700, 1.0f), m.pose);
  e = zones.evaluate(now);
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reasons[0].find("700 beams"), std::string::npos) << e.reasons[0];
  EXPECT_EQ(e.persons.size(), 2u) << "the malformed scan's points are not used; the persons seen before stay";
  feed(scene);
  feed(scene);
  EXPECT_TRUE(zones.evaluate(now).ok);
  zones.onScan(0, t, now, { s.angle_min_rad, s.angle_increment_rad, s.beams }, scanOf(s, { -1.9, 1.4 }, scene), std::nullopt);
  e = zones.evaluate(now);
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.reasons[0].find("TF"), std::string::npos);
  feed(scene);
  feed(scene);
  EXPECT_FALSE(zones.evaluate(now + 0.5).ok) << "no scan for 0.5 s: stale";
  t -= 10.0;  // a bag starting over
  feed(scene);
  e = zones.evaluate(now);
  EXPECT_FALSE(e.ok);
  bool backwards = false;
  for (const auto& r : e.reasons)
    backwards = backwards || r.find("backwards") != std::string::npos;
  EXPECT_TRUE(backwards);
  for (int i = 0; i < 40; ++i)
    feed(scene);
  EXPECT_TRUE(zones.evaluate(now).ok) << "recovers once the stamps go on";
  zones.onJoints({}, "", now);
  e = zones.evaluate(now);
  EXPECT_FALSE(e.ok) << "the reference cannot follow";
  // NaN everywhere: all beams invalid.
  zones.onJoints({ { "track", 0.0 } }, "", now);
  zones.onScan(0, t, now, { s.angle_min_rad, s.angle_increment_rad, s.beams },
               std::vector<float>(s.beams, std::numeric_limits<float>::quiet_NaN()), m.pose);
  e = zones.evaluate(now);
  EXPECT_FALSE(e.ok);
}

TEST(ScanChecks, EveryFieldOfTheScanMustFitTheScanner)
{
  const ScannerConfig s = scanner();
  ScanFields good;
  good.angle_min_rad = s.angle_min_rad;
  good.angle_increment_rad = s.angle_increment_rad;
  good.angle_max_rad = s.angle_min_rad + s.angle_increment_rad * (s.beams - 1);
  good.scan_time_s = 0.03;
  good.range_min_m = s.range_min_m;
  good.range_max_m = s.range_max_m;
  good.ranges = s.beams;
  EXPECT_EQ(checkScan(s, good), "");
  ScanFields f = good;
  f.intensities = s.beams;
  EXPECT_EQ(checkScan(s, f), "") << "one intensity per beam";
  f = good;
  f.ranges = 700;
  EXPECT_NE(checkScan(s, f).find("700 beams"), std::string::npos);
  f = good;
  f.angle_max_rad += 0.01;
  EXPECT_NE(checkScan(s, f).find("ends at"), std::string::npos) << "angle_max that is not the last beam's";
  f = good;
  f.angle_increment_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(checkScan(s, f).find("finite"), std::string::npos);
  f = good;
  f.angle_min_rad = std::numeric_limits<double>::infinity();
  EXPECT_NE(checkScan(s, f).find("finite"), std::string::npos);
  f = good;
  f.intensities = 3;
  EXPECT_NE(checkScan(s, f).find("intensities"), std::string::npos);
  f = good;
  f.time_increment_s = -1e-5;
  EXPECT_NE(checkScan(s, f).find("negative"), std::string::npos);
  f = good;
  f.range_max_m = 30.0;  // its ranges would be read against another limit
  EXPECT_NE(checkScan(s, f).find("range"), std::string::npos);
}

TEST(ScannerZones, RejectedJointStatesAndCellStatesAreFaultsUntilGoodOnesCome)
{
  Mini m;
  const ScannerConfig s = scanner();
  ScannerZones zones(m.model, m.robot, m.config, { s });
  double t = 1000.0, now = 5.0;
  zones.setCellState(false, "");
  const std::vector<Eigen::Vector3d> scene{ { -1.0, -1.0, 0.3 } };
  auto feed = [&](bool joints) {
    if (joints)
      zones.onJoints({ { "track", 0.0 } }, "", now);
    zones.onScan(0, t, now, { s.angle_min_rad, s.angle_increment_rad, s.beams }, scanOf(s, { -1.9, 1.4 }, scene), m.pose);
    t += 0.03;
    now += 0.03;
  };
  for (int i = 0; i < 3; ++i)
    feed(true);
  Evaluation e = zones.evaluate(now);
  ASSERT_TRUE(e.ok) << (e.reasons.empty() ? "" : e.reasons[0]);
  auto names = [](const Evaluation& e, const std::string& what) {
    return std::any_of(e.reasons.begin(), e.reasons.end(), [&](const std::string& r) { return r.find(what) != std::string::npos; });
  };

  zones.onBadJoints("a joint state has 3 names and 2 positions");
  feed(false);
  e = zones.evaluate(now);
  EXPECT_FALSE(e.ok);
  EXPECT_TRUE(names(e, "joint state rejected: a joint state has 3 names")) << (e.reasons.empty() ? "" : e.reasons[0]);
  feed(true);
  EXPECT_TRUE(zones.evaluate(now).ok) << "a good joint state clears it";

  zones.onBadCellState("cell/io has 1 doors, 1 positions and 0 switches");
  e = zones.evaluate(now);
  EXPECT_FALSE(e.ok);
  EXPECT_TRUE(names(e, "cell state rejected: cell/io has 1 doors"));
  EXPECT_EQ(e.bank, "collaborative") << "the bank chosen before is still shown";
  zones.setCellState(false, "");
  EXPECT_TRUE(zones.evaluate(now).ok) << "a good cell state clears it";
}
