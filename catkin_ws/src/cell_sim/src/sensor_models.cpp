#include "cell_sim/sensor_models.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace cell_sim
{
namespace
{

// Inverse CDF of the standard normal at (i + 0.5) / N, so that uniform indices give normal samples.
const std::vector<float>& normalTable()
{
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (std::size_t i = 0; i < t.size(); ++i)
    {
      const double p = (static_cast<double>(i) + 0.5) / static_cast<double>(t.size());
      double lo = -8.0, hi = 8.0;
      for (int k = 0; k < 60; ++k)  // bisection: plenty for float precision, done once
      {
        const double mid = 0.5 * (lo + hi);
        if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p)
          lo = mid;
        else
          hi = mid;
      }
      t[i] = static_cast<float>(0.5 * (lo + hi));
    }
    return t;
  }();
  return table;
}

void requireNonNegative(double v, const char* name)
{
  if (!(v >= 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string("sensor model '") + name + "' must be >= 0");
}

}  // namespace

FastRandom::FastRandom(std::uint64_t seed)
{
  // The increment passes through an empty asm, which the optimiser cannot see through: GCC 12.2
  // at -O2 compiled the plain `seed * A + B` inlined into DepthNoiseModel's constructor (after
  // if-conversion of the zero check, in peephole2) as `seed * A + &intrinsics`, so that the stream
  // depended on where the intrinsics lay in memory. The test TheSameSeedGivesTheSameFrames... holds it.
  std::uint64_t increment = 0x2545F4914F6CDD1Dull;
  asm("" : "+r"(increment));
  state_ = seed * 0x9E3779B97F4A7C15ull + increment;
  if (state_ == 0)
    state_ = increment;
}

std::uint64_t FastRandom::next()
{
  state_ ^= state_ >> 12;
  state_ ^= state_ << 25;
  state_ ^= state_ >> 27;
  return state_ * 0x2545F4914F6CDD1Dull;
}

double FastRandom::uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }

float FastRandom::normal()
{
  // 65536 equiprobable quantiles of the standard normal: indexing them with random bits gives
  // normal samples at the cost of one table read.
  return normalTable()[static_cast<std::size_t>(next() >> 48)];
}

void DepthNoiseConfig::validate() const
{
  requireNonNegative(min_range_m, "min_range_m");
  if (!(max_range_m > min_range_m))
    throw std::invalid_argument("sensor model 'max_range_m' must be > min_range_m");
  requireNonNegative(lateral_noise_px, "lateral_noise_px");
  if (!(edge_jump_m_per_m > 0.0))
    throw std::invalid_argument("sensor model 'edge_jump_m_per_m' must be > 0");
  if (!(max_incidence_deg > 0.0 && max_incidence_deg < 90.0))
    throw std::invalid_argument("sensor model 'max_incidence_deg' must be in (0, 90)");
}

void ScanNoiseConfig::validate() const
{
  requireNonNegative(range_min_m, "range_min_m");
  if (!(range_max_m > range_min_m))
    throw std::invalid_argument("scanner 'range_max_m' must be > range_min_m");
  requireNonNegative(range_sigma_m, "range_sigma_m");
}

double kinectAxialSigma(double z_m, double theta_rad)
{
  const double theta = std::min(std::abs(theta_rad), M_PI / 2 - 1e-3);
  const double grazing = theta * theta / ((M_PI / 2 - theta) * (M_PI / 2 - theta));
  const double sigma_mm = 1.5 - 0.5 * z_m + 0.3 * z_m * z_m + 0.1 * std::pow(z_m, 1.5) * grazing;
  return std::max(0.0, sigma_mm) * 1e-3;
}

namespace
{

constexpr float kDrop = -1.0f;     // the pixel comes out invalid
constexpr float kCompute = -2.0f;  // (background) the pixel needs the whole computation

}  // namespace

