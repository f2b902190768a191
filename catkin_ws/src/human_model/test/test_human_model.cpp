// Unit tests of the simulated human: dimensions, poses, skeleton and shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <set>
#include <string>

#include "human_model/person.h"

using namespace human_model;
using Eigen::Vector3d;

namespace
{

constexpr double kPi = 3.14159265358979323846;

Vector3d joint(const Skeleton& skeleton, Joint j) { return skeleton[static_cast<std::size_t>(j)]; }

std::size_t shapeIndex(const Person& person, const std::string& name)
{
  for (std::size_t i = 0; i < person.shapes().size(); ++i)
    if (person.shapes()[i].name == name)
      return i;
  ADD_FAILURE() << "no shape " << name;
  return 0;
}

std::string shapeName(const Person& person, const PlacedPart& part) { return person.shapes()[part.shape].name; }

bool nameContains(const std::string& name, const std::string& word) { return name.find(word) != std::string::npos; }

std::vector<Vector3d> worldVertices(const Person& person, const PlacedPart& part)
{
  std::vector<Vector3d> vertices;
  for (const auto& v : person.shapes()[part.shape].mesh.vertices)
    vertices.push_back(part.world_T_part * v.cast<double>());
  return vertices;
}

// Extremes of the z coordinate of every placed vertex, optionally only of parts whose name contains
// `filter`.
std::pair<double, double> heightRange(const Person& person, const BodyState& state, const std::string& filter = "")
{
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const PlacedPart& part : person.place(state))
    if (nameContains(shapeName(person, part), filter))
      for (const Vector3d& v : worldVertices(person, part))
      {
        low = std::min(low, v.z());
        high = std::max(high, v.z());
      }
  return { low, high };
}

Vector3d headingDirection(double heading) { return Vector3d(std::cos(heading), std::sin(heading), 0.0); }

// Signed distance from a point (primitive frame) to a primitive's surface; negative inside.
double signedDistance(const ConvexPrimitive& primitive, const Vector3d& p)
{
  switch (primitive.type)
  {
    case ConvexPrimitive::Type::Sphere:
      return p.norm() - primitive.size.x();
    case ConvexPrimitive::Type::Capsule:
    {
      const double z = std::clamp(p.z(), -primitive.size.y(), primitive.size.y());
      return (p - Vector3d(0.0, 0.0, z)).norm() - primitive.size.x();
    }
    case ConvexPrimitive::Type::Box:
    {
      const Vector3d q = p.cwiseAbs() - primitive.size;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
  }
  return std::numeric_limits<double>::infinity();
}

// Area of the union of a mesh's triangles projected onto the local y-z plane, by rasterising each
// triangle onto a shared grid of `cell` metres.
double projectedAreaYZ(const cell_model::TriangleMesh& mesh, double cell)
{
  const Eigen::AlignedBox3f bounds = mesh.bounds();
  const double y0 = bounds.min().y() - cell, z0 = bounds.min().z() - cell;
  const int ny = static_cast<int>((bounds.max().y() - y0) / cell) + 2;
  const int nz = static_cast<int>((bounds.max().z() - z0) / cell) + 2;
  std::vector<bool> covered(static_cast<std::size_t>(ny) * nz, false);
  for (const auto& t : mesh.triangles)
  {
    Eigen::Vector2d a(mesh.vertices[t[0]].y(), mesh.vertices[t[0]].z());
    Eigen::Vector2d b(mesh.vertices[t[1]].y(), mesh.vertices[t[1]].z());
    Eigen::Vector2d c(mesh.vertices[t[2]].y(), mesh.vertices[t[2]].z());
    auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
    const double doubled_area = cross(b - a, c - a);
    if (std::abs(doubled_area) < 1e-14)
      continue;  // seen edge-on
    const int iy0 = static_cast<int>((std::min({ a.x(), b.x(), c.x() }) - y0) / cell);
    const int iy1 = static_cast<int>((std::max({ a.x(), b.x(), c.x() }) - y0) / cell) + 1;
    const int iz0 = static_cast<int>((std::min({ a.y(), b.y(), c.y() }) - z0) / cell);
    const int iz1 = static_cast<int>((std::max({ a.y(), b.y(), c.y() }) - z0) / cell) + 1;
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int iz = iz0; iz <= iz1; ++iz)
      {
        const Eigen::Vector2d p(y0 + (iy + 0.5) * cell, z0 + (iz + 0.5) * cell);
        const double w0 = cross(b - a, p - a) / doubled_area, w1 = cross(c - b, p - b) / doubled_area,
                     w2 = cross(a - c, p - c) / doubled_area;
        if (w0 >= 0 && w1 >= 0 && w2 >= 0)
          covered[static_cast<std::size_t>(iy) * nz + iz] = true;
      }
  }
  return static_cast<double>(std::count(covered.begin(), covered.end(), true)) * cell * cell;
}

