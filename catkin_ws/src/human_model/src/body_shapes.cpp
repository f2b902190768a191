#include "body_shapes.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace human_model
{
namespace
{

// ~16 segments keep big round parts smooth at Kinect resolution; fingers are only ~3 pixels wide
// at 2 m (5.5 mm per pixel), so 8 segments suffice there.
constexpr int kBodyCapsuleSegments = 16;
constexpr int kFingerCapsuleSegments = 8;

/// Accumulates one part: every solid goes into the mesh and the primitives together, so rendering
/// and physics cannot disagree.
class PartBuilder
{
public:
  explicit PartBuilder(std::string name) { shape_.name = std::move(name); }

  PartBuilder& capsule(const Eigen::Isometry3d& pose, double radius, double half_length, int segments)
  {
    shape_.mesh.append(makeCapsuleMesh(radius, half_length, segments), pose.cast<float>());
    shape_.primitives.push_back({ ConvexPrimitive::Type::Capsule, pose, Eigen::Vector3d(radius, half_length, 0.0) });
    return *this;
  }

  /// A capsule whose axis starts at `base` and whose rounded tip ends `length` further along
  /// `direction`; the base cap sinks into whatever the capsule grows from.
  PartBuilder& capsuleFrom(const Eigen::Vector3d& base, const Eigen::Vector3d& direction, double length, double radius,
                           int segments)
  {
    const Eigen::Vector3d axis = direction.normalized();
    const double half_length = 0.5 * (length - radius);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translate(base + half_length * axis);
    pose.rotate(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis));
    return capsule(pose, radius, half_length, segments);
  }

  PartBuilder& box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size)
  {
    const Eigen::Isometry3d pose{ Eigen::Translation3d(centre) };
    shape_.mesh.append(cell_model::makeBox(size.cast<float>()), pose.cast<float>());
    shape_.primitives.push_back({ ConvexPrimitive::Type::Box, pose, 0.5 * size });
    return *this;
  }

  PartShape take() { return std::move(shape_); }

private:
  PartShape shape_;
};

/// A capsule from the joint at the part origin along -z to the next joint `length` below.
PartShape limb(const std::string& name, double length, double radius)
{
  return PartBuilder(name)
      .capsule(Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, -0.5 * length)), radius, 0.5 * length,
               kBodyCapsuleSegments)
      .take();
}

/// Flat palm with four fingers fanned 8 degrees apart and the thumb 45 degrees out, all in the palm
/// plane (local y-z). The fan opens gaps of ~1.5 cm at the finger tips so a depth camera resolves
/// them (2-3 Kinect pixels at 2 m).
PartShape openHand(const std::string& name, const Anthropometry& body, Side side)
{
  const double thumb_sign = lateralSign(side);  // the thumb points to the body side's outside when hanging palm forward
  const double breadth = body.hand_breadth_m;
  const double finger_radius = breadth / 10.0;  // four fingers fill 80 % of the breadth
  const double finger_length = body.hand_length_m - body.palm_length_m;

  PartBuilder part(name);
  part.box(Eigen::Vector3d(0.0, 0.0, -0.5 * body.palm_length_m),
           Eigen::Vector3d(body.hand_thickness_m, breadth, body.palm_length_m));

  struct Finger
  {
    double across;  ///< base position across the palm, fraction of breadth, towards the thumb
    double length;  ///< fraction of the middle finger's
    double spread_deg;
  };
  const Finger fingers[] = {
    { 0.375, 0.92, 12.0 }, { 0.125, 1.0, 4.0 }, { -0.125, 0.95, -4.0 }, { -0.375, 0.78, -12.0 }
  };
  for (const Finger& finger : fingers)
  {
    const double spread = radiansFromDegrees(finger.spread_deg);
    part.capsuleFrom(Eigen::Vector3d(0.0, thumb_sign * finger.across * breadth, -body.palm_length_m),
                     Eigen::Vector3d(0.0, thumb_sign * std::sin(spread), -std::cos(spread)),
                     finger.length * finger_length, finger_radius, kFingerCapsuleSegments);
  }
  const double thumb_radius = 1.2 * finger_radius;
  const double thumb_angle = radiansFromDegrees(45.0);
  part.capsuleFrom(Eigen::Vector3d(0.0, thumb_sign * (0.5 * breadth - thumb_radius), -0.3 * body.palm_length_m),
                   Eigen::Vector3d(0.0, thumb_sign * std::sin(thumb_angle), -std::cos(thumb_angle)),
                   0.75 * finger_length, thumb_radius, kFingerCapsuleSegments);
  return part.take();
}