DepthNoiseModel::DepthNoiseModel(const DepthNoiseConfig& config, const cell_model::PinholeIntrinsics& intrinsics, std::uint64_t seed)
  : config_(config), intrinsics_(intrinsics), random_(seed), normal_table_(normalTable().data())
{
  config_.validate();
  // Rounded lateral offsets for the 65536 equiprobable normal quantiles, clipped to the band.
  lateral_offsets_.resize(65536);
  band_ = static_cast<int>(std::ceil(2.0 * config_.lateral_noise_px));
  for (std::size_t i = 0; i < lateral_offsets_.size(); ++i)
    lateral_offsets_[i] = static_cast<std::int8_t>(
        std::clamp(static_cast<int>(std::lround(normalTable()[i] * config_.lateral_noise_px)), -band_, band_));
  grazing_table_.resize(kGrazingBins);
  for (std::size_t i = 0; i < kGrazingBins; ++i)
  {
    const double cos2 = static_cast<double>(i) / (kGrazingBins - 1);
    const double theta = std::min(std::acos(std::sqrt(cos2)), M_PI / 2 - 1e-3);
    grazing_table_[i] = theta * theta / ((M_PI / 2 - theta) * (M_PI / 2 - theta));
  }
  if (intrinsics_.width <= 0 || intrinsics_.height <= 0 || !(intrinsics_.fx > 0) || !(intrinsics_.fy > 0))
    throw std::invalid_argument("depth noise model: camera intrinsics must be positive");
  // Rays per column and row, and the constants of the per-pixel loop, in float.
  ray_x_.resize(static_cast<std::size_t>(intrinsics_.width));
  for (int u = 0; u < intrinsics_.width; ++u)
    ray_x_[static_cast<std::size_t>(u)] = static_cast<float>((u - intrinsics_.cx) / intrinsics_.fx);
  ray_y_.resize(static_cast<std::size_t>(intrinsics_.height));
  for (int v = 0; v < intrinsics_.height; ++v)
    ray_y_[static_cast<std::size_t>(v)] = static_cast<float>((v - intrinsics_.cy) / intrinsics_.fy);
  inv_fx_ = static_cast<float>(1.0 / intrinsics_.fx);
  inv_fy_ = static_cast<float>(1.0 / intrinsics_.fy);
  const float cos_max = static_cast<float>(std::cos(config_.max_incidence_deg * M_PI / 180.0));
  cos2_max_ = cos_max * cos_max;
  jump_ = static_cast<float>(config_.edge_jump_m_per_m);
  z_min_ = static_cast<float>(config_.min_range_m);
  z_max_ = static_cast<float>(config_.max_range_m);
}

void DepthNoiseModel::markEdges(const cv::Mat& ideal, const cv::Rect& rect)
{
  // A pixel is on an edge when its depth jumps against its right or lower neighbour, or when its
  // left or upper neighbour's depth jumps against it: a jump by more than edge_jump_m_per_m times
  // the larger depth, or between a surface and none.
  const int w = ideal.cols, h = ideal.rows;
  const float jump = jump_;
  const auto jumps = [jump](float a, float b) {
    return ((a == 0.0f) != (b == 0.0f)) | (std::abs(a - b) > jump * std::max(a, b));
  };
  for (int v = rect.y; v < rect.y + rect.height; ++v)
  {
    const float* row = ideal.ptr<float>(v);
    const float* above = v > 0 ? ideal.ptr<float>(v - 1) : nullptr;
    const float* below = v + 1 < h ? ideal.ptr<float>(v + 1) : nullptr;
    uchar* e = edges_.ptr<uchar>(v);
    for (int u = rect.x; u < rect.x + rect.width; ++u)
    {
      const float z = row[u];
      bool edge = (u + 1 < w && jumps(z, row[u + 1])) | (u > 0 && jumps(row[u - 1], z));
      edge |= (below && jumps(z, below[u])) | (above && jumps(above[u], z));
      e[u] = edge ? 1 : 0;
    }
  }
}

