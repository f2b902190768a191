#include "depth_safety/depth_distance.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace depth_safety
{
namespace
{

constexpr int kTile = 8;         // pixels per tile side
constexpr int kBlockTiles = 8;   // tiles per block side (64x64 pixels)
constexpr float kInf = std::numeric_limits<float>::infinity();

bool usable(const RobotPoint& p) { return std::isfinite(p.depth) && p.depth > 0.0f && std::isfinite(p.u) && std::isfinite(p.v); }

// Axis-aligned box in the camera frame.
struct Aabb
{
  float x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf, z0 = kInf, z1 = -kInf;
  void add(float x, float y, float z)
  {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    z0 = std::min(z0, z);
    z1 = std::max(z1, z);
  }
  void add(const Aabb& o)
  {
    x0 = std::min(x0, o.x0);
    x1 = std::max(x1, o.x1);
    y0 = std::min(y0, o.y0);
    y1 = std::max(y1, o.y1);
    z0 = std::min(z0, o.z0);
    z1 = std::max(z1, o.z1);
  }
};

inline float gap(float lo_a, float hi_a, float lo_b, float hi_b) { return std::max(0.0f, std::max(lo_b - hi_a, lo_a - hi_b)); }

}  // namespace

void DistanceConfig::validate() const
{
  if (!(rho_m > 0.0 && rho_m <= 2.0))
    throw std::invalid_argument("rho_m must be in (0, 2] m");
}

Occlusion occlusionFromString(const std::string& name)
{
  if (name == "robot_depth")
    return Occlusion::RobotDepth;
  if (name == "nearest_on_ray")
    return Occlusion::NearestOnRay;
  throw std::invalid_argument("occlusion '" + name + "' is not robot_depth or nearest_on_ray");
}

const char* toString(Occlusion occlusion) { return occlusion == Occlusion::RobotDepth ? "robot_depth" : "nearest_on_ray"; }

double pairDistance(const PinholeIntrinsics& k, const RobotPoint& p, int u_f, int v_f, float d_f, Occlusion occlusion,
                    double* effective_depth)
{
  const double dv = p.depth;
  double df = std::max<double>(d_f, dv);  // fig. 14: an obstacle in front is taken at the robot's depth
  if (occlusion == Occlusion::NearestOnRay)
  {
    // The ray of the obstacle pixel is t * (a, b, 1); its point nearest to P is at t = r.P / r.r,
    // and the occluded segment starts at t = d_f.
    const double a = (u_f - k.cx) / k.fx, b = (v_f - k.cy) / k.fy;
    const double px = (p.u - k.cx) * dv / k.fx, py = (p.v - k.cy) * dv / k.fy;
    df = std::max<double>(d_f, (a * px + b * py + dv) / (a * a + b * b + 1.0));
  }
  if (effective_depth)
    *effective_depth = df;
  const double vx = ((u_f - k.cx) * df - (p.u - k.cx) * dv) / k.fx;  // eq. 7
  const double vy = ((v_f - k.cy) * df - (p.v - k.cy) * dv) / k.fy;
  const double vz = df - dv;
  return std::sqrt(vx * vx + vy * vy + vz * vz);  // eq. 6
}

PixelWindow surveillanceWindow(const PinholeIntrinsics& k, const RobotPoint& p, double rho)
{
  PixelWindow w{ 0, k.width - 1, 0, k.height - 1 };
  const double z = p.depth;
  if (z - rho <= 1e-3)
    return w;  // the cube reaches the camera: anything in view may be within rho
  const double x = (p.u - k.cx) * z / k.fx, y = (p.v - k.cy) * z / k.fy;
  // X/Z is monotonic in X and in Z (Z > 0), so the extremes are at the cube's corners.
  const double zn = z - rho, zf = z + rho;
  const double a0 = std::min((x - rho) / zn, (x - rho) / zf), a1 = std::max((x + rho) / zn, (x + rho) / zf);
  const double b0 = std::min((y - rho) / zn, (y - rho) / zf), b1 = std::max((y + rho) / zn, (y + rho) / zf);
  // One pixel of slack each side against rounding: a larger window never changes the answer.
  w.u0 = std::max(0, static_cast<int>(std::floor(k.cx + k.fx * a0)) - 1);
  w.u1 = std::min(k.width - 1, static_cast<int>(std::ceil(k.cx + k.fx * a1)) + 1);
  w.v0 = std::max(0, static_cast<int>(std::floor(k.cy + k.fy * b0)) - 1);
  w.v1 = std::min(k.height - 1, static_cast<int>(std::ceil(k.cy + k.fy * b1)) + 1);
  return w;
}

void ObstacleConfig::validate() const
{
  if (!(max_depth_m > 0.0f && max_depth_m < 20.0f))
    throw std::invalid_argument("max_obstacle_depth_m must be in (0, 20) m");
  if (min_neighbours < 0 || min_neighbours > 8)
    throw std::invalid_argument("min_neighbours must be in [0, 8]");
  if (!(neighbour_tolerance_m > 0.0f && neighbour_tolerance_m < 1.0f))
    throw std::invalid_argument("neighbour_tolerance_m must be in (0, 1) m");
  if (fill_invalid_px < 0 || fill_invalid_px > 10)
    throw std::invalid_argument("fill_invalid_px must be in [0, 10]");
}

std::size_t removeSpeckles(ObstacleImage& o, const ObstacleConfig& config)
{
  if (config.min_neighbours <= 0)
    return 0;
  const int w = o.width, h = o.height;
  std::vector<std::uint8_t> keep(o.depth_m.size(), 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
    {
      const float d = o.at(u, v);
      if (!(d > 0.0f))
        continue;
      int support = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du)
        {
          const int uu = u + du, vv = v + dv;
          if ((du == 0 && dv == 0) || uu < 0 || vv < 0 || uu >= w || vv >= h)
            continue;
          const float n = o.at(uu, vv);
          support += (n > 0.0f && std::abs(n - d) <= config.neighbour_tolerance_m) ? 1 : 0;
        }
      keep[static_cast<std::size_t>(v) * w + u] = support >= config.min_neighbours ? 1 : 0;
    }
  std::size_t removed = 0;
  for (std::size_t i = 0; i < o.depth_m.size(); ++i)
    if (o.depth_m[i] > 0.0f && !keep[i])
    {
      o.depth_m[i] = 0.0f;
      ++removed;
    }
  return removed;
}

std::size_t fillInvalidNearObstacles(ObstacleImage& o, const std::vector<std::uint8_t>& invalid, const ObstacleConfig& config)
{
  if (config.fill_invalid_px <= 0)
    return 0;
  // The nearest obstacle depth within the radius: erosion (a minimum filter) with "no obstacle"
  // as +inf. OpenCV's is separable and vectorised.
  cv::Mat depth(o.height, o.width, CV_32FC1, o.depth_m.data());
  cv::Mat inf_free = depth.clone();
  inf_free.setTo(kInf, depth <= 0.0f);
  cv::Mat nearest;
  const int size = 2 * config.fill_invalid_px + 1;
  cv::erode(inf_free, nearest, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(size, size)), cv::Point(-1, -1), 1,
            cv::BORDER_CONSTANT, cv::Scalar(kInf));
  std::size_t filled = 0;
  for (int v = 0; v < o.height; ++v)
  {
    const float* n = nearest.ptr<float>(v);
    const std::uint8_t* bad = &invalid[static_cast<std::size_t>(v) * o.width];
    float* out = &o.depth_m[static_cast<std::size_t>(v) * o.width];
    for (int u = 0; u < o.width; ++u)
      if (bad[u] && n[u] < kInf)
      {
        out[u] = n[u];
        ++filled;
      }
  }
  return filled;
}

