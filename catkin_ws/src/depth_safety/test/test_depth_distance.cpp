// Distance in depth space (eqs. 6-9): the definition, the conservative window, and the fast
// implementation against the reference on randomized frames.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "depth_safety/depth_distance.h"

using namespace depth_safety;

namespace
{

PinholeIntrinsics kinect(int width = 512, int height = 424)
{
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 365.0 * width / 512.0;
  k.fy = 365.0 * width / 512.0;
  k.cx = width / 2.0 - 0.5;
  k.cy = height / 2.0 - 0.5;
  return k;
}

Eigen::Vector3d backProject(const PinholeIntrinsics& k, double u, double v, double d)
{
  return { (u - k.cx) * d / k.fx, (v - k.cy) * d / k.fy, d };
}

// Brute force over the whole image, no window: what the window must not change.
double bruteForce(const PinholeIntrinsics& k, double rho, const ObstacleImage& o, const std::vector<RobotPoint>& robot,
                  Occlusion occlusion)
{
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : robot)
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u)
        if (o.at(u, v) > 0.0f)
        {
          const double d = pairDistance(k, p, u, v, o.at(u, v), occlusion);
          if (d <= rho)
            best = std::min(best, d);
        }
  return best;
}

ObstacleImage emptyImage(const PinholeIntrinsics& k)
{
  ObstacleImage o;
  o.width = k.width;
  o.height = k.height;
  o.depth_m.assign(static_cast<std::size_t>(k.width) * k.height, 0.0f);
  return o;
}

// A random scene: a robot blob and obstacle blobs in front of it, behind it, beside it, at the
// borders, or far away; some obstacle pixels invalid.
struct Frame
{
  ObstacleImage obstacles;
  std::vector<RobotPoint> robot;
};

Frame randomFrame(const PinholeIntrinsics& k, std::mt19937& rng, int kind)
{
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Frame f;
  f.obstacles = emptyImage(k);
  // Robot: a rectangle of pixels with a sloped depth.
  const int rw = 4 + static_cast<int>(uni(rng) * k.width / 3), rh = 4 + static_cast<int>(uni(rng) * k.height / 3);
  const int ru = static_cast<int>(uni(rng) * (k.width - rw)), rv = static_cast<int>(uni(rng) * (k.height - rh));
  const double rd = 1.0 + uni(rng) * 2.5, slope_u = (uni(rng) - 0.5) * 0.01, slope_v = (uni(rng) - 0.5) * 0.01;
  for (int v = rv; v < rv + rh; ++v)
    for (int u = ru; u < ru + rw; ++u)
      if (uni(rng) < 0.9)
        f.robot.push_back({ static_cast<float>(u + (kind % 2 ? uni(rng) - 0.5 : 0.0)), static_cast<float>(v),
                            static_cast<float>(rd + slope_u * (u - ru) + slope_v * (v - rv)), static_cast<std::uint16_t>(u % 7) });
  if (kind == 0)
    return f;  // empty frame
  const int blobs = 1 + static_cast<int>(uni(rng) * 4);
  for (int b = 0; b < blobs; ++b)
  {
    const int ow = 2 + static_cast<int>(uni(rng) * k.width / 4), oh = 2 + static_cast<int>(uni(rng) * k.height / 4);
    int ou = static_cast<int>(uni(rng) * (k.width - ow)), ov = static_cast<int>(uni(rng) * (k.height - oh));
    double od;
    switch ((kind + b) % 5)
    {
      case 0:  od = rd - 0.1 - uni(rng) * 0.6; break;   // in front of the robot
      case 1:  od = rd + 0.05 + uni(rng) * 0.6; break;  // behind it
      case 2:  od = rd + (uni(rng) - 0.5) * 0.3; break; // beside it, same depth
      case 3:  ou = uni(rng) < 0.5 ? 0 : k.width - ow; ov = uni(rng) < 0.5 ? 0 : k.height - oh;
               od = rd + (uni(rng) - 0.5) * 1.0; break;  // at the image borders
      default: od = rd + 1.5 + uni(rng); break;          // far outside every region
    }
    od = std::max(0.3, od);
    for (int v = ov; v < ov + oh; ++v)
      for (int u = ou; u < ou + ow; ++u)
        f.obstacles.depth_m[static_cast<std::size_t>(v) * k.width + u] =
            uni(rng) < 0.1 ? 0.0f : static_cast<float>(od + (uni(rng) - 0.5) * 0.05);  // 10 % invalid
  }
  return f;
}

}  // namespace