void DepthNoiseModel::dilateEdges(const cv::Rect& rect)
{
  // The band around the discontinuities where the silhouette jitters (lateral noise): pixels
  // there take the depth of a randomly displaced neighbour.
  // Flying pixels (mixed depths the driver drops) lie at the true discontinuity, a pixel or two
  // wide; the jittered band beyond it keeps valid depths of displaced neighbours (a ragged
  // silhouette). Invalidating the whole band would erase small objects such as hands.
  // Within `rect` only (the rest stays as it is): a view of edges_ reads its neighbours beyond
  // the view, as a dilation of the whole image would.
  near_edge_.create(edges_.rows, edges_.cols, CV_8UC1);
  flying_zone_.create(edges_.rows, edges_.cols, CV_8UC1);
  if (rect.empty())
    return;
  cv::Mat near_part, flying_part;
  if (band_ > 0)
    cv::dilate(edges_(rect), near_part, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * band_ + 1, 2 * band_ + 1)));
  else
    near_part = cv::Mat::zeros(rect.height, rect.width, CV_8UC1);
  cv::dilate(edges_(rect), flying_part, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  near_part.copyTo(near_edge_(rect));
  flying_part.copyTo(flying_zone_(rect));
}

void DepthNoiseModel::jitter(const cv::Mat& ideal)
{
  const int w = ideal.cols, h = ideal.rows;
  ideal.copyTo(jittered_);
  for (int v = 0; v < h; ++v)
  {
    const uchar* near = near_edge_.ptr<uchar>(v);
    float* j = jittered_.ptr<float>(v);
    for (int u = 0; u < w; ++u)
    {
      if (!near[u])
      {
        // Most of a row is far from any edge: skip it eight pixels at a time.
        std::uint64_t eight = 0;
        while (u + 8 <= w && (std::memcpy(&eight, near + u, 8), eight == 0))
          u += 8;
        if (u >= w || !near[u])
          continue;
      }
      // One random draw gives both pixel offsets, from a table of rounded N(0, lateral sigma).
      const std::uint64_t r = random_.next();
      const int du = lateral_offsets_[r & 0xFFFF];
      const int dv = lateral_offsets_[(r >> 16) & 0xFFFF];
      j[u] = ideal.ptr<float>(std::clamp(v + dv, 0, h - 1))[std::clamp(u + du, 0, w - 1)];
    }
  }
}

inline float DepthNoiseModel::pixelSigma(int u, int v) const
{
  // Validity (range, flying pixels, grazing angle) and the axial noise from the incidence angle,
  // estimated from the back-projected neighbours. Float math, rays precomputed, no square roots.
  const int w = jittered_.cols, h = jittered_.rows;
  const float* row = jittered_.ptr<float>(v);
  const float z = row[u];
  if (!(z >= z_min_ && z <= z_max_))
    return kDrop;
  const float zl = row[std::max(u - 1, 0)], zr = row[std::min(u + 1, w - 1)];
  const float zu = jittered_.ptr<float>(std::max(v - 1, 0))[u], zd = jittered_.ptr<float>(std::min(v + 1, h - 1))[u];
  const float limit = jump_ * z;
  const bool discontinuous = zl == 0.0f || zr == 0.0f || zu == 0.0f || zd == 0.0f || std::abs(zl - z) > limit ||
                             std::abs(zr - z) > limit || std::abs(zu - z) > limit || std::abs(zd - z) > limit;
  if (discontinuous && flying_zone_.ptr<uchar>(v)[u])
    return kDrop;  // a flying pixel at a discontinuity: the driver's filters drop it
  if (discontinuous)
  {
    // A jittered silhouette pixel: its depth is a neighbour's; the tangent estimate across the
    // jump means nothing, so only the distance term of the noise applies.
    return std::max(0.0f, 1.5f - 0.5f * z + 0.3f * z * z) * 1e-3f;
  }
  // Surface tangents per pixel step: derivatives of the back-projection (x z, y z, z).
  const float x = ray_x_[static_cast<std::size_t>(u)], y = ray_y_[static_cast<std::size_t>(v)];
  const float dzdu = 0.5f * (zr - zl), dzdv = 0.5f * (zd - zu);
  const float tu0 = x * dzdu + z * inv_fx_, tu1 = y * dzdu, tu2 = dzdu;
  const float tv0 = x * dzdv, tv1 = y * dzdv + z * inv_fy_, tv2 = dzdv;
  const float n0 = tu1 * tv2 - tu2 * tv1, n1 = tu2 * tv0 - tu0 * tv2, n2 = tu0 * tv1 - tu1 * tv0;
  const float dot = n0 * x + n1 * y + n2;
  const float nn = n0 * n0 + n1 * n1 + n2 * n2;
  const float cos2 = nn > 0.0f ? (dot * dot) / (nn * (x * x + y * y + 1.0f)) : 1.0f;
  if (!(cos2 >= cos2_max_))
    return kDrop;  // grazing incidence (or a degenerate neighbourhood)
  // kinectAxialSigma() with the angle term tabulated over cos^2(theta).
  const float bins = static_cast<float>(kGrazingBins - 1);
  const float grazing = grazing_table_[static_cast<std::size_t>(std::min(cos2, 1.0f) * bins + 0.5f)];
  const float sigma_mm = 1.5f - 0.5f * z + 0.3f * z * z + 0.1f * z * std::sqrt(z) * grazing;
  return std::max(0.0f, sigma_mm) * 1e-3f;
}

