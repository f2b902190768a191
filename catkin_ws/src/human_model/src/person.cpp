#include "human_model/person.h"

#include <iterator>

#include "body_pose.h"
#include "body_shapes.h"

namespace human_model
{
namespace
{

const char* const kJointNames[] = { "head",        "neck",       "shoulder_left", "shoulder_right", "elbow_left",
                                    "elbow_right", "wrist_left", "wrist_right",   "hand_left",      "hand_right",
                                    "spine_mid",   "pelvis",     "hip_left",      "hip_right",      "knee_left",
                                    "knee_right",  "ankle_left", "ankle_right",   "foot_left",      "foot_right" };
static_assert(std::size(kJointNames) == static_cast<std::size_t>(Joint::Count));

const Anthropometry& validated(const Anthropometry& body)
{
  body.validate();
  return body;
}

}  // namespace

const char* jointName(Joint joint)
{
  const auto i = static_cast<std::size_t>(joint);
  return i < std::size(kJointNames) ? kJointNames[i] : "unknown";
}

Person::Person(const Anthropometry& body) : body_(validated(body)), shapes_(buildShapes(body_)) {}

std::vector<PlacedPart> Person::place(const BodyState& state) const
{
  const BodyPose pose = poseBody(body_, state);
  std::vector<PlacedPart> placed;
  placed.reserve(kSegmentCount);
  const auto& slots = shapeSlots();
  for (std::size_t shape = 0; shape < slots.size(); ++shape)
  {
    const ShapeSlot& slot = slots[shape];
    if (slot.hand_state)
    {
      const HandState shown = slot.segment == Segment::HandLeft ? state.left_hand : state.right_hand;
      if (*slot.hand_state != shown)
        continue;
    }
    placed.push_back({ shape, pose.segment_frames[static_cast<std::size_t>(slot.segment)] });
  }
  return placed;
}

Skeleton Person::skeleton(const BodyState& state) const { return poseBody(body_, state).joints; }

double Person::strideLength(double walk_speed_mps) const { return human_model::strideLength(body_, walk_speed_mps); }

double Person::gaitPhaseRate(double walk_speed_mps) const
{
  const double stride_m = strideLength(walk_speed_mps);
  return stride_m > 0.0 ? walk_speed_mps / stride_m : 0.0;
}

}  // namespace human_model
