#include "cell_sim/sensor_models.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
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

FastRandom::FastRandom(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull)
{
  if (state_ == 0)
    state_ = 0x2545F4914F6CDD1Dull;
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

DepthNoiseModel::DepthNoiseModel(const DepthNoiseConfig& config, const CameraIntrinsics& intrinsics, std::uint64_t seed)
  : config_(config), intrinsics_(intrinsics), random_(seed)
{
  config_.validate();
  // Rounded lateral offsets for the 65536 equiprobable normal quantiles, clipped to the band.
  lateral_offsets_.resize(65536);
  const int band = static_cast<int>(std::ceil(2.0 * config_.lateral_noise_px));
  for (std::size_t i = 0; i < lateral_offsets_.size(); ++i)
    lateral_offsets_[i] = static_cast<std::int8_t>(
        std::clamp(static_cast<int>(std::lround(normalTable()[i] * config_.lateral_noise_px)), -band, band));
  grazing_table_.resize(kGrazingBins);
  for (std::size_t i = 0; i < kGrazingBins; ++i)
  {
    const double cos2 = static_cast<double>(i) / (kGrazingBins - 1);
    const double theta = std::min(std::acos(std::sqrt(cos2)), M_PI / 2 - 1e-3);
    grazing_table_[i] = theta * theta / ((M_PI / 2 - theta) * (M_PI / 2 - theta));
  }
  if (intrinsics_.width <= 0 || intrinsics_.height <= 0 || !(intrinsics_.fx > 0) || !(intrinsics_.fy > 0))
    throw std::invalid_argument("depth noise model: camera intrinsics must be positive");
}

void DepthNoiseModel::apply(const cv::Mat& ideal, cv::Mat& out)
{
  CV_Assert(ideal.type() == CV_32FC1);
  const int w = ideal.cols, h = ideal.rows;

  // 1. Depth discontinuities of the ideal image, and the band around them where the silhouette
  //    jitters (lateral noise): pixels there take the depth of a randomly displaced neighbour.
  edges_.create(h, w, CV_8UC1);
  edges_.setTo(0);
  for (int v = 0; v < h; ++v)
  {
    const float* row = ideal.ptr<float>(v);
    const float* below = v + 1 < h ? ideal.ptr<float>(v + 1) : nullptr;
    uchar* e = edges_.ptr<uchar>(v);
    for (int u = 0; u < w; ++u)
    {
      const float z = row[u];
      const float right = u + 1 < w ? row[u + 1] : z;
      const float down = below ? below[u] : z;
      const float limit_r = static_cast<float>(config_.edge_jump_m_per_m) * std::max(z, right);
      const float limit_d = static_cast<float>(config_.edge_jump_m_per_m) * std::max(z, down);
      if ((z == 0.0f) != (right == 0.0f) || std::abs(z - right) > limit_r)
        e[u] = e[std::min(u + 1, w - 1)] = 1;
      if ((z == 0.0f) != (down == 0.0f) || std::abs(z - down) > limit_d)
      {
        e[u] = 1;
        edges_.ptr<uchar>(std::min(v + 1, h - 1))[u] = 1;
      }
    }
  }
  const int band = static_cast<int>(std::ceil(2.0 * config_.lateral_noise_px));
  if (band > 0)
    cv::dilate(edges_, near_edge_, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * band + 1, 2 * band + 1)));
  else
    near_edge_ = cv::Mat::zeros(h, w, CV_8UC1);
  // Flying pixels (mixed depths the driver drops) lie at the true discontinuity, a pixel or two
  // wide; the jittered band beyond it keeps valid depths of displaced neighbours (a ragged
  // silhouette). Invalidating the whole band would erase small objects such as hands.
  cv::dilate(edges_, flying_zone_, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));

  jittered_.create(h, w, CV_32FC1);
  for (int v = 0; v < h; ++v)
  {
    const uchar* near = near_edge_.ptr<uchar>(v);
    const float* row = ideal.ptr<float>(v);
    float* j = jittered_.ptr<float>(v);
    for (int u = 0; u < w; ++u)
    {
      if (!near[u])
      {
        j[u] = row[u];
        continue;
      }
      // One random draw gives both pixel offsets, from a table of rounded N(0, lateral sigma).
      const std::uint64_t r = random_.next();
      const int du = lateral_offsets_[r & 0xFFFF];
      const int dv = lateral_offsets_[(r >> 16) & 0xFFFF];
      j[u] = ideal.ptr<float>(std::clamp(v + dv, 0, h - 1))[std::clamp(u + du, 0, w - 1)];
    }
  }

  // 2. Per pixel: validity (range, flying pixels, grazing angle) and axial noise from the
  //    incidence angle, estimated from the back-projected neighbours. This loop runs for every
  //    pixel of every frame: float math, rays per row and column precomputed, no square roots.
  out.create(h, w, CV_32FC1);
  ray_x_.resize(static_cast<std::size_t>(w));
  for (int u = 0; u < w; ++u)
    ray_x_[static_cast<std::size_t>(u)] = static_cast<float>((u - intrinsics_.cx) / intrinsics_.fx);
  const float inv_fx = static_cast<float>(1.0 / intrinsics_.fx), inv_fy = static_cast<float>(1.0 / intrinsics_.fy);
  const float cos_max = static_cast<float>(std::cos(config_.max_incidence_deg * M_PI / 180.0));
  const float cos2_max = cos_max * cos_max;
  const float jump = static_cast<float>(config_.edge_jump_m_per_m);
  const float z_min = static_cast<float>(config_.min_range_m), z_max = static_cast<float>(config_.max_range_m);
  const float bins = static_cast<float>(kGrazingBins - 1);
  for (int v = 0; v < h; ++v)
  {
    const float* row = jittered_.ptr<float>(v);
    const float* up = jittered_.ptr<float>(std::max(v - 1, 0));
    const float* down = jittered_.ptr<float>(std::min(v + 1, h - 1));
    const float y = static_cast<float>((v - intrinsics_.cy) / intrinsics_.fy);
    const uchar* flying_zone = flying_zone_.ptr<uchar>(v);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < w; ++u)
    {
      const float z = row[u];
      o[u] = 0.0f;
      if (!(z >= z_min && z <= z_max))
        continue;
      const float zl = row[std::max(u - 1, 0)], zr = row[std::min(u + 1, w - 1)];
      const float zu = up[u], zd = down[u];
      const float limit = jump * z;
      const bool discontinuous = zl == 0.0f || zr == 0.0f || zu == 0.0f || zd == 0.0f || std::abs(zl - z) > limit ||
                                 std::abs(zr - z) > limit || std::abs(zu - z) > limit || std::abs(zd - z) > limit;
      if (discontinuous && flying_zone[u])
        continue;  // a flying pixel at a discontinuity: the driver's filters drop it
      if (discontinuous)
      {
        // A jittered silhouette pixel: its depth is a neighbour's; the tangent estimate across
        // the jump means nothing, so only the distance term of the noise applies.
        float noisy = z;
        if (config_.axial_noise)
          noisy += std::max(0.0f, 1.5f - 0.5f * z + 0.3f * z * z) * 1e-3f * random_.normal();
        o[u] = noisy;
        continue;
      }
      // Surface tangents per pixel step: derivatives of the back-projection (x z, y z, z).
      const float x = ray_x_[static_cast<std::size_t>(u)];
      const float dzdu = 0.5f * (zr - zl), dzdv = 0.5f * (zd - zu);
      const float tu0 = x * dzdu + z * inv_fx, tu1 = y * dzdu, tu2 = dzdu;
      const float tv0 = x * dzdv, tv1 = y * dzdv + z * inv_fy, tv2 = dzdv;
      const float n0 = tu1 * tv2 - tu2 * tv1, n1 = tu2 * tv0 - tu0 * tv2, n2 = tu0 * tv1 - tu1 * tv0;
      const float dot = n0 * x + n1 * y + n2;
      const float nn = n0 * n0 + n1 * n1 + n2 * n2;
      const float cos2 = nn > 0.0f ? (dot * dot) / (nn * (x * x + y * y + 1.0f)) : 1.0f;
      if (!(cos2 >= cos2_max))
        continue;  // grazing incidence (or a degenerate neighbourhood)
      float noisy = z;
      if (config_.axial_noise)
      {
        // kinectAxialSigma() with the angle term tabulated over cos^2(theta).
        const float grazing = grazing_table_[static_cast<std::size_t>(std::min(cos2, 1.0f) * bins + 0.5f)];
        const float sigma_mm = 1.5f - 0.5f * z + 0.3f * z * z + 0.1f * z * std::sqrt(z) * grazing;
        noisy += std::max(0.0f, sigma_mm) * 1e-3f * random_.normal();
      }
      o[u] = noisy;
    }
  }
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
      o[u] = in[u] > 0.0f ? static_cast<std::uint16_t>(std::min(65535.0f, std::round(in[u] * 1000.0f))) : 0;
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