std::vector<RobotPoint> robotPointsFromImage(const cv::Mat& depth_m, const cv::Mat& link_labels)
{
  CV_Assert(depth_m.type() == CV_32FC1);
  CV_Assert(link_labels.empty() || (link_labels.type() == CV_16UC1 && link_labels.size() == depth_m.size()));
  std::vector<RobotPoint> points;
  for (int v = 0; v < depth_m.rows; ++v)
  {
    const float* d = depth_m.ptr<float>(v);
    const std::uint16_t* l = link_labels.empty() ? nullptr : link_labels.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth_m.cols; ++u)
      if (d[u] > 0.0f && std::isfinite(d[u]))
        points.push_back({ static_cast<float>(u), static_cast<float>(v), d[u],
                           static_cast<std::uint16_t>(l && l[u] > 0 ? l[u] - 1 : 0) });
  }
  return points;
}

void moveRobotPoints(const PinholeIntrinsics& k, const std::vector<RobotPoint>& in,
                     const std::vector<Eigen::Isometry3f>& new_T_old, std::vector<RobotPoint>& out)
{
  out.clear();
  out.reserve(in.size());
  const float fx = static_cast<float>(k.fx), fy = static_cast<float>(k.fy), cx = static_cast<float>(k.cx),
              cy = static_cast<float>(k.cy);
  for (const RobotPoint& p : in)
  {
    if (p.link >= new_T_old.size() || !usable(p))
      continue;
    const Eigen::Vector3f old((p.u - cx) * p.depth / fx, (p.v - cy) * p.depth / fy, p.depth);
    const Eigen::Vector3f moved = new_T_old[p.link] * old;
    if (!(moved.z() > 1e-3f))
      continue;
    out.push_back({ fx * moved.x() / moved.z() + cx, fy * moved.y() / moved.z() + cy, moved.z(), p.link });
  }
}

