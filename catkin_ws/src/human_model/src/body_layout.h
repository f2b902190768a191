// Internal: the rigid segments of the body and the placement of the joints on them, shared by the
// shape builder and the kinematics.
#pragma once

#include <cmath>
#include <cstddef>

#include "human_model/anthropometry.h"

namespace human_model
{

/// Rigid segments. Both hand shapes of a side ride on the same hand segment.
enum class Segment : std::size_t
{
  Head,
  Neck,
  Torso,
  Pelvis,
  UpperArmLeft,
  UpperArmRight,
  ForearmLeft,
  ForearmRight,
  HandLeft,
  HandRight,
  ThighLeft,
  ThighRight,
  ShankLeft,
  ShankRight,
  FootLeft,
  FootRight,
  Count
};
constexpr std::size_t kSegmentCount = static_cast<std::size_t>(Segment::Count);

enum class Side
{
  Left,
  Right
};
constexpr Side kSides[] = { Side::Left, Side::Right };

constexpr double radiansFromDegrees(double degrees) { return degrees * M_PI / 180.0; }

/// +1 for the left side (+y of the body frame), -1 for the right.
constexpr double lateralSign(Side side) { return side == Side::Left ? 1.0 : -1.0; }

/// Segments of one side, e.g. sided(Segment::ThighLeft, Side::Right) == Segment::ThighRight.
constexpr Segment sided(Segment left_segment, Side side)
{
  return static_cast<Segment>(static_cast<std::size_t>(left_segment) + (side == Side::Left ? 0 : 1));
}

/// Lateral distance of each shoulder joint from the midline: the upper arm's outside is at half the
/// shoulder breadth.
inline double shoulderJointOffset(const Anthropometry& body)
{
  return 0.5 * body.shoulder_breadth_m - body.upper_arm_radius_m;
}

/// Lateral distance of each hip joint from the midline (hip joint spacing is about half the
/// bitrochanteric hip breadth).
inline double hipJointOffset(const Anthropometry& body) { return 0.25 * body.hip_breadth_m; }

/// Half-width of the torso: the hanging upper arms fit just beside it.
inline double torsoHalfWidth(const Anthropometry& body) { return shoulderJointOffset(body) - body.upper_arm_radius_m; }

/// Wrist to the palm centre (the Hand joint) along the fingers.
inline double palmCentreOffset(const Anthropometry& body) { return 0.5 * body.palm_length_m; }

/// Ankle to the Foot joint (ball of the foot) along the foot.
inline double ballOfFootOffset(const Anthropometry& body) { return 0.75 * body.foot_length_m - body.heel_length_m; }

}  // namespace human_model