void DepthNoiseModel::finish(const cv::Mat& ideal, cv::Mat& out, const cv::Rect& full_rect, bool use_background)
{
  // Every pixel in raster order, one normal draw per valid pixel: the same draws whichever way a
  // pixel's sigma was found.
  const int w = ideal.cols, h = ideal.rows;
  out.create(h, w, CV_32FC1);
  const bool axial = config_.axial_noise;
  for (int v = 0; v < h; ++v)
  {
    const float* j = jittered_.ptr<float>(v);
    const float* background = use_background ? background_sigma_.ptr<float>(v) : nullptr;
    float* o = out.ptr<float>(v);
    const auto emit = [&](int u, float sigma) {
      if (sigma < 0.0f)
        o[u] = 0.0f;
      else
        o[u] = axial ? j[u] + sigma * normal_table_[static_cast<std::size_t>(random_.next() >> 48)] : j[u];
    };
    const auto computed = [&](int from, int to) {
      for (int u = from; u < to; ++u)
        emit(u, pixelSigma(u, v));
    };
    const auto cached = [&](int from, int to) {
      for (int u = from; u < to; ++u)
        emit(u, background[u] == kCompute ? pixelSigma(u, v) : background[u]);
    };
    if (!background)
      computed(0, w);
    else if (v < full_rect.y || v >= full_rect.y + full_rect.height)
      cached(0, w);
    else
    {
      cached(0, full_rect.x);
      computed(full_rect.x, full_rect.x + full_rect.width);
      cached(full_rect.x + full_rect.width, w);
    }
  }
}

void DepthNoiseModel::apply(const cv::Mat& ideal, cv::Mat& out)
{
  CV_Assert(ideal.type() == CV_32FC1);
  const cv::Rect whole(0, 0, ideal.cols, ideal.rows);
  edges_.create(ideal.rows, ideal.cols, CV_8UC1);
  markEdges(ideal, whole);
  dilateEdges(whole);
  jitter(ideal);
  finish(ideal, out, whole, false);
}