namespace
{

void fillResult(const PinholeIntrinsics& k, const RobotPoint& p, int u_f, int v_f, float d_f, double d, Occlusion occlusion,
                DistanceResult& r)
{
  r.found = true;
  r.distance_m = d;
  r.robot_point = Eigen::Vector3d((p.u - k.cx) * p.depth / k.fx, (p.v - k.cy) * p.depth / k.fy, p.depth);
  r.obstacle_point = Eigen::Vector3d((u_f - k.cx) * d_f / k.fx, (v_f - k.cy) * d_f / k.fy, d_f);
  double t = d_f;
  pairDistance(k, p, u_f, v_f, d_f, occlusion, &t);
  r.occluded = t != static_cast<double>(d_f);
  r.occluded_point = Eigen::Vector3d((u_f - k.cx) * t / k.fx, (v_f - k.cy) * t / k.fy, t);
  r.robot_link = p.link;
  r.obstacle_u = u_f;
  r.obstacle_v = v_f;
}

std::size_t countObstacles(const ObstacleImage& o)
{
  return static_cast<std::size_t>(std::count_if(o.depth_m.begin(), o.depth_m.end(), [](float d) { return d > 0.0f; }));
}

}  // namespace

DistanceResult referenceDistance(const PinholeIntrinsics& k, const DistanceConfig& config, const ObstacleImage& obstacles,
                                 const std::vector<RobotPoint>& robot)
{
  if (obstacles.width != k.width || obstacles.height != k.height)
    throw std::invalid_argument("referenceDistance: the obstacle image does not match the intrinsics");
  DistanceResult r;
  r.obstacle_pixels = countObstacles(obstacles);
  double best = config.rho_m;
  for (const RobotPoint& p : robot)
  {
    if (!usable(p))
      continue;
    ++r.robot_points;
    const PixelWindow w = surveillanceWindow(k, p, config.rho_m);
    for (int v = w.v0; v <= w.v1; ++v)
      for (int u = w.u0; u <= w.u1; ++u)
      {
        const float d_f = obstacles.at(u, v);
        if (!(d_f > 0.0f))
          continue;
        ++r.pairs_evaluated;
        const double d = pairDistance(k, p, u, v, d_f, config.occlusion);
        if (d < best || (!r.found && d <= best))
        {
          best = d;
          fillResult(k, p, u, v, d_f, d, config.occlusion, r);
        }
      }
  }
  return r;
}

FastDepthDistance::FastDepthDistance(const PinholeIntrinsics& intrinsics, const DistanceConfig& config)
  : k_(intrinsics), config_(config)
{
  k_.validate();
  config_.validate();
  tiles_x_ = (k_.width + kTile - 1) / kTile;
  tiles_y_ = (k_.height + kTile - 1) / kTile;
}

