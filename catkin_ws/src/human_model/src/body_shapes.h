// Internal: the shapes of a person (meshes and the matching convex primitives).
#pragma once

#include <optional>
#include <vector>

#include "body_layout.h"
#include "human_model/person.h"

namespace human_model
{

/// Where a shape of Person::shapes() rides: its segment, and for hands the state it shows.
struct ShapeSlot
{
  Segment segment;
  std::optional<HandState> hand_state;
};

/// The shapes in the order documented at Person::shapes(), and their slots (same indices).
std::vector<PartShape> buildShapes(const Anthropometry& body);
const std::vector<ShapeSlot>& shapeSlots();

/// A closed capsule along z: cylinder of `half_length` either side of the origin with hemispherical
/// caps; every vertex is on the exact surface. `segments` around, segments / 4 rings per cap.
cell_model::TriangleMesh makeCapsuleMesh(double radius, double half_length, int segments);

}  // namespace human_model