TEST(PairDistance, IsTheEuclideanDistanceWithThePapersOcclusionRule)
{
  const PinholeIntrinsics k = kinect();
  const RobotPoint p{ 300.0f, 200.0f, 2.0f, 0 };
  const Eigen::Vector3d P = backProject(k, 300.0, 200.0, 2.0);
  const auto paper = Occlusion::RobotDepth;
  // Behind the robot point: the plain 3-D distance.
  EXPECT_NEAR(pairDistance(k, p, 310, 190, 2.3f, paper), (backProject(k, 310, 190, 2.3f) - P).norm(), 1e-12);
  // In front: taken at the robot's depth (d_f := d_v), so nearer than the measured point.
  const double front = pairDistance(k, p, 310, 190, 1.5f, paper);
  EXPECT_NEAR(front, (backProject(k, 310, 190, 2.0) - P).norm(), 1e-12);
  EXPECT_LT(front, (backProject(k, 310, 190, 1.5f) - P).norm());
  // The same pixel in front of the robot: distance 0 (the robot may be right behind it).
  EXPECT_DOUBLE_EQ(pairDistance(k, p, 300, 200, 1.0f, paper), 0.0);
}

TEST(PairDistance, NearestOnRayIsTheNearestOccludedPointAndNeverMore)
{
  const PinholeIntrinsics k = kinect();
  // An oblique ray: the obstacle pixel far to the side of the robot point, in front of it.
  const RobotPoint p{ 300.0f, 200.0f, 2.0f, 0 };
  const Eigen::Vector3d P = backProject(k, 300.0, 200.0, 2.0);
  const Eigen::Vector3d ray = backProject(k, 420, 200, 1.0);  // depth 1 on the ray: (a, b, 1)
  double t = 0;
  const double d = pairDistance(k, p, 420, 200, 1.0f, Occlusion::NearestOnRay, &t);
  EXPECT_NEAR(t, ray.dot(P) / ray.squaredNorm(), 1e-12);
  EXPECT_NEAR(d, (ray * t - P).norm(), 1e-12);
  EXPECT_NEAR((ray * t - P).dot(ray), 0.0, 1e-12) << "the foot of the perpendicular";
  EXPECT_LT(d, pairDistance(k, p, 420, 200, 1.0f, Occlusion::RobotDepth) - 1e-3);
  // Behind the robot point and beyond the foot of the perpendicular: the point itself.
  EXPECT_NEAR(pairDistance(k, p, 310, 190, 2.3f, Occlusion::NearestOnRay), (backProject(k, 310, 190, 2.3f) - P).norm(), 1e-12);
  // Never more than the paper's rule, on random pairs.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 10000; ++i)
  {
    const RobotPoint q{ static_cast<float>(uni(rng) * 511), static_cast<float>(uni(rng) * 423), static_cast<float>(0.6 + 3 * uni(rng)), 0 };
    const int u = static_cast<int>(uni(rng) * 511), v = static_cast<int>(uni(rng) * 423);
    const float df = static_cast<float>(0.6 + 3 * uni(rng));
    EXPECT_LE(pairDistance(k, q, u, v, df, Occlusion::NearestOnRay), pairDistance(k, q, u, v, df, Occlusion::RobotDepth) + 1e-12);
  }
  EXPECT_EQ(occlusionFromString("robot_depth"), Occlusion::RobotDepth);
  EXPECT_EQ(occlusionFromString(toString(Occlusion::NearestOnRay)), Occlusion::NearestOnRay);
  EXPECT_THROW(occlusionFromString("paper"), std::invalid_argument);
}