void FastDepthDistance::setObstacles(const ObstacleImage& obstacles)
{
  if (obstacles.width != k_.width || obstacles.height != k_.height ||
      obstacles.depth_m.size() != static_cast<std::size_t>(k_.width) * k_.height)
    throw std::invalid_argument("FastDepthDistance: the obstacle image does not match the intrinsics");
  const std::size_t n_tiles = static_cast<std::size_t>(tiles_x_) * tiles_y_;
  std::vector<std::uint32_t> count(n_tiles + 1, 0);
  for (int v = 0; v < k_.height; ++v)
    for (int u = 0; u < k_.width; ++u)
      if (obstacles.at(u, v) > 0.0f)
        ++count[(v / kTile) * tiles_x_ + u / kTile + 1];
  for (std::size_t i = 1; i <= n_tiles; ++i)
    count[i] += count[i - 1];
  obstacle_pixels_ = count[n_tiles];
  ray_a_.resize(obstacle_pixels_);
  inv_norm2_.resize(obstacle_pixels_);
  ray_b_.resize(obstacle_pixels_);
  depth_.resize(obstacle_pixels_);
  pixel_u_.resize(obstacle_pixels_);
  pixel_v_.resize(obstacle_pixels_);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (int v = 0; v < k_.height; ++v)
    for (int u = 0; u < k_.width; ++u)
    {
      const float d = obstacles.at(u, v);
      if (!(d > 0.0f))
        continue;
      const std::uint32_t i = fill[(v / kTile) * tiles_x_ + u / kTile]++;
      ray_a_[i] = static_cast<float>((u - k_.cx) / k_.fx);
      ray_b_[i] = static_cast<float>((v - k_.cy) / k_.fy);
      inv_norm2_[i] = 1.0f / (ray_a_[i] * ray_a_[i] + ray_b_[i] * ray_b_[i] + 1.0f);
      depth_[i] = d;
      pixel_u_[i] = u;
      pixel_v_[i] = v;
    }
  tiles_.clear();
  blocks_.clear();
  const int blocks_x = (tiles_x_ + kBlockTiles - 1) / kBlockTiles, blocks_y = (tiles_y_ + kBlockTiles - 1) / kBlockTiles;
  std::vector<int> block_of(static_cast<std::size_t>(blocks_x) * blocks_y, -1);
  for (int ty = 0; ty < tiles_y_; ++ty)
    for (int tx = 0; tx < tiles_x_; ++tx)
    {
      const std::size_t t = static_cast<std::size_t>(ty) * tiles_x_ + tx;
      if (count[t] == count[t + 1])
        continue;
      Tile tile{ { kInf, -kInf, kInf, -kInf, kInf, -kInf, kInf, -kInf }, count[t], count[t + 1] };
      for (std::uint32_t i = tile.begin; i < tile.end; ++i)
      {
        tile.box.a0 = std::min(tile.box.a0, ray_a_[i]);
        tile.box.a1 = std::max(tile.box.a1, ray_a_[i]);
        tile.box.b0 = std::min(tile.box.b0, ray_b_[i]);
        tile.box.b1 = std::max(tile.box.b1, ray_b_[i]);
        tile.box.d0 = std::min(tile.box.d0, depth_[i]);
        tile.box.d1 = std::max(tile.box.d1, depth_[i]);
        tile.box.n0 = std::min(tile.box.n0, inv_norm2_[i]);
        tile.box.n1 = std::max(tile.box.n1, inv_norm2_[i]);
      }
      const std::size_t b = static_cast<std::size_t>(ty / kBlockTiles) * blocks_x + tx / kBlockTiles;
      if (block_of[b] < 0)
      {
        block_of[b] = static_cast<int>(blocks_.size());
        blocks_.emplace_back();
        blocks_.back().box = tile.box;
      }
      Block& block = blocks_[block_of[b]];
      block.box = { std::min(block.box.a0, tile.box.a0), std::max(block.box.a1, tile.box.a1),
                    std::min(block.box.b0, tile.box.b0), std::max(block.box.b1, tile.box.b1),
                    std::min(block.box.d0, tile.box.d0), std::max(block.box.d1, tile.box.d1),
                    std::min(block.box.n0, tile.box.n0), std::max(block.box.n1, tile.box.n1) };
      block.tiles.push_back(static_cast<std::uint32_t>(tiles_.size()));
      block.a0.push_back(tile.box.a0);
      block.a1.push_back(tile.box.a1);
      block.b0.push_back(tile.box.b0);
      block.b1.push_back(tile.box.b1);
      block.d0.push_back(tile.box.d0);
      block.d1.push_back(tile.box.d1);
      block.n0.push_back(tile.box.n0);
      block.n1.push_back(tile.box.n1);
      tiles_.push_back(tile);
    }
  has_frame_ = true;
}

