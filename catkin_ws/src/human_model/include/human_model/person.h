// The articulated human of the cell simulator: shapes for rendering and collision, a pose per
// instant, and the skeleton a tracker should report.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "cell_model/triangle_mesh.h"
#include "human_model/anthropometry.h"

namespace human_model
{

enum class HandState
{
  Open,    ///< flat palm, spread fingers and thumb
  Closed,  ///< fist
};

/// Skeleton joints, Kinect-V2-like. Head: centre of the head. Neck: base of the neck at shoulder
/// level. Hand: centre of the palm. SpineMid: top of the pelvis. Pelvis: midpoint of the hip joints.
/// Foot: sole point under the ball of the foot (75 % of the foot length from the heel).
enum class Joint
{
  Head,
  Neck,
  ShoulderLeft,
  ShoulderRight,
  ElbowLeft,
  ElbowRight,
  WristLeft,
  WristRight,
  HandLeft,
  HandRight,
  SpineMid,
  Pelvis,
  HipLeft,
  HipRight,
  KneeLeft,
  KneeRight,
  AnkleLeft,
  AnkleRight,
  FootLeft,
  FootRight,
  Count
};

/// snake_case name: "head", "neck", "shoulder_left", ..., "foot_right"; "unknown" for Joint::Count.
const char* jointName(Joint joint);

/// Joint positions in the cell frame (metres), indexed by static_cast<std::size_t>(Joint).
using Skeleton = std::array<Eigen::Vector3d, static_cast<std::size_t>(Joint::Count)>;

/// Everything that sets the pose at one instant. All angles radians, positions in the cell frame
/// (z up, floor at z = 0). Precedence per arm: reach, else raise, else the arm hangs (and swings
/// when walking). Sitting ignores walk_speed_mps.
struct BodyState
{
  Eigen::Vector2d position_xy{ 0, 0 };  ///< floor point between the feet (standing) / under the pelvis
  double heading_rad = 0.0;             ///< direction faced, yaw about z from +x
  double walk_speed_mps = 0.0;          ///< 0 = standing still; > 0 swings legs and arms
  double gait_phase = 0.0;              ///< [0,1): left heel strike at 0, right at 0.5 (wrapped)
  bool sitting = false;
  double seat_height_m = 0.45;                   ///< seat surface above the floor, when sitting
  bool raise_left = false, raise_right = false;  ///< hand raised above the shoulder, forearm up, palm to the front
  /// World point the palm centre reaches towards (clamped to arm length); unset = no reach.
  std::optional<Eigen::Vector3d> reach_left, reach_right;
  HandState left_hand = HandState::Open, right_hand = HandState::Open;
};

/// A convex primitive in its part's local frame (for Bullet). size: Capsule (radius, half-length of
/// the cylinder part, 0) along local z, like btCapsuleShapeZ(radius, 2 * half-length); Box (half
/// extents); Sphere (radius, 0, 0).
struct ConvexPrimitive
{
  enum class Type
  {
    Capsule,
    Box,
    Sphere
  } type;
  Eigen::Isometry3d local_pose;  ///< part frame <- primitive frame
  Eigen::Vector3d size;          ///< metres, see above
};

/// One rigid body part: its triangle mesh (part-local frame, metres) and the same solid as convex
/// primitives. Every mesh vertex lies on the surface of one of the primitives.
struct PartShape
{
  std::string name;
  cell_model::TriangleMesh mesh;
  std::vector<ConvexPrimitive> primitives;
};

/// A shape of Person::shapes() (by index) at its pose: cell frame <- part frame.
struct PlacedPart
{
  std::size_t shape;
  Eigen::Isometry3d world_T_part;
};

/// One person: fixed body dimensions, a fixed set of shapes, and a pose computed per BodyState.
///
/// Part frames (x forward, y to the person's left, z up when standing with arms hanging):
///  - head: head centre; neck: base of the neck, z up along it; torso: mid spine, z up to the
///    neck; pelvis: midpoint of the hip joints.
///  - upper_arm_*, forearm_*, thigh_*, shank_*: proximal joint, the segment runs along local -z to
///    the distal joint.
///  - hand_open_*, hand_closed_*: wrist; fingers along local -z, palm facing local +x, thumb
///    towards +y (left hand) / -y (right hand).
///  - foot_*: ankle joint; toes along local +x, sole at local z = -ankle height.
class Person
{
public:
  /// Builds the shapes. Throws std::invalid_argument if Anthropometry::validate() does.
  explicit Person(const Anthropometry& body);

  const Anthropometry& body() const { return body_; }

  /// Fixed set of shapes of this person, owned by it and built once, in this order: head, neck,
  /// torso, pelvis, upper_arm_left/right, forearm_left/right, hand_open_left/right,
  /// hand_closed_left/right, thigh_left/right, shank_left/right, foot_left/right. Meshes are
  /// uploaded once by a renderer; references stay valid for the lifetime of the Person.
  const std::vector<PartShape>& shapes() const { return shapes_; }

  /// Which shapes are present and where, for a state: every shape except that exactly one of the
  /// open/closed hand is present per side. Throws std::invalid_argument for a non-finite or
  /// negative value in the state. Nothing goes below the floor: standing and walking, the pelvis
  /// height puts the lowest foot on the floor; sitting, the buttocks rest on the seat unless the
  /// seat is too low for the legs (thighs rise at most 35 degrees), then the pelvis stays higher.
  std::vector<PlacedPart> place(const BodyState& state) const;

  /// Joint positions for a state, from the same kinematics as place().
  Skeleton skeleton(const BodyState& state) const;

  /// Length of one gait cycle (two steps), metres: 0.84 * stature at 1.35 m/s, scaling with the
  /// square root of speed (longer and quicker steps both contribute to walking faster). 0 for
  /// speed <= 0.
  double strideLength(double walk_speed_mps) const;

  /// Walking advances the gait phase at this rate, cycles per second: speed / stride length.
  /// Helper for the simulator; 0 for speed <= 0.
  double gaitPhaseRate(double walk_speed_mps) const;

private:
  Anthropometry body_;
  std::vector<PartShape> shapes_;
};

}  // namespace human_model
