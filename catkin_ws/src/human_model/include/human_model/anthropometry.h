// Body dimensions of one simulated person, from stature and population percentiles.
#pragma once

#include <cstdint>

namespace human_model
{

enum class Sex
{
  Female,
  Male
};

/// Body dimensions in metres.
///
/// Every dimension is a ratio times the stature. Given ratios (Winter; Drillis & Contini): upper arm
/// 0.186, forearm 0.146, hand 0.108, thigh 0.245, shank 0.246, foot 0.152, shoulder breadth 0.259,
/// hip breadth 0.191; ankle height 0.039 and foot breadth 0.055 are Winter's too. The rest are chosen
/// here and marked so below; pelvis and torso split Winter's hip (0.530) to shoulder (0.818)
/// height at the mid spine. The seven vertical ratios (ankle height, shank, thigh, pelvis, torso,
/// neck, head) sum to 1: a person standing upright is exactly `stature_m` tall, and they keep summing
/// to 1 after the per-person variation of fromPercentile.
struct Anthropometry
{
  double stature_m = 0.0;  ///< floor to the top of the head, standing

  // Vertical chain of the standing figure, bottom to top (sums to stature_m).
  double ankle_height_m = 0.0;   ///< sole to ankle joint (0.039)
  double shank_length_m = 0.0;   ///< ankle to knee joint (0.246)
  double thigh_length_m = 0.0;   ///< knee to hip joint (0.245)
  double pelvis_height_m = 0.0;  ///< hip joints to the mid spine (chosen 0.120)
  double torso_height_m = 0.0;   ///< mid spine to shoulder level = base of the neck (chosen 0.168)
  double neck_length_m = 0.0;    ///< shoulder level to the chin (0.052: Winter's chin height 0.870)
  double head_height_m = 0.0;    ///< chin to the top of the head (0.130)

  // Arms.
  double upper_arm_length_m = 0.0;  ///< shoulder to elbow joint (0.186)
  double forearm_length_m = 0.0;    ///< elbow to wrist joint (0.146)
  double hand_length_m = 0.0;       ///< wrist to the tip of the middle finger (0.108)
  double palm_length_m = 0.0;       ///< wrist to the knuckles (chosen 0.059, 55 % of the hand)
  double hand_breadth_m = 0.0;      ///< across the knuckles (chosen 0.050, DIN 33402 ~87 mm for a 50th-percentile man)
  double hand_thickness_m = 0.0;    ///< palm thickness (chosen 0.016)

  // Feet.
  double foot_length_m = 0.0;   ///< heel to toe tip (0.152)
  double foot_breadth_m = 0.0;  ///< (0.055)
  double heel_length_m = 0.0;   ///< back of the heel to below the ankle joint (chosen 0.035)

  // Breadths and depths of the trunk.
  double shoulder_breadth_m = 0.0;  ///< across the outside of the upper arms at the shoulders (0.259)
  double hip_breadth_m = 0.0;       ///< across the hips; the hip joints sit at +-1/4 of it (0.191)
  double chest_depth_m = 0.0;       ///< front to back of the torso (chosen 0.125)
  double pelvis_depth_m = 0.0;      ///< front to back of the pelvis (chosen 0.110)

  // Radii of the round segments (all chosen from typical circumferences).
  double head_radius_m = 0.0;       ///< (0.045)
  double neck_radius_m = 0.0;       ///< (0.032)
  double upper_arm_radius_m = 0.0;  ///< (0.023)
  double forearm_radius_m = 0.0;    ///< (0.019)
  double thigh_radius_m = 0.0;      ///< (0.038)
  double shank_radius_m = 0.0;      ///< (0.027)

  /// Every dimension at its nominal ratio. Throws std::invalid_argument unless stature_m is finite
  /// and in (0.5, 2.5] m.
  static Anthropometry fromStature(double stature_m);

  /// A person of the given sex at a stature percentile of DIN 33402-2 (women 1535/1625/1720 mm, men
  /// 1650/1750/1855 mm at the 5th/50th/95th percentile), interpolated linearly in the standard-normal
  /// quantile on each side of the median (so 5/50/95 are met exactly; 1..5 and 95..99 extrapolate).
  /// Each ratio is then scaled by an independent factor uniform in 1 +- kRatioVariation drawn from
  /// `seed` (std::mt19937, whose output the standard fixes, so a seed gives the same person on every
  /// platform); the vertical ratios are renormalised to sum to 1, so the stature still holds.
  /// Throws std::invalid_argument unless percentile is in [1, 99].
  static Anthropometry fromPercentile(Sex sex, double percentile, std::uint32_t seed);

  /// Throws std::invalid_argument unless every dimension is positive and finite and the parts fit
  /// together (head radius at most half the head height, palm shorter than the hand, heel shorter
  /// than the foot, upper arms narrower than a quarter of the shoulder breadth).
  void validate() const;

  /// Half-width of the uniform per-ratio variation of fromPercentile.
  static constexpr double kRatioVariation = 0.03;
};

}  // namespace human_model
