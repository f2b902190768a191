// What a Kinect V2 and a safety laser scanner make of the ideal geometry: noise, invalid pixels
// and REP 117 / REP 118 values. Deterministic for a given seed.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <vector>

#include "cell_model/pinhole.h"

namespace cell_sim
{

/// Fast reproducible random numbers (xorshift64*), with standard normal samples from a table.
class FastRandom
{
public:
  explicit FastRandom(std::uint64_t seed);
  std::uint64_t next();
  double uniform();   ///< [0, 1)
  float normal();     ///< standard normal (tabulated inverse CDF; tails beyond about 4.3 sigma clipped)

private:
  std::uint64_t state_;
};

/// Kinect V2 depth model. Axial noise after Fankhauser et al. 2015 (shared/cell_facts.md):
///   sigma_z [mm] = 1.5 - 0.5 z + 0.3 z^2 + 0.1 z^1.5 theta^2 / (pi/2 - theta)^2   (z in m)
/// with theta the incidence angle between the viewing ray and the surface normal.
struct DepthNoiseConfig
{
  double min_range_m = 0.5;
  double max_range_m = 4.5;
  bool axial_noise = true;
  double lateral_noise_px = 1.6;    ///< sigma of the silhouette jitter at depth discontinuities
  double edge_jump_m_per_m = 0.03;  ///< a neighbour deeper by more than this x depth makes a flying pixel (invalid)
  double max_incidence_deg = 80.0;  ///< grazing surfaces beyond this come out invalid

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// sigma_z in metres at depth z (m) and incidence angle theta (rad, clamped below pi/2).
double kinectAxialSigma(double z_m, double theta_rad);

class DepthNoiseModel
{
public:
  DepthNoiseModel(const DepthNoiseConfig& config, const cell_model::PinholeIntrinsics& intrinsics, std::uint64_t seed);
  /// ideal: CV_32FC1 metres, 0 = no surface. out: CV_32FC1 metres with 0 for invalid pixels
  /// (out of range, flying pixels at discontinuities, grazing angles, no surface).
  void apply(const cv::Mat& ideal, cv::Mat& out);

  /// The static scene's ideal depth (CV_32FC1, the camera's size), for the apply() below: what
  /// depends on it alone (its discontinuities, and the validity and sigma of every pixel away from
  /// them) is worked out here, once. Call it again whenever the static scene changes.
  void setBackground(const cv::Mat& background);
  bool hasBackground() const { return !background_sigma_.empty(); }
  /// apply() for an `ideal` that equals the background outside `changed` (the caller's
  /// guarantee): the same output, draw for draw, as apply(ideal, out). Pixels far enough from
  /// `changed` and from the background's discontinuities take their precomputed sigma; the rest
  /// is worked out as apply() does. Without a background (or with one of another size) it is
  /// apply(ideal, out).
  void apply(const cv::Mat& ideal, cv::Mat& out, const cv::Rect& changed);

  /// Invalidates each valid pixel with probability `fraction` (a blinded camera).
  void blind(cv::Mat& depth, double fraction);

private:
  /// edges_ over `rect`, from `ideal`: 1 where a pixel or its right or lower neighbour's depth
  /// jumps. dilateEdges() then makes near_edge_ (the lateral jitter's band) and flying_zone_
  /// from edges_ within `rect`.
  void markEdges(const cv::Mat& ideal, const cv::Rect& rect);
  void dilateEdges(const cv::Rect& rect);
  /// jittered_ = ideal, with every pixel of the band near an edge displaced at random.
  void jitter(const cv::Mat& ideal);
  /// The pixel (u, v) of jittered_: negative when it comes out invalid, else its axial sigma (m).
  float pixelSigma(int u, int v) const;
  void finish(const cv::Mat& ideal, cv::Mat& out, const cv::Rect& full_rect, bool use_background);

  DepthNoiseConfig config_;
  cell_model::PinholeIntrinsics intrinsics_;
  FastRandom random_;
  const float* normal_table_ = nullptr;  ///< FastRandom::normal()'s table
  cv::Mat jittered_, edges_, near_edge_, flying_zone_;
  /// Per pixel of the background: NaN where the pixel needs the whole computation (within reach
  /// of the jitter), negative where it comes out invalid, else its sigma (m).
  cv::Mat background_sigma_;
  cv::Mat background_edges_, background_near_edge_, background_flying_zone_;
  int band_ = 0;  ///< the jitter's reach in pixels
  static constexpr std::size_t kGrazingBins = 2048;
  std::vector<float> ray_x_;            ///< (u - cx) / fx per column
  std::vector<float> ray_y_;            ///< (v - cy) / fy per row
  float inv_fx_ = 0, inv_fy_ = 0, cos2_max_ = 0, jump_ = 0, z_min_ = 0, z_max_ = 0;
  std::vector<std::int8_t> lateral_offsets_;  ///< rounded N(0, lateral_noise_px) per 16-bit draw
  std::vector<float> grazing_table_;  ///< theta^2 / (pi/2 - theta)^2 over cos^2(theta) in [0, 1]
};

/// REP 118 encodings of a metric depth image with 0 = invalid.
void toMillimetres16(const cv::Mat& depth_m, cv::Mat& out);  ///< CV_16UC1, 0 invalid
void toMetresNaN32(const cv::Mat& depth_m, cv::Mat& out);    ///< CV_32FC1, NaN invalid

/// Safety laser scanner ranges with Gaussian range noise and REP 117 values: +Inf no return (or
/// beyond range_max), -Inf closer than range_min.
struct ScanNoiseConfig
{
  double range_min_m = 0.05;
  double range_max_m = 8.0;
  double range_sigma_m = 0.01;
  void validate() const;
};
void applyScanModel(const ScanNoiseConfig& config, FastRandom& random, std::vector<float>& ranges);

}  // namespace cell_sim
