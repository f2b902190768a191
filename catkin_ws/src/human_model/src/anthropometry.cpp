#include "human_model/anthropometry.h"

#include <cmath>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>

namespace human_model
{
namespace
{

struct NominalRatio
{
  double Anthropometry::*dimension;
  double ratio_to_stature;
  bool in_vertical_chain;  ///< part of the standing height
};

// The one table of body proportions; the header documents where each value comes from.
const NominalRatio kNominalRatios[] = {
  { &Anthropometry::ankle_height_m, 0.039, true },
  { &Anthropometry::shank_length_m, 0.246, true },
  { &Anthropometry::thigh_length_m, 0.245, true },
  { &Anthropometry::pelvis_height_m, 0.120, true },
  { &Anthropometry::torso_height_m, 0.168, true },
  { &Anthropometry::neck_length_m, 0.052, true },
  { &Anthropometry::head_height_m, 0.130, true },
  { &Anthropometry::upper_arm_length_m, 0.186, false },
  { &Anthropometry::forearm_length_m, 0.146, false },
  { &Anthropometry::hand_length_m, 0.108, false },
  { &Anthropometry::palm_length_m, 0.059, false },
  { &Anthropometry::hand_breadth_m, 0.050, false },
  { &Anthropometry::hand_thickness_m, 0.016, false },
  { &Anthropometry::foot_length_m, 0.152, false },
  { &Anthropometry::foot_breadth_m, 0.055, false },
  { &Anthropometry::heel_length_m, 0.035, false },
  { &Anthropometry::shoulder_breadth_m, 0.259, false },
  { &Anthropometry::hip_breadth_m, 0.191, false },
  { &Anthropometry::chest_depth_m, 0.125, false },
  { &Anthropometry::pelvis_depth_m, 0.110, false },
  { &Anthropometry::head_radius_m, 0.045, false },
  { &Anthropometry::neck_radius_m, 0.032, false },
  { &Anthropometry::upper_arm_radius_m, 0.023, false },
  { &Anthropometry::forearm_radius_m, 0.019, false },
  { &Anthropometry::thigh_radius_m, 0.038, false },
  { &Anthropometry::shank_radius_m, 0.027, false },
};

struct StaturePercentiles
{
  double p5_m, p50_m, p95_m;
};
// DIN 33402-2.
constexpr StaturePercentiles kFemaleStature{ 1.535, 1.625, 1.720 };
constexpr StaturePercentiles kMaleStature{ 1.650, 1.750, 1.855 };

double standardNormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// Bisection: exact to double precision and needs no approximation constants.
double standardNormalQuantile(double probability)
{
  double low = -10.0, high = 10.0;
  for (int i = 0; i < 200; ++i)
  {
    const double mid = 0.5 * (low + high);
    (standardNormalCdf(mid) < probability ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

Anthropometry fromRatios(double stature_m, const double* ratios)
{
  Anthropometry body;
  body.stature_m = stature_m;
  for (std::size_t i = 0; i < std::size(kNominalRatios); ++i)
    body.*kNominalRatios[i].dimension = ratios[i] * stature_m;
  return body;
}

}  // namespace

Anthropometry Anthropometry::fromStature(double stature_m)
{
  if (!std::isfinite(stature_m) || stature_m <= 0.5 || stature_m > 2.5)
    throw std::invalid_argument("Anthropometry: stature " + std::to_string(stature_m) + " m is not in (0.5, 2.5]");
  double ratios[std::size(kNominalRatios)];
  for (std::size_t i = 0; i < std::size(kNominalRatios); ++i)
    ratios[i] = kNominalRatios[i].ratio_to_stature;
  return fromRatios(stature_m, ratios);
}

Anthropometry Anthropometry::fromPercentile(Sex sex, double percentile, std::uint32_t seed)
{
  if (!(percentile >= 1.0 && percentile <= 99.0))
    throw std::invalid_argument("Anthropometry: percentile " + std::to_string(percentile) + " is not in [1, 99]");
  const StaturePercentiles& table = sex == Sex::Female ? kFemaleStature : kMaleStature;
  const double z = standardNormalQuantile(percentile / 100.0);
  const double z95 = standardNormalQuantile(0.95);
  const double stature_m = z >= 0.0 ? table.p50_m + z / z95 * (table.p95_m - table.p50_m)
                                    : table.p50_m + z / z95 * (table.p50_m - table.p5_m);

  // Raw engine output (not std::uniform_real_distribution, whose algorithm is unspecified) keeps a
  // seed's person identical across standard libraries.
  std::mt19937 engine(seed);
  double ratios[std::size(kNominalRatios)];
  double vertical_sum = 0.0;
  for (std::size_t i = 0; i < std::size(kNominalRatios); ++i)
  {
    const double unit = static_cast<double>(engine()) / 4294967296.0;  // [0, 1)
    ratios[i] = kNominalRatios[i].ratio_to_stature * (1.0 + kRatioVariation * (2.0 * unit - 1.0));
    if (kNominalRatios[i].in_vertical_chain)
      vertical_sum += ratios[i];
  }
  for (std::size_t i = 0; i < std::size(kNominalRatios); ++i)
    if (kNominalRatios[i].in_vertical_chain)
      ratios[i] /= vertical_sum;
  return fromRatios(stature_m, ratios);
}

void Anthropometry::validate() const
{
  if (!std::isfinite(stature_m) || stature_m <= 0.0)
    throw std::invalid_argument("Anthropometry: stature_m must be positive and finite");
  for (const NominalRatio& entry : kNominalRatios)
    if (!std::isfinite(this->*entry.dimension) || this->*entry.dimension <= 0.0)
      throw std::invalid_argument("Anthropometry: every body dimension must be positive and finite");
  if (head_radius_m > 0.5 * head_height_m || palm_length_m >= hand_length_m || heel_length_m >= foot_length_m ||
      2.0 * upper_arm_radius_m >= 0.5 * shoulder_breadth_m)
    throw std::invalid_argument("Anthropometry: body dimensions do not fit together");
}

}  // namespace human_model
