// The renderer against analytic ray casts through pixel centres: depth values, pixel positions
// (half-pixel convention, row order, cx/cy), labels, occlusion, camera poses, threads, limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>
#include <thread>

#include "depth_render/depth_renderer.h"

namespace
{

using depth_render::DepthRenderer;
using depth_render::Instance;
using depth_render::MeshId;
using depth_render::PinholeCamera;
using depth_render::RenderError;
using depth_render::RenderOutput;

PinholeCamera camera(int width, int height, double f, double cx, double cy)
{
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = f;
  c.cx = cx;
  c.cy = cy;
  return c;
}

/// 320x240, 60 degrees wide, principal point at the image centre.
PinholeCamera smallCamera()
{
  return camera(320, 240, 277.0, 159.5, 119.5);
}

/// The Kinect V2 depth camera of the cell (config/sensors.yaml).
PinholeCamera kinectV2()
{
  return camera(512, 424, 365.456, 254.878, 205.395);
}

/// A square of side 2 * half_side in its frame's z = 0 plane, centred on the origin.
cell_model::TriangleMesh square(float half_side)
{
  cell_model::TriangleMesh mesh;
  mesh.vertices = { { -half_side, -half_side, 0.f },
                    { half_side, -half_side, 0.f },
                    { half_side, half_side, 0.f },
                    { -half_side, half_side, 0.f } };
  mesh.triangles = { { 0, 1, 2 }, { 0, 3, 2 } };  // opposite windings on purpose
  return mesh;
}

Eigen::Isometry3d pose(const Eigen::Vector3d& translation, const Eigen::AngleAxisd& rotation = Eigen::AngleAxisd::Identity())
{
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translate(translation);
  p.rotate(rotation);
  return p;
}

/// Direction of the ray through the centre of pixel (u, v), scaled to optical z = 1, so that the
/// ray parameter of a hit is its depth.
Eigen::Vector3d pixelRay(const PinholeCamera& c, int u, int v)
{
  return { (u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0 };
}

/// Depth where the ray through pixel (u, v) meets the z = 0 plane of `optical_T_plane`.
double planeDepth(const PinholeCamera& c, const Eigen::Isometry3d& optical_T_plane, int u, int v)
{
  const Eigen::Vector3d normal = optical_T_plane.linear().col(2);
  return normal.dot(optical_T_plane.translation()) / normal.dot(pixelRay(c, u, v));
}

/// Depth of the first hit of the ray through pixel (u, v) with a box of full `size` centred on
/// the origin of `optical_T_box` (slab test in the box frame), or nothing.
std::optional<double> boxDepth(const PinholeCamera& c, const Eigen::Isometry3d& optical_T_box,
                               const Eigen::Vector3d& size, int u, int v)
{
  const Eigen::Isometry3d box_T_optical = optical_T_box.inverse();
  const Eigen::Vector3d origin = box_T_optical.translation();
  const Eigen::Vector3d direction = box_T_optical.linear() * pixelRay(c, u, v);
  double t_enter = 0.0, t_exit = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis)
  {
    const double half = size[axis] / 2;
    if (std::abs(direction[axis]) < 1e-12)
    {
      if (std::abs(origin[axis]) > half)
        return std::nullopt;
      continue;
    }
    double t0 = (-half - origin[axis]) / direction[axis];
    double t1 = (half - origin[axis]) / direction[axis];
    if (t0 > t1)
      std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  }
  if (t_enter > t_exit)
    return std::nullopt;
  return t_enter;
}

/// One renderer for the whole test program: contexts are cheap, but one is enough.
DepthRenderer& sharedRenderer()
{
  static DepthRenderer renderer;
  return renderer;
}

MeshId sharedSquare()
{
  static const MeshId id = sharedRenderer().addMesh(square(50.f));
  return id;
}

/// First and last pixel whose centre lies strictly inside (centre - half, centre + half): what a
/// rasteriser covers. Fails the test when a pixel centre is too close to an edge to tell.
std::pair<int, int> coveredPixels(double centre, double half)
{
  const int first = static_cast<int>(std::ceil(centre - half));
  const int last = static_cast<int>(std::floor(centre + half));
  EXPECT_GT(std::min(first - (centre - half), (centre + half) - last), 0.01) << "a pixel centre sits on an edge";
  return { first, last };
}

/// Checks every pixel against the analytic plane, which is clipped at the camera's near and far
/// distances; returns the number of wrong pixels.
int planeMismatches(const PinholeCamera& c, const Eigen::Isometry3d& optical_T_plane, const RenderOutput& out,
                    std::uint16_t label, double tolerance_m)
{
  int wrong = 0;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u)
    {
      double expected = planeDepth(c, optical_T_plane, u, v);
      if (std::abs(expected - c.near_m) < tolerance_m || std::abs(expected - c.far_m) < tolerance_m)
        continue;  // on a clip plane: either outcome is right
      const bool clipped = expected < c.near_m || expected > c.far_m;
      const std::uint16_t expected_label = clipped ? 0 : label;
      if (clipped)
        expected = 0.0;
      const bool ok = out.labels.at<std::uint16_t>(v, u) == expected_label &&
                      std::abs(out.depth.at<float>(v, u) - expected) <= tolerance_m;
      if (!ok && wrong++ < 5)
        ADD_FAILURE() << "pixel (" << u << ", " << v << "): depth " << out.depth.at<float>(v, u) << " expected "
                      << expected << ", label " << out.labels.at<std::uint16_t>(v, u) << " expected " << expected_label;
    }
  return wrong;
}

