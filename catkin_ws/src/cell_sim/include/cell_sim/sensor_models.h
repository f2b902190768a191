// What a Kinect V2 and a safety laser scanner make of the ideal geometry: noise, invalid pixels
// and REP 117 / REP 118 values. Deterministic for a given seed.
#pragma once

#include <opencv2/core.hpp>
#include <cstdint>
#include <vector>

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

/// Intrinsics of the camera the model runs on (needed for the incidence angle).
struct CameraIntrinsics
{
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

class DepthNoiseModel
{
public:
  DepthNoiseModel(const DepthNoiseConfig& config, const CameraIntrinsics& intrinsics, std::uint64_t seed);
  /// ideal: CV_32FC1 metres, 0 = no surface. out: CV_32FC1 metres with 0 for invalid pixels
  /// (out of range, flying pixels at discontinuities, grazing angles, no surface).
  void apply(const cv::Mat& ideal, cv::Mat& out);
  /// Invalidates each valid pixel with probability `fraction` (a blinded camera).
  void blind(cv::Mat& depth, double fraction);

private:
  DepthNoiseConfig config_;
  CameraIntrinsics intrinsics_;
  FastRandom random_;
  cv::Mat jittered_, edges_, near_edge_, flying_zone_;
  static constexpr std::size_t kGrazingBins = 2048;
  std::vector<float> ray_x_;            ///< (u - cx) / fx per column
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