/// A fist: the fingers curl under the palm, so it is palm-long and about two palms thick, the
/// extra thickness on the palm side.
PartShape closedHand(const std::string& name, const Anthropometry& body)
{
  const double depth = 2.0 * body.hand_thickness_m;
  return PartBuilder(name)
      .box(Eigen::Vector3d(0.5 * depth - 0.5 * body.hand_thickness_m, 0.0, -0.5 * body.palm_length_m),
           Eigen::Vector3d(depth, body.hand_breadth_m, body.palm_length_m))
      .take();
}

PartShape foot(const std::string& name, const Anthropometry& body)
{
  return PartBuilder(name)
      .box(Eigen::Vector3d(0.5 * body.foot_length_m - body.heel_length_m, 0.0, -0.5 * body.ankle_height_m),
           Eigen::Vector3d(body.foot_length_m, body.foot_breadth_m, body.ankle_height_m))
      .take();
}

}  // namespace

const std::vector<ShapeSlot>& shapeSlots()
{
  static const std::vector<ShapeSlot> slots = {
    { Segment::Head, std::nullopt },          { Segment::Neck, std::nullopt },
    { Segment::Torso, std::nullopt },         { Segment::Pelvis, std::nullopt },
    { Segment::UpperArmLeft, std::nullopt },  { Segment::UpperArmRight, std::nullopt },
    { Segment::ForearmLeft, std::nullopt },   { Segment::ForearmRight, std::nullopt },
    { Segment::HandLeft, HandState::Open },   { Segment::HandRight, HandState::Open },
    { Segment::HandLeft, HandState::Closed }, { Segment::HandRight, HandState::Closed },
    { Segment::ThighLeft, std::nullopt },     { Segment::ThighRight, std::nullopt },
    { Segment::ShankLeft, std::nullopt },     { Segment::ShankRight, std::nullopt },
    { Segment::FootLeft, std::nullopt },      { Segment::FootRight, std::nullopt },
  };
  return slots;
}

std::vector<PartShape> buildShapes(const Anthropometry& body)
{
  std::vector<PartShape> shapes;
  shapes.push_back(PartBuilder("head")
                       .capsule(Eigen::Isometry3d::Identity(), body.head_radius_m,
                                0.5 * body.head_height_m - body.head_radius_m, kBodyCapsuleSegments)
                       .take());
  shapes.push_back(PartBuilder("neck")
                       .capsule(Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.5 * body.neck_length_m)),
                                body.neck_radius_m, 0.5 * body.neck_length_m, kBodyCapsuleSegments)
                       .take());
  shapes.push_back(PartBuilder("torso")
                       .box(Eigen::Vector3d(0.0, 0.0, 0.5 * body.torso_height_m),
                            Eigen::Vector3d(body.chest_depth_m, 2.0 * torsoHalfWidth(body), body.torso_height_m))
                       .take());
  // Reaches down by a thigh radius below the hip joints: the buttocks, which rest on a seat.
  shapes.push_back(
      PartBuilder("pelvis")
          .box(Eigen::Vector3d(0.0, 0.0, 0.5 * (body.pelvis_height_m - body.thigh_radius_m)),
               Eigen::Vector3d(body.pelvis_depth_m, body.hip_breadth_m, body.pelvis_height_m + body.thigh_radius_m))
          .take());
  for (Side side : kSides)
    shapes.push_back(limb(side == Side::Left ? "upper_arm_left" : "upper_arm_right", body.upper_arm_length_m,
                          body.upper_arm_radius_m));
  for (Side side : kSides)
    shapes.push_back(
        limb(side == Side::Left ? "forearm_left" : "forearm_right", body.forearm_length_m, body.forearm_radius_m));
  for (Side side : kSides)
    shapes.push_back(openHand(side == Side::Left ? "hand_open_left" : "hand_open_right", body, side));
  for (Side side : kSides)
    shapes.push_back(closedHand(side == Side::Left ? "hand_closed_left" : "hand_closed_right", body));
  for (Side side : kSides)
    shapes.push_back(limb(side == Side::Left ? "thigh_left" : "thigh_right", body.thigh_length_m, body.thigh_radius_m));
  for (Side side : kSides)
    shapes.push_back(limb(side == Side::Left ? "shank_left" : "shank_right", body.shank_length_m, body.shank_radius_m));
  for (Side side : kSides)
    shapes.push_back(foot(side == Side::Left ? "foot_left" : "foot_right", body));
  return shapes;
}