/// A plane 3 m ahead, turned 35 degrees about x and 30 about y: its depth changes across rows and
/// columns by several millimetres per pixel, and differently at the top and the bottom.
Eigen::Isometry3d tiltedPlane()
{
  return pose({ 0.1, -0.05, 3.0 }, Eigen::AngleAxisd(Eigen::AngleAxisd(0.61, Eigen::Vector3d::UnitX()) *
                                                     Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitY())));
}

TEST(DepthRenderer, FrontoParallelPlaneIsAtItsDistanceEverywhere)
{
  const PinholeCamera c = smallCamera();
  RenderOutput out;
  sharedRenderer().render(c, Eigen::Isometry3d::Identity(), { { sharedSquare(), pose({ 0, 0, 2.0 }), 7 } }, out);
  ASSERT_EQ(out.depth.type(), CV_32FC1);
  ASSERT_EQ(out.labels.type(), CV_16UC1);
  ASSERT_EQ(out.depth.cols, c.width);
  ASSERT_EQ(out.depth.rows, c.height);
  double min_depth = 0, max_depth = 0;
  cv::minMaxLoc(out.depth, &min_depth, &max_depth);
  EXPECT_NEAR(min_depth, 2.0, 1e-4);
  EXPECT_NEAR(max_depth, 2.0, 1e-4);
  EXPECT_EQ(cv::countNonZero(out.labels != 7), 0);
}

TEST(DepthRenderer, TiltedPlaneMatchesRayIntersectionAtEveryPixelCentre)
{
  const PinholeCamera c = smallCamera();
  RenderOutput out;
  sharedRenderer().render(c, Eigen::Isometry3d::Identity(), { { sharedSquare(), tiltedPlane(), 3 } }, out);
  EXPECT_EQ(planeMismatches(c, tiltedPlane(), out, 3, 1e-3), 0);
}