namespace
{

struct Interval
{
  float lo, hi;
};
inline Interval mul(Interval x, Interval y)
{
  const float a = x.lo * y.lo, b = x.lo * y.hi, c = x.hi * y.lo, d = x.hi * y.hi;
  return { std::min(std::min(a, b), std::min(c, d)), std::max(std::max(a, b), std::max(c, d)) };
}

// Squared lower bound on the distance between any robot point in `g` and any obstacle point of
// `box` after the occlusion rule: the effective depth t lies in [t0, t1] (RobotDepth: t =
// max(d_f, d_v); NearestOnRay: t = max(d_f, (a x + b y + z) / (a^2 + b^2 + 1)), bounded by
// interval arithmetic), and the effective point (a t, b t, t) in the box spanned by the extreme
// rays at t0 and t1.
template <typename BoxT>
inline float lowerBound2(const Aabb& g, const BoxT& box, Occlusion occlusion)
{
  float t0, t1;
  if (occlusion == Occlusion::RobotDepth)
  {
    t0 = std::max(box.d0, g.z0);
    t1 = std::max(box.d1, g.z1);
  }
  else
  {
    const Interval ax = mul({ box.a0, box.a1 }, { g.x0, g.x1 }), by = mul({ box.b0, box.b1 }, { g.y0, g.y1 });
    const Interval proj = mul({ ax.lo + by.lo + g.z0, ax.hi + by.hi + g.z1 }, { box.n0, box.n1 });
    t0 = std::max(box.d0, proj.lo);
    t1 = std::max(box.d1, proj.hi);
  }
  const float ox0 = std::min(box.a0 * t0, box.a0 * t1), ox1 = std::max(box.a1 * t0, box.a1 * t1);
  const float oy0 = std::min(box.b0 * t0, box.b0 * t1), oy1 = std::max(box.b1 * t0, box.b1 * t1);
  const float gx = gap(g.x0, g.x1, ox0, ox1), gy = gap(g.y0, g.y1, oy0, oy1), gz = gap(g.z0, g.z1, t0, t1);
  return gx * gx + gy * gy + gz * gz;
}

// lowerBound2 for every tile of a block at once (the same arithmetic, vectorised).
template <typename BlockT>
void tileBounds2(const Aabb& g, const BlockT& block, Occlusion occlusion, std::vector<float>& out)
{
  const std::size_t n = block.tiles.size();
  out.resize(n);
  const float* a0 = block.a0.data();
  const float* a1 = block.a1.data();
  const float* b0 = block.b0.data();
  const float* b1 = block.b1.data();
  const float* d0 = block.d0.data();
  const float* d1 = block.d1.data();
  const float* n0 = block.n0.data();
  const float* n1 = block.n1.data();
  float* o = out.data();
  const bool on_ray = occlusion == Occlusion::NearestOnRay;
  auto mn = [](float x, float y) { return x < y ? x : y; };
  auto mx = [](float x, float y) { return x > y ? x : y; };
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k)
  {
    float t0, t1;
    if (on_ray)
    {
      const float ax0 = mn(mn(a0[k] * g.x0, a0[k] * g.x1), mn(a1[k] * g.x0, a1[k] * g.x1));
      const float ax1 = mx(mx(a0[k] * g.x0, a0[k] * g.x1), mx(a1[k] * g.x0, a1[k] * g.x1));
      const float by0 = mn(mn(b0[k] * g.y0, b0[k] * g.y1), mn(b1[k] * g.y0, b1[k] * g.y1));
      const float by1 = mx(mx(b0[k] * g.y0, b0[k] * g.y1), mx(b1[k] * g.y0, b1[k] * g.y1));
      const float s0 = ax0 + by0 + g.z0, s1 = ax1 + by1 + g.z1;
      const float p0 = mn(mn(s0 * n0[k], s0 * n1[k]), mn(s1 * n0[k], s1 * n1[k]));
      const float p1 = mx(mx(s0 * n0[k], s0 * n1[k]), mx(s1 * n0[k], s1 * n1[k]));
      t0 = mx(d0[k], p0);
      t1 = mx(d1[k], p1);
    }
    else
    {
      t0 = mx(d0[k], g.z0);
      t1 = mx(d1[k], g.z1);
    }
    const float ox0 = mn(a0[k] * t0, a0[k] * t1), ox1 = mx(a1[k] * t0, a1[k] * t1);
    const float oy0 = mn(b0[k] * t0, b0[k] * t1), oy1 = mx(b1[k] * t0, b1[k] * t1);
    const float gx = mx(0.0f, mx(ox0 - g.x1, g.x0 - ox1));
    const float gy = mx(0.0f, mx(oy0 - g.y1, g.y0 - oy1));
    const float gz = mx(0.0f, mx(t0 - g.z1, g.z0 - t1));
    o[k] = gx * gx + gy * gy + gz * gz;
  }
}

