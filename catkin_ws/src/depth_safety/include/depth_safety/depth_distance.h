// Robot-obstacle distance in depth space (paper section 6.2, eqs. 6-9).
//
// Inputs are in depth space: robot points P = (u_v, v_v, d_v) from the virtual depth image (or
// re-projected at newer joint angles, so u, v need not be integers), and obstacle pixels
// O = (u_f, v_f, d_f) of the filtered depth image. Pixel coordinates follow OpenCV (pixel centres
// at integers); depths are metres along the optical z axis of the camera (REP 103 optical frame).
//
// The distance of a pair is eqs. 6-7 with an occlusion rule (fig. 14), because whatever lies behind
// an obstacle pixel is unseen:
//  - Occlusion::RobotDepth, the paper's rule: an obstacle point in front of the robot point
//    (d_f < d_v) is taken at depth d_v.
//  - Occlusion::NearestOnRay (default): the obstacle is taken at the point of its occluded segment
//    (its pixel's ray from depth d_f on) nearest to the robot point, which is what the paper says
//    the rule is for ("the minimum distance with respect to the occluded points in the gray area").
//    Never larger than the paper's value; the two differ when the ray is oblique to the line of
//    sight of the robot point, e.g. a hand hidden behind the body of a person seen from behind
//    (measured in README: the paper's rule overestimates there by up to 7 cm).
// d_near is the minimum over every robot point P and every obstacle pixel O whose distance is at
// most rho (the half side of the surveillance cube of eq. 8). The surveillance window used for the
// search is the pixel bounding box of the projected cube [P - rho, P + rho] (every corner), which
// contains every O within rho of P in 3-D, also when O is nearer to the camera than P. The paper's
// window (eq. 8, x_s = rho f/(d_v - rho) with side x_s) holds only on the optical axis; it misses
// obstacles off axis and nearer than P, so it is not used.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cell_model/depth_traits.h"
#include "cell_model/pinhole.h"