TEST(DepthRenderer, BoxUpLeftOfAxisAppearsTopLeftWhereItsRaysHitIt)
{
  const PinholeCamera c = smallCamera();
  const Eigen::Vector3d size(0.3, 0.2, 0.25);
  const Eigen::Isometry3d optical_T_box =
      pose({ -0.5, -0.35, 2.2 }, Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()));
  DepthRenderer& renderer = sharedRenderer();
  const MeshId box = renderer.addMesh(cell_model::makeBox(size.cast<float>()));
  RenderOutput out;
  renderer.render(c, Eigen::Isometry3d::Identity(), { { box, optical_T_box, 42 } }, out);

  cv::Mat expected_hit(c.height, c.width, CV_8UC1, cv::Scalar(0));
  cv::Mat expected_depth(c.height, c.width, CV_64FC1, cv::Scalar(0));
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u)
      if (const auto depth = boxDepth(c, optical_T_box, size, u, v))
      {
        expected_hit.at<std::uint8_t>(v, u) = 1;
        expected_depth.at<double>(v, u) = *depth;
      }
  ASSERT_GT(cv::countNonZero(expected_hit), 500) << "the test box should cover a good patch";

  int wrong_inside = 0, wrong_boundary = 0, depth_wrong = 0;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u)
    {
      const std::uint16_t label = out.labels.at<std::uint16_t>(v, u);
      EXPECT_TRUE(label == 0 || label == 42) << label;
      const bool hit = label != 0;
      if (hit)
      {
        EXPECT_LT(u, c.width / 2);
        EXPECT_LT(v, c.height / 2);
      }
      // A pixel is on the boundary when some 8-neighbour's ray has the other outcome.
      bool boundary = false;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du)
        {
          const int nu = std::clamp(u + du, 0, c.width - 1), nv = std::clamp(v + dv, 0, c.height - 1);
          boundary |= expected_hit.at<std::uint8_t>(nv, nu) != expected_hit.at<std::uint8_t>(v, u);
        }
      const bool expected = expected_hit.at<std::uint8_t>(v, u) != 0;
      if (hit != expected)
        (boundary ? wrong_boundary : wrong_inside)++;
      if (hit && expected && !boundary && std::abs(out.depth.at<float>(v, u) - expected_depth.at<double>(v, u)) > 1e-3)
        depth_wrong++;
    }
  EXPECT_EQ(wrong_inside, 0);
  EXPECT_LT(wrong_boundary, 10) << "a one-pixel rim may differ, but only where an edge grazes pixel centres";
  EXPECT_EQ(depth_wrong, 0);
}

TEST(DepthRenderer, NearerInstanceWinsDepthAndLabelWhateverTheDrawOrder)
{
  const PinholeCamera c = smallCamera();
  DepthRenderer& renderer = sharedRenderer();
  const MeshId patch = renderer.addMesh(square(0.3f));
  // Labels using both bytes, and the largest one, must come back exactly.
  const Instance near_patch{ patch, pose({ 0, 0, 1.5 }), 0x0102 };
  const Instance far_wall{ sharedSquare(), pose({ 0, 0, 3.0 }), 0xFFFF };
  for (const auto& instances : { std::vector<Instance>{ near_patch, far_wall }, std::vector<Instance>{ far_wall, near_patch } })
  {
    RenderOutput out;
    renderer.render(c, Eigen::Isometry3d::Identity(), instances, out);
    const int cu = 160, cv = 120;  // on the axis: behind the patch
    EXPECT_EQ(out.labels.at<std::uint16_t>(cv, cu), 0x0102);
    EXPECT_NEAR(out.depth.at<float>(cv, cu), 1.5, 1e-4);
    EXPECT_EQ(out.labels.at<std::uint16_t>(5, 5), 0xFFFF);  // corner: only the wall
    EXPECT_NEAR(out.depth.at<float>(5, 5), 3.0, 1e-4);
    const auto columns = coveredPixels(c.cx, c.fx * 0.3 / 1.5), rows = coveredPixels(c.cy, c.fy * 0.3 / 1.5);
    const int patch_pixels = (columns.second - columns.first + 1) * (rows.second - rows.first + 1);
    EXPECT_EQ(cv::countNonZero(out.labels == 0x0102), patch_pixels);
    EXPECT_EQ(cv::countNonZero(out.labels == 0xFFFF), c.width * c.height - patch_pixels);
  }
}

TEST(DepthRenderer, KinectV2IntrinsicsOffCentreAndNonSquare)
{
  const PinholeCamera c = kinectV2();
  DepthRenderer& renderer = sharedRenderer();
  RenderOutput out;
  renderer.render(c, Eigen::Isometry3d::Identity(), { { sharedSquare(), tiltedPlane(), 5 } }, out);
  ASSERT_EQ(out.depth.cols, 512);
  ASSERT_EQ(out.depth.rows, 424);
  EXPECT_EQ(planeMismatches(c, tiltedPlane(), out, 5, 1e-3), 0);

  // A square centred on the optical axis covers exactly the pixels whose centres lie within its
  // projection, which is centred on (cx, cy), not on the image centre.
  const double half_side = 0.1, z = 2.0;
  const MeshId patch = renderer.addMesh(square(static_cast<float>(half_side)));
  renderer.render(c, Eigen::Isometry3d::Identity(), { { patch, pose({ 0, 0, z }), 9 } }, out);
  const auto columns = coveredPixels(c.cx, c.fx * half_side / z), rows = coveredPixels(c.cy, c.fy * half_side / z);
  cv::Mat expected(c.height, c.width, CV_16UC1, cv::Scalar(0));
  expected(cv::Range(rows.first, rows.second + 1), cv::Range(columns.first, columns.second + 1)).setTo(9);
  EXPECT_EQ(cv::countNonZero(out.labels != expected), 0) << "expected columns " << columns.first << ".."
                                                         << columns.second << ", rows " << rows.first << ".."
                                                         << rows.second;
}