// Points where the meshes of the named parts cross the horizontal plane at `height`.
std::vector<Vector3d> planeCut(const Person& person, const std::vector<PlacedPart>& placed,
                               const std::vector<std::string>& part_names, double height)
{
  std::vector<Vector3d> points;
  for (const PlacedPart& part : placed)
  {
    if (std::find(part_names.begin(), part_names.end(), shapeName(person, part)) == part_names.end())
      continue;
    const std::vector<Vector3d> vertices = worldVertices(person, part);
    for (const auto& t : person.shapes()[part.shape].mesh.triangles)
      for (int e = 0; e < 3; ++e)
      {
        const Vector3d& p = vertices[t[e]];
        const Vector3d& q = vertices[t[(e + 1) % 3]];
        if ((p.z() - height) * (q.z() - height) < 0.0)
          points.push_back(p + (height - p.z()) / (q.z() - p.z()) * (q - p));
      }
  }
  return points;
}

struct Interval
{
  double low = std::numeric_limits<double>::infinity(), high = -std::numeric_limits<double>::infinity();
  void add(double x) { low = std::min(low, x), high = std::max(high, x); }
  bool disjoint(const Interval& other) const { return high < other.low || other.high < low; }
};

Interval along(const std::vector<Vector3d>& points, const Vector3d& direction)
{
  Interval interval;
  for (const Vector3d& p : points)
    interval.add(p.dot(direction));
  return interval;
}

// A spread of poses that exercises every arm and leg mode, with a heading and an offset.
std::vector<BodyState> samplePoses(const Person& person)
{
  std::vector<BodyState> poses;
  BodyState base;
  base.position_xy = Eigen::Vector2d(1.5, -0.7);
  base.heading_rad = 2.2;
  poses.push_back(base);  // standing
  for (double phase = 0.0; phase < 1.0; phase += 0.125)
  {
    BodyState walking = base;
    walking.walk_speed_mps = 1.4;
    walking.gait_phase = phase;
    poses.push_back(walking);
  }
  BodyState sitting = base;
  sitting.sitting = true;
  poses.push_back(sitting);
  const Skeleton standing = person.skeleton(base);
  BodyState reaching = base;
  reaching.reach_left = joint(standing, Joint::ShoulderLeft) + Vector3d(0.1, 0.3, -0.2);
  reaching.reach_right = joint(standing, Joint::ShoulderRight) + Vector3d(3.0, -1.0, 1.0);
  reaching.right_hand = HandState::Closed;
  poses.push_back(reaching);
  BodyState raised = base;
  raised.raise_left = raised.raise_right = true;
  raised.left_hand = HandState::Closed;
  poses.push_back(raised);
  BodyState raised_while_walking = raised;
  raised_while_walking.raise_left = false;
  raised_while_walking.walk_speed_mps = 1.0;
  raised_while_walking.gait_phase = 0.3;
  poses.push_back(raised_while_walking);
  BodyState raised_while_sitting = raised;
  raised_while_sitting.sitting = true;
  poses.push_back(raised_while_sitting);
  return poses;
}

const Anthropometry kMan50 = Anthropometry::fromPercentile(Sex::Male, 50.0, 7);

}  // namespace

// --- Anthropometry -------------------------------------------------------------------------------