cell_model::TriangleMesh makeCapsuleMesh(double radius, double half_length, int segments)
{
  const int around = std::max(3, segments);
  const int rings_per_cap = std::max(2, around / 4);
  cell_model::TriangleMesh mesh;

  // Latitude rings from the top pole to the bottom pole; the two equators bound the cylinder.
  struct Ring
  {
    double z, rho;
  };
  std::vector<Ring> rings;
  for (int k = 1; k <= rings_per_cap; ++k)
  {
    const double polar = 0.5 * M_PI * k / rings_per_cap;
    rings.push_back({ half_length + radius * std::cos(polar), radius * std::sin(polar) });
  }
  for (int k = rings_per_cap; k >= 1; --k)
  {
    const double polar = 0.5 * M_PI * k / rings_per_cap;
    rings.push_back({ -half_length - radius * std::cos(polar), radius * std::sin(polar) });
  }

  const auto n = static_cast<std::uint32_t>(around);
  mesh.vertices.emplace_back(0.0f, 0.0f, static_cast<float>(half_length + radius));
  for (const Ring& ring : rings)
    for (std::uint32_t i = 0; i < n; ++i)
    {
      const double angle = 2.0 * M_PI * i / n;
      mesh.vertices.emplace_back(static_cast<float>(ring.rho * std::cos(angle)),
                                 static_cast<float>(ring.rho * std::sin(angle)), static_cast<float>(ring.z));
    }
  const auto bottom_pole = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.emplace_back(0.0f, 0.0f, static_cast<float>(-half_length - radius));

  // Counter-clockwise seen from outside, like cell_model's primitives.
  auto ringVertex = [n](std::size_t ring, std::uint32_t i) { return 1 + static_cast<std::uint32_t>(ring) * n + i % n; };
  for (std::uint32_t i = 0; i < n; ++i)
    mesh.triangles.push_back({ 0, ringVertex(0, i), ringVertex(0, i + 1) });
  for (std::size_t r = 0; r + 1 < rings.size(); ++r)
    for (std::uint32_t i = 0; i < n; ++i)
    {
      const std::uint32_t upper_a = ringVertex(r, i), upper_b = ringVertex(r, i + 1);
      const std::uint32_t lower_a = ringVertex(r + 1, i), lower_b = ringVertex(r + 1, i + 1);
      mesh.triangles.push_back({ lower_a, lower_b, upper_b });
      mesh.triangles.push_back({ lower_a, upper_b, upper_a });
    }
  const std::size_t last = rings.size() - 1;
  for (std::uint32_t i = 0; i < n; ++i)
    mesh.triangles.push_back({ bottom_pole, ringVertex(last, i + 1), ringVertex(last, i) });
  return mesh;
}

}  // namespace human_model