TEST(DepthRenderer, EmptySceneIsAllZeros)
{
  const PinholeCamera c = smallCamera();
  RenderOutput out;
  // The same output was full before: every pixel must be overwritten, none kept.
  sharedRenderer().render(c, Eigen::Isometry3d::Identity(), { { sharedSquare(), pose({ 0, 0, 2.0 }), 1 } }, out);
  ASSERT_EQ(cv::countNonZero(out.labels), c.width * c.height);
  const void* depth_data = out.depth.data;
  sharedRenderer().render(c, Eigen::Isometry3d::Identity(), {}, out);
  EXPECT_EQ(out.depth.data, depth_data) << "same size: the output should be reused";
  EXPECT_EQ(cv::countNonZero(out.depth), 0);
  EXPECT_EQ(cv::countNonZero(out.labels), 0);
}

TEST(DepthRenderer, ConcurrentRendersFromTwoThreadsAreCorrect)
{
  DepthRenderer& renderer = sharedRenderer();
  const MeshId wall = sharedSquare();
  std::atomic<int> wrong{ 0 };
  // Two different scenes with different image sizes, so that a mixed-up request shows.
  const auto worker = [&](const PinholeCamera& c, double z, std::uint16_t label) {
    RenderOutput out;
    for (int i = 0; i < 40; ++i)
    {
      renderer.render(c, Eigen::Isometry3d::Identity(), { { wall, pose({ 0, 0, z }), label } }, out);
      double min_depth = 0, max_depth = 0;
      cv::minMaxLoc(out.depth, &min_depth, &max_depth);
      const bool ok = out.depth.cols == c.width && out.depth.rows == c.height && std::abs(min_depth - z) < 1e-4 &&
                      std::abs(max_depth - z) < 1e-4 && cv::countNonZero(out.labels != label) == 0;
      wrong += !ok;
    }
  };
  std::thread a(worker, smallCamera(), 2.0, std::uint16_t{ 11 });
  std::thread b(worker, camera(200, 150, 180.0, 90.3, 80.7), 3.5, std::uint16_t{ 22 });
  a.join();
  b.join();
  EXPECT_EQ(wrong.load(), 0);
}

TEST(DepthRenderer, CameraLargerThanMaximumThrows)
{
  DepthRenderer::Options options;
  options.max_width = 256;
  options.max_height = 128;
  DepthRenderer renderer(options);
  const MeshId wall = renderer.addMesh(square(10.f));
  const std::vector<Instance> scene{ { wall, pose({ 0, 0, 2.0 }), 1 } };
  RenderOutput out;
  EXPECT_THROW(renderer.render(camera(257, 128, 200, 128, 64), Eigen::Isometry3d::Identity(), scene, out), RenderError);
  EXPECT_THROW(renderer.render(camera(256, 129, 200, 128, 64), Eigen::Isometry3d::Identity(), scene, out), RenderError);
  // The maximum itself is fine.
  renderer.render(camera(256, 128, 200, 127.5, 63.5), Eigen::Isometry3d::Identity(), scene, out);
  EXPECT_EQ(cv::countNonZero(out.labels), 256 * 128);
}