TEST(Anthropometry, FromStatureScalesTheNominalRatios)
{
  const double stature = 1.8;
  const Anthropometry body = Anthropometry::fromStature(stature);
  EXPECT_DOUBLE_EQ(body.stature_m, stature);
  EXPECT_NEAR(body.upper_arm_length_m, 0.186 * stature, 1e-12);
  EXPECT_NEAR(body.forearm_length_m, 0.146 * stature, 1e-12);
  EXPECT_NEAR(body.hand_length_m, 0.108 * stature, 1e-12);
  EXPECT_NEAR(body.thigh_length_m, 0.245 * stature, 1e-12);
  EXPECT_NEAR(body.shank_length_m, 0.246 * stature, 1e-12);
  EXPECT_NEAR(body.foot_length_m, 0.152 * stature, 1e-12);
  EXPECT_NEAR(body.shoulder_breadth_m, 0.259 * stature, 1e-12);
  EXPECT_NEAR(body.hip_breadth_m, 0.191 * stature, 1e-12);
  const double vertical_chain = body.ankle_height_m + body.shank_length_m + body.thigh_length_m + body.pelvis_height_m +
                                body.torso_height_m + body.neck_length_m + body.head_height_m;
  EXPECT_NEAR(vertical_chain, stature, 1e-9);
}