void DepthNoiseModel::setBackground(const cv::Mat& background)
{
  if (background.type() != CV_32FC1 || background.cols != intrinsics_.width || background.rows != intrinsics_.height)
    throw std::invalid_argument("depth noise model: the background must be a CV_32FC1 image of the camera's size");
  const cv::Rect whole(0, 0, background.cols, background.rows);
  edges_.create(background.rows, background.cols, CV_8UC1);
  markEdges(background, whole);
  dilateEdges(whole);
  background_edges_ = edges_.clone();
  background_near_edge_ = near_edge_.clone();
  background_flying_zone_ = flying_zone_.clone();
  background.copyTo(jittered_);  // no jitter: the pixels it could reach are marked kCompute
  // A pixel whose own value or a neighbour's the jitter may displace needs the whole computation.
  cv::Mat reach;
  cv::dilate(near_edge_, reach, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  background_sigma_.create(background.rows, background.cols, CV_32FC1);
  for (int v = 0; v < background.rows; ++v)
  {
    const uchar* r = reach.ptr<uchar>(v);
    float* s = background_sigma_.ptr<float>(v);
    for (int u = 0; u < background.cols; ++u)
      s[u] = r[u] ? kCompute : pixelSigma(u, v);
  }
}

void DepthNoiseModel::apply(const cv::Mat& ideal, cv::Mat& out, const cv::Rect& changed)
{
  CV_Assert(ideal.type() == CV_32FC1);
  if (!hasBackground() || background_sigma_.size() != ideal.size())
  {
    apply(ideal, out);
    return;
  }
  // Where `ideal` may differ from the background, and how far that reaches: an edge flag
  // depends on the depths one pixel away, a pixel's outcome on the edges within the jitter's band
  // of its neighbours, so on the depths band + 2 pixels away.
  const cv::Rect whole(0, 0, ideal.cols, ideal.rows);
  const cv::Rect inside = changed & whole;
  const auto grown = [&](int by) {
    return inside.empty() ? cv::Rect() : cv::Rect(inside.x - by, inside.y - by, inside.width + 2 * by, inside.height + 2 * by) & whole;
  };
  background_edges_.copyTo(edges_);
  background_near_edge_.copyTo(near_edge_);
  background_flying_zone_.copyTo(flying_zone_);
  if (!inside.empty())
    markEdges(ideal, grown(2));
  dilateEdges(grown(band_ + 2));  // what the edges changed can reach
  jitter(ideal);
  finish(ideal, out, grown(band_ + 2), true);
}

void DepthNoiseModel::blind(cv::Mat& depth, double fraction)
{
  CV_Assert(depth.type() == CV_32FC1);
  for (int v = 0; v < depth.rows; ++v)
  {
    float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u)
      if (random_.uniform() < fraction)
        row[u] = 0.0f;
  }
}

void toMillimetres16(const cv::Mat& depth_m, cv::Mat& out)
{
  out.create(depth_m.rows, depth_m.cols, CV_16UC1);
  for (int v = 0; v < depth_m.rows; ++v)
  {
    const float* in = depth_m.ptr<float>(v);
    std::uint16_t* o = out.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth_m.cols; ++u)
    {
      // To the nearest mm; written so that the compiler vectorises it (no branch, int conversion).
      const float mm = std::min(65535.0f, std::max(0.0f, in[u] * 1000.0f + 0.5f));
      o[u] = static_cast<std::uint16_t>(in[u] > 0.0f ? static_cast<std::int32_t>(mm) : 0);
    }
  }
}

void toMetresNaN32(const cv::Mat& depth_m, cv::Mat& out)
{
  out.create(depth_m.rows, depth_m.cols, CV_32FC1);
  for (int v = 0; v < depth_m.rows; ++v)
  {
    const float* in = depth_m.ptr<float>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u)
      o[u] = in[u] > 0.0f ? in[u] : std::numeric_limits<float>::quiet_NaN();
  }
}

void applyScanModel(const ScanNoiseConfig& config, FastRandom& random, std::vector<float>& ranges)
{
  for (float& r : ranges)
  {
    if (!std::isfinite(r))
    {
      r = std::numeric_limits<float>::infinity();
      continue;
    }
    r += static_cast<float>(config.range_sigma_m) * random.normal();
    if (r > config.range_max_m)
      r = std::numeric_limits<float>::infinity();
    else if (r < config.range_min_m)
      r = -std::numeric_limits<float>::infinity();
  }
}

}  // namespace cell_sim