TEST(DepthRenderer, InvalidRequestsThrow)
{
  DepthRenderer& renderer = sharedRenderer();
  const std::vector<Instance> scene{ { sharedSquare(), pose({ 0, 0, 2.0 }), 1 } };
  const auto rejects = [&](const PinholeCamera& c, const std::vector<Instance>& instances) {
    RenderOutput out;
    EXPECT_THROW(renderer.render(c, Eigen::Isometry3d::Identity(), instances, out), RenderError);
  };
  PinholeCamera c = smallCamera();
  c.fx = 0;
  rejects(c, scene);
  c = smallCamera();
  c.fy = -1;
  rejects(c, scene);
  c = smallCamera();
  c.width = 0;
  rejects(c, scene);
  c = smallCamera();
  c.near_m = c.far_m;
  rejects(c, scene);
  rejects(smallCamera(), { { 12345, pose({ 0, 0, 2.0 }), 1 } });
  rejects(smallCamera(), { { sharedSquare(), pose({ 0, 0, 2.0 }), 0 } });

  cell_model::TriangleMesh broken = square(1.f);
  broken.triangles.push_back({ 0, 1, 4 });
  const std::size_t count = renderer.meshCount();
  EXPECT_THROW(renderer.addMesh(broken), RenderError);
  EXPECT_EQ(renderer.meshCount(), count);
  DepthRenderer::Options no_width;
  no_width.max_width = 0;
  EXPECT_THROW(DepthRenderer{ no_width }, RenderError);
}

TEST(DepthRenderer, MeshesStayUsableAndCountUp)
{
  DepthRenderer::Options options;
  options.max_width = 64;
  options.max_height = 64;
  DepthRenderer renderer(options);
  EXPECT_EQ(renderer.meshCount(), 0u);
  const MeshId empty = renderer.addMesh(cell_model::TriangleMesh());
  MeshId wall = 0;
  {
    const cell_model::TriangleMesh temporary = square(10.f);
    wall = renderer.addMesh(temporary);
  }  // the renderer keeps its own copy
  EXPECT_EQ(renderer.meshCount(), 2u);
  EXPECT_NE(empty, wall);
  RenderOutput out;
  for (int i = 0; i < 3; ++i)
  {
    renderer.render(camera(64, 48, 50, 31.5, 23.5), Eigen::Isometry3d::Identity(),
                    { { empty, pose({ 0, 0, 1.0 }), 2 }, { wall, pose({ 0, 0, 4.0 + i }), 3 } }, out);
    EXPECT_EQ(cv::countNonZero(out.labels == 3), 64 * 48);
    EXPECT_NEAR(out.depth.at<float>(10, 10), 4.0 + i, 1e-4);
  }
}

TEST(DepthRenderer, MovedCameraSeesWhatTheInverselyMovedSceneShows)
{
  const PinholeCamera c = kinectV2();
  DepthRenderer& renderer = sharedRenderer();
  const MeshId box = renderer.addMesh(cell_model::makeBox({ 0.4f, 0.3f, 0.5f }));
  // A wall and a box seen from a camera that is moved and turned away from the world axes.
  const Eigen::Isometry3d world_T_optical =
      pose({ 1.0, -2.0, 0.5 }, Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, -1.0, 0.4).normalized()));
  const Eigen::Isometry3d optical_T_wall = pose({ 0.2, 0.1, 4.0 }, Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const Eigen::Isometry3d optical_T_box = pose({ -0.3, 0.2, 2.0 }, Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  const std::vector<Instance> in_world{ { sharedSquare(), world_T_optical * optical_T_wall, 1 },
                                        { box, world_T_optical * optical_T_box, 2 } };
  const std::vector<Instance> in_optical{ { sharedSquare(), optical_T_wall, 1 }, { box, optical_T_box, 2 } };

  RenderOutput moved_camera, moved_scene;
  renderer.render(c, world_T_optical, in_world, moved_camera);
  renderer.render(c, Eigen::Isometry3d::Identity(), in_optical, moved_scene);
  EXPECT_GT(cv::countNonZero(moved_scene.labels == 2), 2000);
  EXPECT_GT(cv::countNonZero(moved_scene.labels == 1), 2000);
  // Both are the same scene up to float rounding of the vertices: allow a few edge pixels.
  EXPECT_LE(cv::countNonZero(moved_camera.labels != moved_scene.labels), 20);
  cv::Mat depth_difference = cv::abs(moved_camera.depth - moved_scene.depth);
  EXPECT_LE(cv::countNonZero(depth_difference > 1e-4), 20);
  // And it is the analytic wall wherever the box is not in front of it.
  int wall_wrong = 0;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u)
      if (moved_camera.labels.at<std::uint16_t>(v, u) == 1)
        wall_wrong += std::abs(moved_camera.depth.at<float>(v, u) - planeDepth(c, optical_T_wall, u, v)) > 1e-3;
  EXPECT_EQ(wall_wrong, 0);
}

}  // namespace