TEST(SurveillanceWindow, HoldsEveryPointWithinRhoAlsoOffAxisAndInFront)
{
  const PinholeIntrinsics k = kinect();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double rho = 0.5;
  int paper_misses = 0;
  for (int i = 0; i < 20000; ++i)
  {
    const RobotPoint p{ static_cast<float>(k.width / 2.0 + uni(rng) * k.width / 2), static_cast<float>(k.height / 2.0 + uni(rng) * k.height / 2),
                        static_cast<float>(1.2 + (uni(rng) + 1.0) * 1.5), 0 };
    const Eigen::Vector3d P = backProject(k, p.u, p.v, p.depth);
    Eigen::Vector3d offset(uni(rng), uni(rng), uni(rng));
    offset *= rho * std::abs(uni(rng)) / offset.norm();
    const Eigen::Vector3d O = P + offset;
    const double u = k.fx * O.x() / O.z() + k.cx, v = k.fy * O.y() / O.z() + k.cy;
    const int ui = static_cast<int>(std::lround(u)), vi = static_cast<int>(std::lround(v));
    if (ui < 0 || vi < 0 || ui >= k.width || vi >= k.height)
      continue;
    const PixelWindow w = surveillanceWindow(k, p, rho);
    EXPECT_TRUE(ui >= w.u0 && ui <= w.u1 && vi >= w.v0 && vi <= w.v1) << i;
    // The paper's eqs. 8-9 taken literally (side x_s = rho f / (d_v - rho)) miss such points.
    const double xs = rho * k.fx / (p.depth - rho), ys = rho * k.fy / (p.depth - rho);
    if (std::abs(u - p.u) > xs / 2 || std::abs(v - p.v) > ys / 2)
      ++paper_misses;
  }
  EXPECT_GT(paper_misses, 0) << "the literal window is not conservative (why the cube's projection is used)";
}

TEST(SurveillanceWindow, IsTheWholeImageWhenTheCubeReachesTheCamera)
{
  const PinholeIntrinsics k = kinect();
  const PixelWindow w = surveillanceWindow(k, { 10.0f, 10.0f, 0.4f, 0 }, 0.5);
  EXPECT_EQ(w.u0, 0);
  EXPECT_EQ(w.u1, k.width - 1);
  EXPECT_EQ(w.v0, 0);
  EXPECT_EQ(w.v1, k.height - 1);
}

TEST(ReferenceDistance, WindowChangesNothingAgainstTheWholeImage)
{
  const PinholeIntrinsics k = kinect(64, 53);
  std::mt19937 rng(11);
  for (int i = 0; i < 200; ++i)
  {
    const Frame f = randomFrame(k, rng, i % 7);
    DistanceConfig config;
    config.occlusion = i % 2 ? Occlusion::RobotDepth : Occlusion::NearestOnRay;
    const DistanceResult r = referenceDistance(k, config, f.obstacles, f.robot);
    const double brute = bruteForce(k, 0.5, f.obstacles, f.robot, config.occlusion);
    if (std::isinf(brute))
      EXPECT_FALSE(r.found) << i;
    else
    {
      ASSERT_TRUE(r.found) << i;
      EXPECT_DOUBLE_EQ(r.distance_m, brute) << i;
    }
  }
}

TEST(ReferenceDistance, ReportsTheClosestPairAndLink)
{
  const PinholeIntrinsics k = kinect();
  ObstacleImage o = emptyImage(k);
  o.depth_m[static_cast<std::size_t>(100) * k.width + 210] = 2.2f;  // behind the robot, 10 px right
  o.depth_m[static_cast<std::size_t>(300) * k.width + 400] = 1.0f;  // far away in the image
  const std::vector<RobotPoint> robot{ { 200.0f, 100.0f, 2.0f, 3 }, { 150.0f, 100.0f, 2.0f, 4 } };
  DistanceConfig config;
  config.occlusion = Occlusion::RobotDepth;
  const DistanceResult r = referenceDistance(k, config, o, robot);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.robot_link, 3);
  EXPECT_EQ(r.obstacle_u, 210);
  EXPECT_EQ(r.obstacle_v, 100);
  EXPECT_FALSE(r.occluded);
  EXPECT_EQ(r.obstacle_pixels, 2u);
  EXPECT_EQ(r.robot_points, 2u);
  EXPECT_NEAR(r.distance_m, (backProject(k, 210, 100, 2.2f) - backProject(k, 200, 100, 2.0)).norm(), 1e-9);
  EXPECT_NEAR((r.obstacle_point - backProject(k, 210, 100, 2.2f)).norm(), 0.0, 1e-6);
}