// A float bound is compared with a double best: keep a relative and absolute slack, so that a
// rounding error in the bound never prunes the true minimum.
inline bool mayBeat(float bound2, double best2) { return bound2 * (1.0f - 1e-4f) - 1e-8f <= best2; }

}  // namespace

DistanceResult FastDepthDistance::compute(const std::vector<RobotPoint>& robot)
{
  if (!has_frame_)
    throw std::logic_error("FastDepthDistance::compute before setObstacles");
  DistanceResult r;
  r.obstacle_pixels = obstacle_pixels_;
  const float fx = static_cast<float>(k_.fx), fy = static_cast<float>(k_.fy), cx = static_cast<float>(k_.cx),
              cy = static_cast<float>(k_.cy);

  // Bin the robot points into 8x8-pixel groups (counting sort on the tile of their pixel).
  const std::size_t n_bins = static_cast<std::size_t>(tiles_x_) * tiles_y_;
  bin_start_.assign(n_bins + 1, 0);
  std::vector<std::uint32_t>& order = order_;
  order.resize(robot.size());
  auto binOf = [&](const RobotPoint& p) {
    const int tx = std::clamp(static_cast<int>(std::lround(p.u)) / kTile, 0, tiles_x_ - 1);
    const int ty = std::clamp(static_cast<int>(std::lround(p.v)) / kTile, 0, tiles_y_ - 1);
    return static_cast<std::size_t>(ty) * tiles_x_ + tx;
  };
  for (const RobotPoint& p : robot)
    if (usable(p))
    {
      ++bin_start_[binOf(p) + 1];
      ++r.robot_points;
    }
  for (std::size_t i = 1; i <= n_bins; ++i)
    bin_start_[i] += bin_start_[i - 1];
  {
    std::vector<std::uint32_t> fill(bin_start_.begin(), bin_start_.end() - 1);
    for (std::uint32_t i = 0; i < robot.size(); ++i)
      if (usable(robot[i]))
        order[fill[binOf(robot[i])]++] = i;
  }
  const std::size_t n = r.robot_points;
  px_.resize(n);
  py_.resize(n);
  pz_.resize(n);
  for (std::size_t j = 0; j < n; ++j)
  {
    const RobotPoint& p = robot[order[j]];
    px_[j] = (p.u - cx) * p.depth / fx;
    py_[j] = (p.v - cy) * p.depth / fy;
    pz_[j] = p.depth;
  }
  struct Group
  {
    Aabb box;
    std::uint32_t begin, end;
  };
  std::vector<Group> groups;
  Aabb all;
  for (std::size_t b = 0; b < n_bins; ++b)
  {
    if (bin_start_[b] == bin_start_[b + 1])
      continue;
    Group g{ {}, bin_start_[b], bin_start_[b + 1] };
    for (std::uint32_t j = g.begin; j < g.end; ++j)
      g.box.add(px_[j], py_[j], pz_[j]);
    all.add(g.box);
    groups.push_back(g);
  }
  if (groups.empty() || obstacle_pixels_ == 0)
    return r;

  const double rho2 = config_.rho_m * config_.rho_m;
  // Candidate (group, block) pairs whose bound is within rho; visited nearest first, each block
  // then expanded into its tiles (nearest first), everything pruned by the best distance so far.
  std::vector<Candidate>& group_blocks = group_blocks_;
  std::vector<Candidate>& group_tiles = group_tiles_;
  group_blocks.clear();
  std::vector<std::uint32_t> near_blocks;
  for (std::uint32_t b = 0; b < blocks_.size(); ++b)
    if (mayBeat(lowerBound2(all, blocks_[b].box, config_.occlusion), rho2))
      near_blocks.push_back(b);
  for (std::uint32_t gi = 0; gi < groups.size(); ++gi)
    for (std::uint32_t b : near_blocks)
    {
      const float b2 = lowerBound2(groups[gi].box, blocks_[b].box, config_.occlusion);
      if (mayBeat(b2, rho2))
        group_blocks.push_back({ b2, gi, b });
    }
  double best2 = rho2;
  const RobotPoint* best_p = nullptr;
  auto evaluate = [&](const Candidate& c) {
    const Group& g = groups[c.group];
    const Tile& tile = tiles_[c.item];
    const float* a = ray_a_.data();
    const float* b = ray_b_.data();
    const float* d = depth_.data();
    const float* inv_n = inv_norm2_.data();
    const bool on_ray = config_.occlusion == Occlusion::NearestOnRay;
    for (std::uint32_t j = g.begin; j < g.end; ++j)
    {
      const float x = px_[j], y = py_[j], z = pz_[j];
      Aabb point;
      point.add(x, y, z);
      if (!mayBeat(lowerBound2(point, tile.box, config_.occlusion), best2))
        continue;
      float m = kInf;
      if (on_ray)
      {
#pragma omp simd reduction(min : m)
        for (std::uint32_t i = tile.begin; i < tile.end; ++i)
        {
          const float nearest = (a[i] * x + b[i] * y + z) * inv_n[i];
          const float t = d[i] > nearest ? d[i] : nearest;
          const float dx = a[i] * t - x, dy = b[i] * t - y, dz = t - z;
          const float s = dx * dx + dy * dy + dz * dz;
          m = s < m ? s : m;
        }
      }
      else
      {
#pragma omp simd reduction(min : m)
        for (std::uint32_t i = tile.begin; i < tile.end; ++i)
        {
          const float t = d[i] > z ? d[i] : z;
          const float dx = a[i] * t - x, dy = b[i] * t - y, dz = t - z;
          const float s = dx * dx + dy * dy + dz * dz;
          m = s < m ? s : m;
        }
      }
      r.pairs_evaluated += tile.end - tile.begin;
      if (!mayBeat(m, best2))
        continue;
      // Confirm in double with the one definition of the distance, for the pixels that may win.
      const RobotPoint& p = robot[order[j]];
      for (std::uint32_t i = tile.begin; i < tile.end; ++i)
      {
        const float t = on_ray ? std::max(d[i], (a[i] * x + b[i] * y + z) * inv_n[i]) : std::max(d[i], z);
        const float dx = a[i] * t - x, dy = b[i] * t - y, dz = t - z;
        if (!mayBeat(dx * dx + dy * dy + dz * dz, best2))
          continue;
        const double dist = pairDistance(k_, p, pixel_u_[i], pixel_v_[i], depth_[i], config_.occlusion);
        const double d2 = dist * dist;
        if (d2 < best2 || (best_p == nullptr && dist <= config_.rho_m))
        {
          best2 = d2;
          best_p = &p;
          fillResult(k_, p, pixel_u_[i], pixel_v_[i], depth_[i], dist, config_.occlusion, r);
        }
      }
    }
  };
  auto by_bound = [](const Candidate& x, const Candidate& y) { return x.bound2 < y.bound2; };
  std::sort(group_blocks.begin(), group_blocks.end(), by_bound);
  for (const Candidate& gb : group_blocks)
  {
    if (!mayBeat(gb.bound2, best2) || (best_p != nullptr && best2 == 0.0))
      break;  // (a distance of exactly 0 cannot be beaten)
    group_tiles.clear();
    const Block& block = blocks_[gb.item];
    tileBounds2(groups[gb.group].box, block, config_.occlusion, tile_bounds_);
    for (std::size_t k = 0; k < block.tiles.size(); ++k)
      if (mayBeat(tile_bounds_[k], best2))
        group_tiles.push_back({ tile_bounds_[k], gb.group, block.tiles[k] });
    std::sort(group_tiles.begin(), group_tiles.end(), by_bound);
    for (const Candidate& gt : group_tiles)
    {
      if (!mayBeat(gt.bound2, best2))
        break;
      evaluate(gt);
    }
  }
  return r;
}

}  // namespace depth_safety