TEST(DepthRenderer, DepthOnlyRenderEqualsTheDepthOfAFullRender)
{
  depth_render::DepthRenderer renderer;
  const depth_render::MeshId box = renderer.addMesh(cell_model::makeBox(Eigen::Vector3f(0.5f, 0.4f, 0.3f)));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.1, -0.05, 2.0);
  pose.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const depth_render::PinholeCamera camera{ 512, 424, 365.456, 365.456, 254.878, 205.395, 0.2, 8.0 };
  depth_render::RenderOutput full, depth_only;
  renderer.render(camera, Eigen::Isometry3d::Identity(), { { box, pose, 7 } }, full);
  renderer.render(camera, Eigen::Isometry3d::Identity(), { { box, pose, 7 } }, depth_only, false);
  EXPECT_TRUE(depth_only.labels.empty());
  ASSERT_EQ(depth_only.depth.size(), full.depth.size());
  EXPECT_EQ(cv::norm(full.depth, depth_only.depth, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(depth_only.depth), 1000);
}

TEST(DepthRenderer, RegionRenderEqualsThatPartOfAWholeImageRender)
{
  depth_render::DepthRenderer renderer;
  const depth_render::MeshId box = renderer.addMesh(cell_model::makeBox(Eigen::Vector3f(0.5f, 0.4f, 0.3f)));
  const depth_render::MeshId wall = renderer.addMesh(square(3.f));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0.1, -0.05, 2.0);
  pose.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const std::vector<Instance> scene{ { box, pose, 7 }, { wall, ::pose({ 0, 0, 3.5 }), 9 } };
  const depth_render::PinholeCamera camera{ 512, 424, 365.456, 365.456, 254.878, 205.395, 0.2, 8.0 };
  RenderOutput whole;
  renderer.render(camera, Eigen::Isometry3d::Identity(), scene, whole);
  // Regions across the box's silhouette, at the image's corners, and one reaching out of it.
  for (const cv::Rect region : { cv::Rect(200, 150, 97, 61), cv::Rect(0, 0, 40, 30), cv::Rect(470, 380, 42, 44),
                                 cv::Rect(480, 400, 100, 100) })
  {
    const cv::Rect inside = region & cv::Rect(0, 0, camera.width, camera.height);
    for (const bool with_labels : { true, false })
    {
      RenderOutput part;
      renderer.renderRegion(camera, Eigen::Isometry3d::Identity(), scene, region, part, with_labels);
      ASSERT_EQ(part.depth.size(), inside.size());
      EXPECT_EQ(cv::norm(part.depth, whole.depth(inside), cv::NORM_INF), 0.0) << region;
      if (with_labels)
        EXPECT_EQ(cv::countNonZero(part.labels != whole.labels(inside)), 0) << region;
      else
        EXPECT_TRUE(part.labels.empty());
    }
  }
  RenderOutput part;
  renderer.renderRegion(camera, Eigen::Isometry3d::Identity(), scene, cv::Rect(200, 150, 97, 61), part);
  EXPECT_GT(cv::countNonZero(part.labels == 7), 500);  // the box's edge crosses it
  EXPECT_GT(cv::countNonZero(part.labels == 9), 500);
  // Outside the image: nothing, no error; an unknown mesh is refused all the same.
  renderer.renderRegion(camera, Eigen::Isometry3d::Identity(), scene, cv::Rect(600, 0, 10, 10), part);
  EXPECT_TRUE(part.depth.empty());
  EXPECT_THROW(renderer.renderRegion(camera, Eigen::Isometry3d::Identity(), { { 99, pose, 7 } }, cv::Rect(600, 0, 10, 10), part),
               RenderError);
  // A whole-image render after a region one is whole again (the scissor is off).
  RenderOutput again;
  renderer.render(camera, Eigen::Isometry3d::Identity(), scene, again);
  EXPECT_EQ(cv::norm(again.depth, whole.depth, cv::NORM_INF), 0.0);
}