TEST(ReferenceDistance, NothingWithinRhoIsNotFound)
{
  const PinholeIntrinsics k = kinect();
  ObstacleImage o = emptyImage(k);
  o.depth_m[static_cast<std::size_t>(100) * k.width + 200] = 2.6f;  // 0.6 m behind the robot point
  const DistanceResult r = referenceDistance(k, DistanceConfig(), o, { { 200.0f, 100.0f, 2.0f, 0 } });
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(std::isinf(r.distance_m));
}

TEST(ObstaclesFromFiltered, BothEncodingsInvalidAndMaxDepthAreNoObstacle)
{
  ObstacleConfig config;
  config.min_neighbours = 0;
  config.fill_invalid_px = 0;
  const std::uint16_t mm[4] = { 0, 1500, 4500, 4499 };
  const ObstacleImage a = obstaclesFromFiltered<std::uint16_t>(mm, sizeof(mm), 4, 1, config);
  ASSERT_EQ(a.depth_m.size(), 4u);
  EXPECT_EQ(a.depth_m[0], 0.0f);
  EXPECT_FLOAT_EQ(a.depth_m[1], 1.5f);
  EXPECT_EQ(a.depth_m[2], 0.0f) << "the filter's maximum depth is no obstacle";
  EXPECT_EQ(a.depth_m[3], 0.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const float m[4] = { nan, 1.5f, inf, -1.0f };
  const ObstacleImage b = obstaclesFromFiltered<float>(m, sizeof(m), 4, 1, config);
  EXPECT_EQ(b.depth_m, (std::vector<float>{ 0.0f, 1.5f, 0.0f, 0.0f }));
}

TEST(ObstaclesFromFiltered, IsolatedPixelsAreSpecklesBlobsStay)
{
  const PinholeIntrinsics k = kinect(32, 24);
  ObstacleImage o = emptyImage(k);
  auto at = [&](int u, int v) -> float& { return o.depth_m[static_cast<std::size_t>(v) * k.width + u]; };
  at(3, 3) = 2.0f;                      // alone
  at(10, 3) = 2.0f;                     // a 1-pixel line: 2 neighbours each at most
  at(11, 3) = 2.0f;
  at(12, 3) = 2.0f;
  for (int v = 10; v < 14; ++v)         // a 4x4 blob, one pixel far off in depth
    for (int u = 10; u < 14; ++u)
      at(u, v) = 2.0f;
  at(20, 20) = 2.0f;                    // a pixel whose neighbours are at another depth
  for (int v = 19; v <= 21; ++v)
    for (int u = 19; u <= 21; ++u)
      if (u != 20 || v != 20)
        at(u, v) = 2.5f;
  ObstacleConfig config;
  const std::size_t removed = removeSpeckles(o, config);
  EXPECT_EQ(at(3, 3), 0.0f);
  EXPECT_EQ(at(11, 3), 0.0f);
  EXPECT_EQ(at(20, 20), 0.0f);
  for (int v = 10; v < 14; ++v)
    for (int u = 10; u < 14; ++u)
      EXPECT_EQ(at(u, v), 2.0f) << u << "," << v;
  EXPECT_EQ(at(10, 3), 0.0f);
  EXPECT_EQ(at(20, 19), 2.5f) << "the ring's sides support each other";
  EXPECT_EQ(at(19, 19), 0.0f) << "its corners have only 2 neighbours";
  EXPECT_EQ(removed, 9u);  // 1 alone, 3 in the line, 1 centre, 4 ring corners
}

TEST(ObstaclesFromFiltered, InvalidPixelsBesideAnObstacleAreTheObstacle)
{
  // A row: obstacle at 2.0 m, then invalid pixels, then the filtered robot (max depth), then
  // invalid pixels far from any obstacle.
  const std::uint16_t mm[10] = { 2000, 2000, 0, 0, 0, 4500, 4500, 0, 0, 0 };
  ObstacleConfig config;
  config.min_neighbours = 0;
  ObstacleStats stats;
  const ObstacleImage o = obstaclesFromFiltered<std::uint16_t>(mm, sizeof(mm), 10, 1, config, &stats);
  EXPECT_FLOAT_EQ(o.depth_m[2], 2.0f);
  EXPECT_FLOAT_EQ(o.depth_m[3], 2.0f);
  EXPECT_EQ(o.depth_m[4], 0.0f) << "3 pixels away";
  EXPECT_EQ(o.depth_m[5], 0.0f) << "a valid non-obstacle stays one";
  EXPECT_EQ(o.depth_m[8], 0.0f);
  EXPECT_EQ(stats.filled, 2u);
}

TEST(FastDepthDistance, SameMinimumAsTheReferenceOnRandomFrames)
{
  std::mt19937 rng(3);
  int found = 0;
  for (const Occlusion occlusion : { Occlusion::NearestOnRay, Occlusion::RobotDepth })
  for (const PinholeIntrinsics k : { kinect(128, 106), kinect(512, 424) })
  {
    DistanceConfig config;
    config.occlusion = occlusion;
    FastDepthDistance fast(k, config);
    const int frames = k.width > 200 ? 10 : 250;
    for (int i = 0; i < frames; ++i)
    {
      const Frame f = randomFrame(k, rng, i % 7);
      const DistanceResult ref = referenceDistance(k, config, f.obstacles, f.robot);
      fast.setObstacles(f.obstacles);
      const DistanceResult r = fast.compute(f.robot);
      ASSERT_EQ(r.found, ref.found) << k.width << " frame " << i;
      EXPECT_EQ(r.obstacle_pixels, ref.obstacle_pixels);
      EXPECT_EQ(r.robot_points, ref.robot_points);
      if (ref.found)
      {
        ++found;
        EXPECT_NEAR(r.distance_m, ref.distance_m, 1e-6) << k.width << " frame " << i;
        // The pair it names has that distance.
        RobotPoint p{ 0, 0, 0, 0 };
        for (const auto& q : f.robot)
          if (std::abs(q.depth - r.robot_point.z()) < 1e-6 &&
              std::abs((q.u - k.cx) * q.depth / k.fx - r.robot_point.x()) < 1e-6 &&
              std::abs((q.v - k.cy) * q.depth / k.fy - r.robot_point.y()) < 1e-6)
            p = q;
        EXPECT_NEAR(pairDistance(k, p, r.obstacle_u, r.obstacle_v, f.obstacles.at(r.obstacle_u, r.obstacle_v), occlusion), r.distance_m, 1e-9);
      }
    }
  }
  EXPECT_GT(found, 100) << "the random frames must exercise the non-empty case";
}

TEST(FastDepthDistance, ReusesTheFrameForNewRobotPoses)
{
  const PinholeIntrinsics k = kinect();
  ObstacleImage o = emptyImage(k);
  for (int v = 150; v < 250; ++v)
    for (int u = 240; u < 260; ++u)
      o.depth_m[static_cast<std::size_t>(v) * k.width + u] = 2.0f;
  FastDepthDistance fast(k, DistanceConfig());
  EXPECT_FALSE(fast.hasObstacles());
  fast.setObstacles(o);
  double last = 0.0;
  // The robot point moves away along x: the distance grows until nothing is within rho.
  for (int step = 0; step < 30; ++step)
  {
    const double x = 0.1 + 0.02 * step;
    const float u = static_cast<float>(k.cx + k.fx * x / 2.0);
    const DistanceResult r = fast.compute({ { u, 200.0f, 2.0f, 1 } });
    const DistanceResult ref = referenceDistance(k, DistanceConfig(), o, { { u, 200.0f, 2.0f, 1 } });
    ASSERT_EQ(r.found, ref.found);
    if (!r.found)
      break;
    EXPECT_NEAR(r.distance_m, ref.distance_m, 1e-6);
    EXPECT_GT(r.distance_m, last);
    last = r.distance_m;
  }
  EXPECT_GT(last, 0.3);
}

TEST(FastDepthDistance, RejectsMismatchedFrames)
{
  FastDepthDistance fast(kinect(), DistanceConfig());
  EXPECT_THROW(fast.compute({}), std::logic_error);
  EXPECT_THROW(fast.setObstacles(emptyImage(kinect(64, 53))), std::invalid_argument);
  DistanceConfig bad;
  bad.rho_m = 0.0;
  EXPECT_THROW(FastDepthDistance(kinect(), bad), std::invalid_argument);
}