TEST(Anthropometry, PercentilesGiveDinStatures)
{
  struct Case
  {
    Sex sex;
    double percentile, stature_m;
  };
  for (const Case& c : { Case{ Sex::Female, 5, 1.535 }, Case{ Sex::Female, 50, 1.625 }, Case{ Sex::Female, 95, 1.720 },
                         Case{ Sex::Male, 5, 1.650 }, Case{ Sex::Male, 50, 1.750 }, Case{ Sex::Male, 95, 1.855 } })
    for (std::uint32_t seed : { 0u, 1u, 12345u })
    {
      const Anthropometry body = Anthropometry::fromPercentile(c.sex, c.percentile, seed);
      EXPECT_NEAR(body.stature_m, c.stature_m, 0.01) << c.percentile << " seed " << seed;
      // The varied segments still stack up to the stature.
      EXPECT_NEAR(heightRange(Person(body), BodyState{}).second, c.stature_m, 0.01) << c.percentile << " seed " << seed;
    }
  // Monotonic in between.
  EXPECT_LT(Anthropometry::fromPercentile(Sex::Male, 25, 0).stature_m, 1.750);
  EXPECT_GT(Anthropometry::fromPercentile(Sex::Male, 25, 0).stature_m, 1.650);
  EXPECT_THROW(Anthropometry::fromPercentile(Sex::Male, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(Anthropometry::fromPercentile(Sex::Female, 100.0, 0), std::invalid_argument);
  EXPECT_THROW(Anthropometry::fromStature(std::nan("")), std::invalid_argument);
  EXPECT_THROW(Person(Anthropometry{}), std::invalid_argument);
  Anthropometry balloon_head = Anthropometry::fromStature(1.7);
  balloon_head.head_radius_m = balloon_head.head_height_m;
  EXPECT_THROW(Person{ balloon_head }, std::invalid_argument);
  EXPECT_NO_THROW(Person{ Anthropometry::fromStature(1.7) });
}

TEST(Anthropometry, SegmentVariationIsSeededAndSmall)
{
  const Anthropometry a = Anthropometry::fromPercentile(Sex::Female, 50, 42);
  const Anthropometry again = Anthropometry::fromPercentile(Sex::Female, 50, 42);
  const Anthropometry other = Anthropometry::fromPercentile(Sex::Female, 50, 43);
  const Anthropometry nominal = Anthropometry::fromStature(a.stature_m);
  const std::vector<double Anthropometry::*> dimensions = {
    &Anthropometry::upper_arm_length_m, &Anthropometry::forearm_length_m, &Anthropometry::hand_length_m,
    &Anthropometry::thigh_length_m,     &Anthropometry::shank_length_m,   &Anthropometry::foot_length_m,
    &Anthropometry::shoulder_breadth_m, &Anthropometry::hip_breadth_m,    &Anthropometry::head_height_m,
    &Anthropometry::torso_height_m,     &Anthropometry::thigh_radius_m,
  };
  int differing = 0;
  for (auto dimension : dimensions)
  {
    EXPECT_EQ(a.*dimension, again.*dimension);
    differing += std::abs(a.*dimension - other.*dimension) > 1e-6 ? 1 : 0;
    EXPECT_NEAR(a.*dimension / nominal.*dimension, 1.0, 0.065);
  }
  EXPECT_GE(differing, static_cast<int>(dimensions.size()) - 1);
  EXPECT_NE(a.upper_arm_length_m, nominal.upper_arm_length_m);
}

// --- Standing height and skeleton ----------------------------------------------------------------

TEST(Person, StandingFigureIsAsTallAsTheStature)
{
  for (const Anthropometry& body :
       { Anthropometry::fromStature(1.75), Anthropometry::fromStature(1.5),
         Anthropometry::fromPercentile(Sex::Female, 5, 3), Anthropometry::fromPercentile(Sex::Male, 95, 4) })
  {
    const Person person(body);
    BodyState standing;
    standing.position_xy = Eigen::Vector2d(3.0, 1.0);
    standing.heading_rad = -1.0;
    EXPECT_NEAR(heightRange(person, standing, "head").second, body.stature_m, 0.01);
    EXPECT_NEAR(heightRange(person, standing).second, body.stature_m, 0.01);  // nothing above the head
    EXPECT_NEAR(heightRange(person, standing).first, 0.0, 1e-3);              // feet on the floor
    const Skeleton skeleton = person.skeleton(standing);
    EXPECT_NEAR(joint(skeleton, Joint::Pelvis).x(), 3.0, 1e-9);
    EXPECT_NEAR(joint(skeleton, Joint::Pelvis).y(), 1.0, 1e-9);
  }
}

TEST(Person, SegmentLengthsHoldInEveryPose)
{
  const Person person(kMan50);
  const Anthropometry& body = person.body();
  struct Bone
  {
    Joint from, to;
    double length;
  };
  const Bone bones[] = {
    { Joint::ShoulderLeft, Joint::ElbowLeft, body.upper_arm_length_m },
    { Joint::ShoulderRight, Joint::ElbowRight, body.upper_arm_length_m },
    { Joint::ElbowLeft, Joint::WristLeft, body.forearm_length_m },
    { Joint::ElbowRight, Joint::WristRight, body.forearm_length_m },
    { Joint::HipLeft, Joint::KneeLeft, body.thigh_length_m },
    { Joint::HipRight, Joint::KneeRight, body.thigh_length_m },
    { Joint::KneeLeft, Joint::AnkleLeft, body.shank_length_m },
    { Joint::KneeRight, Joint::AnkleRight, body.shank_length_m },
  };
  for (const BodyState& state : samplePoses(person))
  {
    const Skeleton skeleton = person.skeleton(state);
    for (const Bone& bone : bones)
      EXPECT_NEAR((joint(skeleton, bone.to) - joint(skeleton, bone.from)).norm(), bone.length, 1e-6)
          << jointName(bone.from) << " -> " << jointName(bone.to);
  }
}

TEST(Person, JointNamesAreSnakeCaseAndUnique)
{
  EXPECT_STREQ(jointName(Joint::Head), "head");
  EXPECT_STREQ(jointName(Joint::ShoulderLeft), "shoulder_left");
  EXPECT_STREQ(jointName(Joint::SpineMid), "spine_mid");
  EXPECT_STREQ(jointName(Joint::FootRight), "foot_right");
  std::set<std::string> names;
  for (std::size_t i = 0; i < static_cast<std::size_t>(Joint::Count); ++i)
  {
    const std::string name = jointName(static_cast<Joint>(i));
    EXPECT_TRUE(std::all_of(name.begin(), name.end(), [](char c) { return (c >= 'a' && c <= 'z') || c == '_'; }));
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(Joint::Count));
}

TEST(Person, RejectsInvalidState)
{
  const Person person(kMan50);
  BodyState state;
  state.heading_rad = std::nan("");
  EXPECT_THROW(person.place(state), std::invalid_argument);
  state = BodyState{};
  state.walk_speed_mps = -1.0;
  EXPECT_THROW(person.skeleton(state), std::invalid_argument);
  state = BodyState{};
  state.reach_left = Vector3d(0.0, std::numeric_limits<double>::infinity(), 1.0);
  EXPECT_THROW(person.place(state), std::invalid_argument);
}

// --- Walking -------------------------------------------------------------------------------------

TEST(Walking, FeetAlternateAndArmsCounterSwing)
{
  const Person person(kMan50);
  BodyState state;
  state.heading_rad = 0.8;
  state.walk_speed_mps = 1.3;
  const Vector3d forward = headingDirection(state.heading_rad);
  auto leftAheadBy = [&](double phase, Joint left, Joint right)
  {
    state.gait_phase = phase;
    const Skeleton skeleton = person.skeleton(state);
    return (joint(skeleton, left) - joint(skeleton, right)).dot(forward);
  };
  // Heel strikes: left foot ahead at 0, right ahead at 0.5, by about a step.
  const double step = 0.5 * person.strideLength(state.walk_speed_mps);
  EXPECT_GT(leftAheadBy(0.0, Joint::AnkleLeft, Joint::AnkleRight), 0.7 * step);
  EXPECT_LT(leftAheadBy(0.5, Joint::AnkleLeft, Joint::AnkleRight), -0.7 * step);
  EXPECT_LT(leftAheadBy(0.0, Joint::WristLeft, Joint::WristRight), -0.05);
  EXPECT_GT(leftAheadBy(0.5, Joint::WristLeft, Joint::WristRight), 0.05);
  // Exactly two changes of which foot is ahead over a cycle.
  int changes = 0;
  double previous = leftAheadBy(0.0, Joint::AnkleLeft, Joint::AnkleRight);
  for (int i = 1; i <= 100; ++i)
  {
    const double now = leftAheadBy(i / 100.0, Joint::AnkleLeft, Joint::AnkleRight);
    changes += (now > 0) != (previous > 0) ? 1 : 0;
    previous = now;
  }
  EXPECT_EQ(changes, 2);
}

TEST(Walking, LegsAreSeparatedAlongTheHeadingInAScanPlane)
{
  const Person person(kMan50);
  BodyState state;
  state.position_xy = Eigen::Vector2d(-2.0, 4.0);
  state.heading_rad = -2.5;
  const Vector3d forward = headingDirection(state.heading_rad);
  const Vector3d left = Vector3d::UnitZ().cross(forward);
  for (double speed : { 1.0, 1.6 })
  {
    state.walk_speed_mps = speed;
    int separated_along_heading = 0;
    const int samples = 100;
    for (int i = 0; i < samples; ++i)
    {
      state.gait_phase = static_cast<double>(i) / samples;
      const auto placed = person.place(state);
      const auto left_cut = planeCut(person, placed, { "thigh_left", "shank_left", "foot_left" }, 0.5);
      const auto right_cut = planeCut(person, placed, { "thigh_right", "shank_right", "foot_right" }, 0.5);
      ASSERT_FALSE(left_cut.empty());
      ASSERT_FALSE(right_cut.empty());
      const bool apart_along = along(left_cut, forward).disjoint(along(right_cut, forward));
      const bool apart_across = along(left_cut, left).disjoint(along(right_cut, left));
      EXPECT_TRUE(apart_along || apart_across) << "legs overlap at phase " << state.gait_phase;
      separated_along_heading += apart_along ? 1 : 0;
    }
    EXPECT_GT(separated_along_heading, samples * 6 / 10) << speed << " m/s";
  }
}

TEST(Walking, NothingGoesBelowTheFloorAndAFootTouchesIt)
{
  const Person person(Anthropometry::fromPercentile(Sex::Female, 20, 9));
  BodyState state;
  for (double speed : { 0.5, 1.0, 1.3, 1.6 })
    for (int i = 0; i < 50; ++i)
    {
      state.walk_speed_mps = speed;
      state.gait_phase = i / 50.0;
      const auto [low, high] = heightRange(person, state);
      EXPECT_GE(low, -1e-3) << speed << " m/s, phase " << state.gait_phase;
      EXPECT_LE(low, 2e-3) << speed << " m/s, phase " << state.gait_phase;  // not floating
      (void)high;
      const Skeleton skeleton = person.skeleton(state);
      EXPECT_GE(joint(skeleton, Joint::FootLeft).z(), -1e-3);
      EXPECT_GE(joint(skeleton, Joint::FootRight).z(), -1e-3);
    }
}

TEST(Walking, GaitPhaseRateFollowsStride)
{
  const Person person(kMan50);
  EXPECT_EQ(person.gaitPhaseRate(0.0), 0.0);
  for (double speed : { 1.0, 1.3, 1.6 })
  {
    const double rate = person.gaitPhaseRate(speed);
    EXPECT_NEAR(rate * person.strideLength(speed), speed, 1e-9);
    EXPECT_GT(rate, 0.7);  // 84 .. 132 steps per minute
    EXPECT_LT(rate, 1.1);
  }
  EXPECT_GT(person.strideLength(1.6), person.strideLength(1.0));
}

// --- Sitting -------------------------------------------------------------------------------------

TEST(Sitting, ThighsOnTheSeatShanksVerticalTorsoUpright)
{
  for (const Anthropometry& body : { kMan50, Anthropometry::fromPercentile(Sex::Female, 5, 1) })
  {
    const Person person(body);
    BodyState state;
    state.sitting = true;
    state.seat_height_m = 0.45;
    state.position_xy = Eigen::Vector2d(0.5, 0.5);
    state.heading_rad = 1.0;
    const Skeleton skeleton = person.skeleton(state);
    for (Joint j : { Joint::Pelvis, Joint::HipLeft, Joint::HipRight, Joint::KneeLeft, Joint::KneeRight })
      EXPECT_NEAR(joint(skeleton, j).z(), state.seat_height_m, 0.1) << jointName(j);
    for (auto [hip, knee, ankle] : { std::tuple{ Joint::HipLeft, Joint::KneeLeft, Joint::AnkleLeft },
                                     std::tuple{ Joint::HipRight, Joint::KneeRight, Joint::AnkleRight } })
    {
      const Vector3d thigh = joint(skeleton, knee) - joint(skeleton, hip);
      EXPECT_LT(std::abs(thigh.z()), std::sin(15.0 * kPi / 180.0) * thigh.norm());         // about horizontal
      EXPECT_GT(thigh.dot(headingDirection(state.heading_rad)), 0.9 * thigh.norm());       // forward
      EXPECT_LT((joint(skeleton, ankle) - joint(skeleton, knee)).head<2>().norm(), 0.01);  // vertical shank
    }
    EXPECT_LT((joint(skeleton, Joint::Neck) - joint(skeleton, Joint::Pelvis)).head<2>().norm(), 1e-6);
    EXPECT_LT((joint(skeleton, Joint::Pelvis).head<2>() - state.position_xy).norm(), 1e-6);
    // Buttocks on the seat, feet on the floor.
    EXPECT_NEAR(heightRange(person, state, "pelvis").first, state.seat_height_m, 0.01);
    EXPECT_NEAR(heightRange(person, state, "foot").first, 0.0, 2e-3);
    EXPECT_GE(heightRange(person, state).first, -1e-3);
  }
}

// --- Reaching ------------------------------------------------------------------------------------

TEST(Reach, ReachableTargetIsReachedWithShouldersInPlace)
{
  const Person person(kMan50);
  BodyState state;
  state.heading_rad = 0.4;
  state.position_xy = Eigen::Vector2d(1.0, 2.0);
  const Skeleton standing = person.skeleton(state);
  const Eigen::Matrix3d body_to_world = Eigen::AngleAxisd(state.heading_rad, Vector3d::UnitZ()).toRotationMatrix();
  const Vector3d left_target = joint(standing, Joint::ShoulderLeft) + body_to_world * Vector3d(0.40, 0.15, 0.10);
  const Vector3d right_target = joint(standing, Joint::ShoulderRight) + body_to_world * Vector3d(0.25, 0.05, -0.35);
  state.reach_left = left_target;
  state.reach_right = right_target;
  const Skeleton reaching = person.skeleton(state);
  EXPECT_LT((joint(reaching, Joint::HandLeft) - left_target).norm(), 0.01);
  EXPECT_LT((joint(reaching, Joint::HandRight) - right_target).norm(), 0.01);
  for (Joint j : { Joint::ShoulderLeft, Joint::ShoulderRight, Joint::Neck })
    EXPECT_LT((joint(reaching, j) - joint(standing, j)).norm(), 1e-9) << jointName(j);
}

TEST(Reach, UnreachableTargetGivesAStraightArmPointingAtIt)
{
  const Person person(kMan50);
  const Anthropometry& body = person.body();
  BodyState state;
  state.heading_rad = -0.6;
  const Vector3d target(2.5, -1.5, 2.0);
  state.reach_right = target;
  const Skeleton skeleton = person.skeleton(state);
  const Vector3d shoulder = joint(skeleton, Joint::ShoulderRight);
  const Vector3d towards = (target - shoulder).normalized();
  EXPECT_NEAR((joint(skeleton, Joint::WristRight) - shoulder).norm(), body.upper_arm_length_m + body.forearm_length_m,
              1e-3);  // fully extended
  for (Joint j : { Joint::ElbowRight, Joint::WristRight, Joint::HandRight })
    EXPECT_GT((joint(skeleton, j) - shoulder).normalized().dot(towards), std::cos(1.0 * kPi / 180.0)) << jointName(j);
  EXPECT_GT((joint(skeleton, Joint::HandRight) - target).norm(), 1.0);  // clamped, not stretched
}

// --- Raised hands and hand states ----------------------------------------------------------------

TEST(RaisedHands, HandsAboveTheShouldersWithThePalmToTheFront)
{
  const Person person(kMan50);
  for (int combination = 1; combination < 4; ++combination)
  {
    BodyState state;
    state.heading_rad = 2.0;
    state.raise_left = combination & 1;
    state.raise_right = combination & 2;
    const Vector3d forward = headingDirection(state.heading_rad);
    const Skeleton skeleton = person.skeleton(state);
    const auto placed = person.place(state);
    int palms_checked = 0;
    for (auto [raised, hand, shoulder, wrist, elbow, shape] :
         { std::tuple{ state.raise_left, Joint::HandLeft, Joint::ShoulderLeft, Joint::WristLeft, Joint::ElbowLeft,
                       std::string("hand_open_left") },
           std::tuple{ state.raise_right, Joint::HandRight, Joint::ShoulderRight, Joint::WristRight, Joint::ElbowRight,
                       std::string("hand_open_right") } })
    {
      const double hand_height = joint(skeleton, hand).z();
      if (!raised)
      {
        EXPECT_LT(hand_height, joint(skeleton, shoulder).z());
        continue;
      }
      EXPECT_GT(hand_height, joint(skeleton, shoulder).z() + 0.2);
      EXPECT_GT(hand_height, person.body().stature_m);  // above the head
      const Vector3d forearm = (joint(skeleton, wrist) - joint(skeleton, elbow)).normalized();
      EXPECT_GT(forearm.z(), std::cos(10.0 * kPi / 180.0));  // about vertical
      for (const PlacedPart& part : placed)
      {
        if (shapeName(person, part) != shape)
          continue;
        EXPECT_GT(part.world_T_part.linear().col(0).dot(forward), 0.95);  // palm normal is local +x
        ++palms_checked;
      }
    }
    EXPECT_EQ(palms_checked, (state.raise_left ? 1 : 0) + (state.raise_right ? 1 : 0));
  }
}

TEST(Hands, StateSelectsOneShapePerSide)
{
  const Person person(kMan50);
  for (HandState left : { HandState::Open, HandState::Closed })
    for (HandState right : { HandState::Open, HandState::Closed })
    {
      BodyState state;
      state.raise_left = true;
      state.left_hand = left;
      state.right_hand = right;
      std::multiset<std::string> names;
      for (const PlacedPart& part : person.place(state))
        names.insert(shapeName(person, part));
      EXPECT_EQ(names.count("hand_open_left"), left == HandState::Open ? 1u : 0u);
      EXPECT_EQ(names.count("hand_closed_left"), left == HandState::Closed ? 1u : 0u);
      EXPECT_EQ(names.count("hand_open_right"), right == HandState::Open ? 1u : 0u);
      EXPECT_EQ(names.count("hand_closed_right"), right == HandState::Closed ? 1u : 0u);
      EXPECT_EQ(names.size(), person.shapes().size() - 2);
      EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
    }
}

TEST(Hands, OpenHandShowsOneAndAHalfToTwiceTheFistArea)
{
  for (const Anthropometry& body :
       { kMan50, Anthropometry::fromPercentile(Sex::Female, 5, 11), Anthropometry::fromPercentile(Sex::Male, 95, 12) })
  {
    const Person person(body);
    for (const char* side : { "left", "right" })
    {
      const auto& open = person.shapes()[shapeIndex(person, std::string("hand_open_") + side)].mesh;
      const auto& fist = person.shapes()[shapeIndex(person, std::string("hand_closed_") + side)].mesh;
      const double ratio = projectedAreaYZ(open, 2.5e-4) / projectedAreaYZ(fist, 2.5e-4);
      EXPECT_GE(ratio, 1.5) << side;
      EXPECT_LE(ratio, 2.0) << side;
    }
  }
}

// --- Shapes --------------------------------------------------------------------------------------

TEST(Shapes, EveryMeshLiesOnItsPrimitives)
{
  const Person person(Anthropometry::fromPercentile(Sex::Male, 60, 5));
  for (const BodyState& state : samplePoses(person))
    for (const PlacedPart& part : person.place(state))
    {
      const PartShape& shape = person.shapes()[part.shape];
      ASSERT_FALSE(shape.primitives.empty()) << shape.name;
      double worst = 0.0;
      for (const Vector3d& vertex : worldVertices(person, part))
      {
        double nearest = std::numeric_limits<double>::infinity();
        for (const ConvexPrimitive& primitive : shape.primitives)
          nearest = std::min(nearest,
                             signedDistance(primitive, (part.world_T_part * primitive.local_pose).inverse() * vertex));
        worst = std::max(worst, nearest);
      }
      EXPECT_LE(worst, 2e-3) << shape.name;
    }
}

TEST(Shapes, EveryPartHasItsNamedShape)
{
  const Person person(kMan50);
  const std::vector<std::string> expected = {
    "head",         "neck",          "torso",          "pelvis",          "upper_arm_left",   "upper_arm_right",
    "forearm_left", "forearm_right", "hand_open_left", "hand_open_right", "hand_closed_left", "hand_closed_right",
    "thigh_left",   "thigh_right",   "shank_left",     "shank_right",     "foot_left",        "foot_right"
  };
  ASSERT_EQ(person.shapes().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
  {
    EXPECT_EQ(person.shapes()[i].name, expected[i]);
    EXPECT_FALSE(person.shapes()[i].mesh.empty());
  }
  // The open and the closed hand are different geometry.
  EXPECT_NE(person.shapes()[shapeIndex(person, "hand_open_left")].mesh.triangleCount(),
            person.shapes()[shapeIndex(person, "hand_closed_left")].mesh.triangleCount());
}

TEST(Shapes, PersonStaysWithinTheTriangleBudget)
{
  const Person person(kMan50);
  std::size_t all_shapes = 0;
  for (const PartShape& shape : person.shapes())
    all_shapes += shape.mesh.triangleCount();
  std::size_t placed = 0;
  for (const PlacedPart& part : person.place(BodyState{}))
    placed += person.shapes()[part.shape].mesh.triangleCount();
  std::cout << "triangles of a 50th-percentile man: " << placed << " placed, " << all_shapes << " in all shapes\n";
  EXPECT_LT(all_shapes, 5000u);
  EXPECT_LT(placed, all_shapes);
}