namespace depth_safety
{

/// The camera model (cell_model/pinhole.h).
using cell_model::PinholeIntrinsics;

/// One robot point in depth space. link: index of the robot link it belongs to (caller's table).
struct RobotPoint
{
  float u = 0, v = 0;  ///< pixel coordinates (need not be integers)
  float depth = 0;     ///< d_v, metres, > 0
  std::uint16_t link = 0;
};

/// The obstacles of one filtered frame: depth in metres per pixel, 0 where there is no obstacle
/// (robot, background, invalid, beyond range). Row-major, width * height.
struct ObstacleImage
{
  int width = 0, height = 0;
  std::vector<float> depth_m;
  float at(int u, int v) const { return depth_m[static_cast<std::size_t>(v) * width + u]; }
};

/// Which pixels of a filtered image are obstacles.
struct ObstacleConfig
{
  /// Valid pixels nearer than this (m) are obstacles: the filter writes the robot and the
  /// background at its maximum depth, which must lie beyond this.
  float max_depth_m = 4.49f;
  /// Speckle removal: an obstacle pixel needs at least this many of its 8 neighbours to be
  /// obstacles within `neighbour_tolerance_m` of its depth. Removes isolated outliers (grazing
  /// surfaces, flying pixels) that would otherwise stop the robot; thin objects (under about
  /// 3 pixels, 3 cm at 3.3 m) go with them. 0 disables it.
  int min_neighbours = 3;
  float neighbour_tolerance_m = 0.05f;
  /// Invalid pixels within this many pixels of an obstacle pixel are taken as obstacles at the
  /// nearest such depth: a depth camera drops the pixels at an object's silhouette and on thin or
  /// edge-on parts (a hand seen from the side), which are then unseen, not empty. 0 disables it.
  int fill_invalid_px = 2;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// Removes obstacle pixels with fewer than `config.min_neighbours` supporting neighbours.
/// Returns the number removed.
std::size_t removeSpeckles(ObstacleImage& obstacles, const ObstacleConfig& config);

/// Marks the invalid pixels (`invalid`: 1 per invalid pixel, row-major) within
/// `config.fill_invalid_px` of an obstacle as obstacles at the nearest obstacle depth there.
/// Returns the number filled.
std::size_t fillInvalidNearObstacles(ObstacleImage& obstacles, const std::vector<std::uint8_t>& invalid,
                                     const ObstacleConfig& config);

/// Counts of what obstaclesFromFiltered() did.
struct ObstacleStats
{
  std::size_t speckles = 0;  ///< obstacle pixels removed as isolated
  std::size_t filled = 0;    ///< invalid pixels taken as obstacles
};

/// Obstacle pixels from a filtered depth image in either REP 118 encoding (`step` in bytes):
/// speckles removed, then invalid pixels beside obstacles filled.
template <typename T>
ObstacleImage obstaclesFromFiltered(const T* data, std::size_t step, int width, int height, const ObstacleConfig& config,
                                    ObstacleStats* stats = nullptr)
{
  ObstacleImage out;
  out.width = width;
  out.height = height;
  out.depth_m.assign(static_cast<std::size_t>(width) * height, 0.0f);
  std::vector<std::uint8_t> invalid(out.depth_m.size(), 0);
  for (int v = 0; v < height; ++v)
  {
    const T* row = reinterpret_cast<const T*>(reinterpret_cast<const std::uint8_t*>(data) + v * step);
    float* o = &out.depth_m[static_cast<std::size_t>(v) * width];
    for (int u = 0; u < width; ++u)
    {
      if (!cell_model::DepthTraits<T>::valid(row[u]))
      {
        invalid[static_cast<std::size_t>(v) * width + u] = 1;
        continue;
      }
      const float d = cell_model::DepthTraits<T>::toMetres(row[u]);
      o[u] = d < config.max_depth_m ? d : 0.0f;
    }
  }
  ObstacleStats s;
  s.speckles = removeSpeckles(out, config);
  s.filled = fillInvalidNearObstacles(out, invalid, config);
  if (stats)
    *stats = s;
  return out;
}

/// The robot points of a virtual robot image: every pixel with a robot depth (> 0, not NaN).
/// depth_m: CV_32FC1 metres; link_labels: CV_16UC1, 1 + link index (0 = none), or empty (link 0).
std::vector<RobotPoint> robotPointsFromImage(const cv::Mat& depth_m, const cv::Mat& link_labels);

/// The robot points re-projected after the robot moved: `new_T_old[link]` maps a point of that
/// link from its old to its new position, both in the camera's optical frame (an identity for a
/// link that did not move). Points whose link has no motion, or that end behind the camera, are
/// dropped. Without re-rendering, surfaces that newly come into view are missing: used only for
/// the small motions between two camera frames.
void moveRobotPoints(const PinholeIntrinsics& k, const std::vector<RobotPoint>& in,
                     const std::vector<Eigen::Isometry3f>& new_T_old, std::vector<RobotPoint>& out);

enum class Occlusion
{
  RobotDepth,    ///< the paper's rule: d_f < d_v is taken as d_f = d_v
  NearestOnRay,  ///< the nearest point of the occluded segment of the obstacle's ray
};

struct DistanceConfig
{
  double rho_m = 0.5;  ///< half side of the surveillance cube (eq. 8), metres
  Occlusion occlusion = Occlusion::NearestOnRay;
  void validate() const;
};

/// "robot_depth" / "nearest_on_ray"; throws std::invalid_argument naming the value otherwise.
Occlusion occlusionFromString(const std::string& name);
const char* toString(Occlusion occlusion);

/// The answer for one camera and one robot pose.
struct DistanceResult
{
  bool found = false;  ///< an obstacle lies within rho of the robot
  double distance_m = std::numeric_limits<double>::infinity();  ///< d_near (eq. 6), +inf when !found
  Eigen::Vector3d robot_point = Eigen::Vector3d::Zero();     ///< camera optical frame, metres
  Eigen::Vector3d obstacle_point = Eigen::Vector3d::Zero();  ///< as measured (before the occlusion rule)
  bool occluded = false;         ///< the occlusion rule moved the obstacle point along its ray
  Eigen::Vector3d occluded_point = Eigen::Vector3d::Zero();  ///< where it was taken (camera frame)
  int robot_link = -1;           ///< RobotPoint::link of the closest robot point
  int obstacle_u = -1, obstacle_v = -1;  ///< pixel of the closest obstacle point
  std::size_t obstacle_pixels = 0;  ///< obstacle pixels of the frame (every one is considered)
  std::size_t robot_points = 0;
  std::size_t pairs_evaluated = 0;  ///< work done (implementation-specific)
};

/// Distance of eqs. 6-7 between robot point p and obstacle pixel (u_f, v_f) at depth d_f, with
/// the occlusion rule. Double precision; the one definition both implementations use.
/// `effective_depth` (optional): the depth the obstacle was taken at.
double pairDistance(const PinholeIntrinsics& k, const RobotPoint& p, int u_f, int v_f, float d_f,
                    Occlusion occlusion = Occlusion::NearestOnRay, double* effective_depth = nullptr);

/// The conservative surveillance window of eq. 9 for robot point p: the pixel bounding box
/// (inclusive, clamped to the image) of the projection of the cube of half side rho around p.
/// When the cube reaches the camera plane the window is the whole image.
struct PixelWindow
{
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;
};
PixelWindow surveillanceWindow(const PinholeIntrinsics& k, const RobotPoint& p, double rho_m);

/// Reference implementation: for every robot point, every obstacle pixel of its surveillance
/// window, eqs. 6-7. Obviously correct and slow (the benchmark's baseline).
DistanceResult referenceDistance(const PinholeIntrinsics& k, const DistanceConfig& config, const ObstacleImage& obstacles,
                                 const std::vector<RobotPoint>& robot);

/// Fast implementation, same answer: obstacle pixels are binned once per frame into 8x8-pixel
/// tiles and 64x64 blocks with their depth ranges; robot points are binned per call. Pairs of
/// bins are bounded from below by the distance of boxes that hold every (occlusion-adjusted)
/// point, visited nearest first and pruned by the best distance so far; inside a pair of bins the
/// distances are computed in float and confirmed in double. setObstacles() once per frame, then
/// compute() for every robot pose (the 200 Hz recomputation reuses the frame's bins).
/// Not thread-safe; one instance per camera.
class FastDepthDistance
{
public:
  FastDepthDistance(const PinholeIntrinsics& intrinsics, const DistanceConfig& config);
  void setObstacles(const ObstacleImage& obstacles);  ///< size must match the intrinsics
  DistanceResult compute(const std::vector<RobotPoint>& robot);
  bool hasObstacles() const { return has_frame_; }

private:
  struct Box
  {
    float a0, a1, b0, b1;  ///< ray slopes (u - cx)/fx, (v - cy)/fy of the pixels' centres
    float d0, d1;          ///< depth range of the obstacle pixels, metres
    float n0, n1;          ///< range of 1 / (a^2 + b^2 + 1)
  };
  struct Tile
  {
    Box box;
    std::uint32_t begin, end;  ///< obstacle pixels [begin, end) in the SoA arrays
  };
  struct Block
  {
    Box box;
    std::vector<std::uint32_t> tiles;  ///< non-empty tiles
    std::vector<float> a0, a1, b0, b1, d0, d1, n0, n1;  ///< their boxes, SoA for the vectorised bound
  };
  PinholeIntrinsics k_;
  DistanceConfig config_;
  bool has_frame_ = false;
  std::size_t obstacle_pixels_ = 0;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<float> ray_a_, ray_b_, depth_, inv_norm2_;  // obstacle pixels, SoA, grouped by tile
  std::vector<std::int32_t> pixel_u_, pixel_v_;
  std::vector<Tile> tiles_;
  std::vector<Block> blocks_;  // non-empty blocks
  // Per-call scratch (kept to avoid reallocation at 200 Hz).
  struct Candidate
  {
    float bound2;
    std::uint32_t group, item;  // item: a block, or a tile
  };
  std::vector<std::uint32_t> order_, bin_start_;
  std::vector<float> px_, py_, pz_;
  std::vector<Candidate> group_blocks_, group_tiles_;
  std::vector<float> tile_bounds_;
};

}  // namespace depth_safety
