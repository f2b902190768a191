// Internal: kinematics from a BodyState to segment frames and joint positions.
#pragma once

#include <array>

#include "body_layout.h"
#include "human_model/person.h"

namespace human_model
{

struct BodyPose
{
  Skeleton joints;                                              ///< cell frame
  std::array<Eigen::Isometry3d, kSegmentCount> segment_frames;  ///< cell <- segment, frames as documented at Person
};

/// Throws std::invalid_argument for a non-finite or negative value in the state.
BodyPose poseBody(const Anthropometry& body, const BodyState& state);

/// See Person::strideLength.
double strideLength(const Anthropometry& body, double walk_speed_mps);

}  // namespace human_model
