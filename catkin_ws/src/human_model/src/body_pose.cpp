#include "body_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace human_model
{
namespace
{

using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d rotationX(double angle) { return Eigen::AngleAxisd(angle, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d rotationY(double angle) { return Eigen::AngleAxisd(angle, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d rotationZ(double angle) { return Eigen::AngleAxisd(angle, Vector3d::UnitZ()).toRotationMatrix(); }

/// Sagittal rotation of a segment hanging along local -z, tilted `forward` (radians) towards +x.
Matrix3d tiltedForward(double forward) { return rotationY(-forward); }

/// Rotation whose local -z points along `direction`, local x as close to `forward` as possible (a
/// capsule does not care about its twist; this just keeps frames continuous).
Matrix3d limbFrame(const Vector3d& direction, const Vector3d& forward)
{
  const Vector3d z = -direction.normalized();
  Vector3d x = forward - forward.dot(z) * z;
  if (x.norm() < 1e-3)
    x = Vector3d::UnitZ() - z.z() * z;
  x.normalize();
  Matrix3d rotation;
  rotation << x, z.cross(x), z;
  return rotation;
}

Eigen::Isometry3d frame(const Matrix3d& rotation, const Vector3d& origin)
{
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = rotation;
  transform.translation() = origin;
  return transform;
}

// --- Gait ---------------------------------------------------------------------------------------

// At this speed the stride is kStrideToStatureAtComfort x stature (about 110 steps/min for a
// 1.75 m man, as in typical gait laboratory data).
constexpr double kComfortableSpeedMps = 1.35;
constexpr double kStrideToStatureAtComfort = 0.84;

struct GaitKey
{
  double phase;
  double angle_deg;
};

// One leg's curves from its own heel strike (phase 0) at comfortable speed, after the shape of
// Winter's normal-gait data: loading flexion in stance, 60 degrees of knee flexion in swing to
// clear the floor; heel strike toes up, foot flat in mid stance, heel rise into push-off.
const GaitKey kKneeFlexion[] = { { 0.0, 3 }, { 0.15, 18 }, { 0.40, 5 }, { 0.60, 38 }, { 0.73, 60 }, { 0.88, 25 } };
const GaitKey kFootPitchToesUp[] = { { 0.0, 15 }, { 0.10, 0 }, { 0.35, 0 }, { 0.62, -35 }, { 0.80, 0 } };

/// Smoothstep between keys (sorted, the first at phase 0), wrapping from the last key to the first.
template <std::size_t N>
double cyclicCurve(const GaitKey (&keys)[N], double phase)
{
  std::size_t i = N - 1;
  while (keys[i].phase > phase)
    --i;
  const GaitKey& from = keys[i];
  const GaitKey& to = keys[(i + 1) % N];
  const double to_phase = i + 1 < N ? to.phase : 1.0;
  const double t = (phase - from.phase) / (to_phase - from.phase);
  const double smooth = t * t * (3.0 - 2.0 * t);
  return radiansFromDegrees(from.angle_deg + (to.angle_deg - from.angle_deg) * smooth);
}

double wrapPhase(double phase) { return phase - std::floor(phase); }

// --- Legs ---------------------------------------------------------------------------------------

/// Sagittal leg angles, radians: thigh and shank tilt forward from hanging straight down; foot pitch
/// toes up from flat.
struct LegAngles
{
  double thigh_forward = 0.0;
  double shank_forward = 0.0;
  double foot_toes_up = 0.0;
};

struct LegPose
{
  Vector3d hip, knee, ankle, ball_of_foot;
  Matrix3d thigh, shank, foot;
};

LegPose legChain(const Anthropometry& body, Side side, const Vector3d& pelvis, const LegAngles& angles)
{
  LegPose leg;
  leg.hip = pelvis + Vector3d(0.0, lateralSign(side) * hipJointOffset(body), 0.0);
  leg.thigh = tiltedForward(angles.thigh_forward);
  leg.knee = leg.hip + leg.thigh * Vector3d(0.0, 0.0, -body.thigh_length_m);
  leg.shank = tiltedForward(angles.shank_forward);
  leg.ankle = leg.knee + leg.shank * Vector3d(0.0, 0.0, -body.shank_length_m);
  leg.foot = rotationY(-angles.foot_toes_up);  // tips the toes (+x) up
  leg.ball_of_foot = leg.ankle + leg.foot * Vector3d(ballOfFootOffset(body), 0.0, -body.ankle_height_m);
  return leg;
}

/// Lowest point of the foot box and of the shank capsule (the parts that can touch the floor).
double lowestPoint(const Anthropometry& body, const LegPose& leg)
{
  double lowest = std::min(leg.knee.z(), leg.ankle.z()) - body.shank_radius_m;
  for (double x : { -body.heel_length_m, body.foot_length_m - body.heel_length_m })
    for (double z : { -body.ankle_height_m, 0.0 })
      lowest = std::min(lowest, (leg.ankle + leg.foot * Vector3d(x, 0.0, z)).z());
  return lowest;
}

/// How much the comfortable-speed joint curves are scaled: with the stride relative to the
/// comfortable one, capped so fast walking does not overbend joints.
double gaitCurveScale(const Anthropometry& body, double stride_m)
{
  return std::min(1.3, stride_m / (kStrideToStatureAtComfort * body.stature_m));
}

LegAngles walkingLeg(const Anthropometry& body, double stride_m, double leg_phase)
{
  // Straight legs at heel strike span one step (half a stride) between the ankles.
  const double leg_length = body.thigh_length_m + body.shank_length_m;
  const double hip_amplitude = std::asin(std::min(0.9, 0.25 * stride_m / leg_length));
  const double curve_scale = gaitCurveScale(body, stride_m);
  LegAngles angles;
  angles.thigh_forward = hip_amplitude * std::cos(2.0 * M_PI * leg_phase);
  angles.shank_forward = angles.thigh_forward - curve_scale * cyclicCurve(kKneeFlexion, leg_phase);
  angles.foot_toes_up = curve_scale * cyclicCurve(kFootPitchToesUp, leg_phase);
  return angles;
}

// Thighs may slope up to this much when the seat does not match the lower-leg length.
const double kMaxSeatedThighSlope = radiansFromDegrees(35.0);

/// Thigh from the hip to a knee as high as a vertical shank with the foot flat on the floor
/// allows; if the thigh slope limit keeps the knee too low, the shank slopes forward instead.
LegAngles sittingLeg(const Anthropometry& body, double hip_height)
{
  const double knee_height_for_vertical_shank = body.ankle_height_m + body.shank_length_m;
  const double slope_down = std::asin(std::clamp((hip_height - knee_height_for_vertical_shank) / body.thigh_length_m,
                                                 -std::sin(kMaxSeatedThighSlope), std::sin(kMaxSeatedThighSlope)));
  const double knee_height = hip_height - body.thigh_length_m * std::sin(slope_down);
  LegAngles angles;
  angles.thigh_forward = 0.5 * M_PI - slope_down;
  const double shank_drop = knee_height - body.ankle_height_m;
  angles.shank_forward =
      shank_drop >= body.shank_length_m ? 0.0 : std::acos(std::clamp(shank_drop / body.shank_length_m, 0.0, 1.0));
  return angles;
}

// --- Arms ---------------------------------------------------------------------------------------

struct ArmPose
{
  Vector3d elbow, wrist, palm_centre;
  Matrix3d upper_arm, forearm, hand;
};

// Hanging arms are held slightly out and bent so that hands clear the hips.
const double kHangingAbduction = radiansFromDegrees(7.0);
const double kHangingElbowFlexion = radiansFromDegrees(10.0);
// Walking: shoulder swing amplitude at comfortable speed.
const double kArmSwingAmplitude = radiansFromDegrees(20.0);
// Sitting: forearms held forward above the thighs, as on armrests or a desk.
const double kSeatedShoulderFlexion = radiansFromDegrees(10.0);
const double kSeatedElbowFlexion = radiansFromDegrees(75.0);

void placePalmCentre(const Anthropometry& body, ArmPose& arm)
{
  arm.palm_centre = arm.wrist + arm.hand * Vector3d(0.0, 0.0, -palmCentreOffset(body));
}

/// Arm in the sagittal plane (slightly abducted): shoulder flexion forward, elbow flexion forward,
/// palm facing the thigh.
ArmPose hangingArm(const Anthropometry& body, Side side, const Vector3d& shoulder, double shoulder_flexion,
                   double elbow_flexion)
{
  const double sign = lateralSign(side);
  ArmPose arm;
  arm.upper_arm = tiltedForward(shoulder_flexion) * rotationX(sign * kHangingAbduction);
  arm.elbow = shoulder + arm.upper_arm * Vector3d(0.0, 0.0, -body.upper_arm_length_m);
  arm.forearm = arm.upper_arm * tiltedForward(elbow_flexion);
  arm.wrist = arm.elbow + arm.forearm * Vector3d(0.0, 0.0, -body.forearm_length_m);
  arm.hand = arm.forearm * rotationZ(-sign * 0.5 * M_PI);  // palm (+x) turned medially
  placePalmCentre(body, arm);
  return arm;
}

/// Upper arm out to the side, 20 degrees above horizontal and 10 degrees forward; forearm vertical;
/// fingers up and palm to the front, as in waving at a camera facing the person.
ArmPose raisedArm(const Anthropometry& body, Side side, const Vector3d& shoulder)
{
  const double elevation = radiansFromDegrees(20.0), forward = radiansFromDegrees(10.0);
  const Vector3d upper_arm_direction(std::sin(forward) * std::cos(elevation),
                                     lateralSign(side) * std::cos(forward) * std::cos(elevation), std::sin(elevation));
  ArmPose arm;
  arm.upper_arm = limbFrame(upper_arm_direction, Vector3d::UnitX());
  arm.elbow = shoulder + body.upper_arm_length_m * upper_arm_direction;
  arm.forearm = limbFrame(Vector3d::UnitZ(), Vector3d::UnitX());
  arm.wrist = arm.elbow + body.forearm_length_m * Vector3d::UnitZ();
  arm.hand = arm.forearm;  // fingers along the forearm, palm (+x) forward
  placePalmCentre(body, arm);
  return arm;
}

/// Two-link reach of the palm centre (the wrist held straight) towards `target`, clamped to the
/// reachable distances; the elbow drops down and a little outwards, and the palm faces down.
ArmPose reachingArm(const Anthropometry& body, Side side, const Vector3d& shoulder, const Vector3d& target)
{
  const double sign = lateralSign(side);
  const double upper = body.upper_arm_length_m;
  const double lower = body.forearm_length_m + palmCentreOffset(body);
  const Vector3d offset = target - shoulder;
  const Vector3d towards = offset.norm() > 1e-9 ? Vector3d(offset.normalized()) : Vector3d::UnitX();
  const double distance = std::clamp(offset.norm(), std::abs(upper - lower) + 1e-6, upper + lower);

  Vector3d elbow_pole = Vector3d(0.0, 0.5 * sign, -1.0);
  elbow_pole -= elbow_pole.dot(towards) * towards;
  if (elbow_pole.norm() < 1e-6)
    elbow_pole = Vector3d(0.0, sign, 0.0) - sign * towards.y() * towards;
  elbow_pole.normalize();
  const double shoulder_angle = std::acos(
      std::clamp((upper * upper + distance * distance - lower * lower) / (2.0 * upper * distance), -1.0, 1.0));

  ArmPose arm;
  arm.elbow = shoulder + upper * (std::cos(shoulder_angle) * towards + std::sin(shoulder_angle) * elbow_pole);
  const Vector3d palm_centre = shoulder + distance * towards;
  const Vector3d forearm_direction = (palm_centre - arm.elbow).normalized();
  arm.wrist = arm.elbow + body.forearm_length_m * forearm_direction;
  arm.upper_arm = limbFrame(arm.elbow - shoulder, Vector3d::UnitX());
  arm.forearm = limbFrame(forearm_direction, Vector3d::UnitX());

  Vector3d palm_normal = -Vector3d::UnitZ() + forearm_direction.z() * forearm_direction;
  if (palm_normal.norm() < 0.1)  // reaching straight up or down: palm towards the midline
    palm_normal = Vector3d(0.0, -sign, 0.0) - (-sign * forearm_direction.y()) * forearm_direction;
  palm_normal.normalize();
  const Vector3d hand_z = -forearm_direction;
  arm.hand << palm_normal, hand_z.cross(palm_normal), hand_z;
  placePalmCentre(body, arm);
  return arm;
}

// --- Whole body ---------------------------------------------------------------------------------

void requireFinite(double value, const char* what)
{
  if (!std::isfinite(value))
    throw std::invalid_argument(std::string("BodyState: ") + what + " is not finite");
}

void validate(const BodyState& state)
{
  requireFinite(state.position_xy.x(), "position_xy.x");
  requireFinite(state.position_xy.y(), "position_xy.y");
  requireFinite(state.heading_rad, "heading_rad");
  requireFinite(state.walk_speed_mps, "walk_speed_mps");
  requireFinite(state.gait_phase, "gait_phase");
  requireFinite(state.seat_height_m, "seat_height_m");
  if (state.walk_speed_mps < 0.0)
    throw std::invalid_argument("BodyState: walk_speed_mps is negative");
  if (state.seat_height_m < 0.0)
    throw std::invalid_argument("BodyState: seat_height_m is negative");
  for (const auto* reach : { &state.reach_left, &state.reach_right })
    if (*reach && !(*reach)->allFinite())
      throw std::invalid_argument("BodyState: a reach target is not finite");
}

std::size_t index(Joint joint) { return static_cast<std::size_t>(joint); }
std::size_t index(Segment segment) { return static_cast<std::size_t>(segment); }
Joint sided(Joint left_joint, Side side)
{
  return static_cast<Joint>(index(left_joint) + (side == Side::Left ? 0 : 1));
}

}  // namespace

double strideLength(const Anthropometry& body, double walk_speed_mps)
{
  if (!(walk_speed_mps > 0.0))
    return 0.0;
  return kStrideToStatureAtComfort * body.stature_m * std::sqrt(walk_speed_mps / kComfortableSpeedMps);
}

BodyPose poseBody(const Anthropometry& body, const BodyState& state)
{
  validate(state);
  const Eigen::Isometry3d world_T_body = Eigen::Translation3d(state.position_xy.x(), state.position_xy.y(), 0.0) *
                                         Eigen::AngleAxisd(state.heading_rad, Vector3d::UnitZ());
  const bool walking = !state.sitting && state.walk_speed_mps > 0.0;
  const double stride_m = walking ? strideLength(body, state.walk_speed_mps) : 0.0;
  const double phase = wrapPhase(state.gait_phase);
  auto legPhase = [phase](Side side) { return wrapPhase(phase + (side == Side::Left ? 0.0 : 0.5)); };

  // Legs first, with the pelvis at the floor: the pelvis then rises until the lowest foot touches
  // the floor (standing, walking) or the buttocks rest on the seat (sitting; higher only if the
  // feet would otherwise sink into the floor).
  const double seated_hip_height = state.seat_height_m + body.thigh_radius_m;
  std::array<LegPose, 2> legs;
  double lowest = std::numeric_limits<double>::infinity();
  for (Side side : kSides)
  {
    const LegAngles angles = state.sitting ? sittingLeg(body, seated_hip_height)
                             : walking     ? walkingLeg(body, stride_m, legPhase(side))
                                           : LegAngles{};
    LegPose& leg = legs[static_cast<std::size_t>(side)];
    leg = legChain(body, side, Vector3d::Zero(), angles);
    lowest = std::min(lowest, lowestPoint(body, leg));
  }
  const double pelvis_height = state.sitting ? std::max(seated_hip_height, -lowest) : -lowest;
  const Vector3d lift(0.0, 0.0, pelvis_height);
  for (LegPose& leg : legs)
  {
    leg.hip += lift;
    leg.knee += lift;
    leg.ankle += lift;
    leg.ball_of_foot += lift;
  }

  const Vector3d pelvis = lift;
  const Vector3d spine_mid = pelvis + Vector3d(0.0, 0.0, body.pelvis_height_m);
  const Vector3d neck = spine_mid + Vector3d(0.0, 0.0, body.torso_height_m);
  const Vector3d head = neck + Vector3d(0.0, 0.0, body.neck_length_m + 0.5 * body.head_height_m);

  std::array<ArmPose, 2> arms;
  std::array<Vector3d, 2> shoulders;
  for (Side side : kSides)
  {
    const std::size_t s = static_cast<std::size_t>(side);
    shoulders[s] = neck + Vector3d(0.0, lateralSign(side) * shoulderJointOffset(body), 0.0);
    const auto& reach = side == Side::Left ? state.reach_left : state.reach_right;
    const bool raise = side == Side::Left ? state.raise_left : state.raise_right;
    if (reach)
      arms[s] = reachingArm(body, side, shoulders[s], world_T_body.inverse() * *reach);
    else if (raise)
      arms[s] = raisedArm(body, side, shoulders[s]);
    else if (state.sitting)
      arms[s] = hangingArm(body, side, shoulders[s], kSeatedShoulderFlexion, kSeatedElbowFlexion);
    else if (walking)
    {
      // Counter-swing: each arm is back while the leg of its side is forward; the elbow bends more
      // on the forward swing.
      const double flexion =
          -gaitCurveScale(body, stride_m) * kArmSwingAmplitude * std::cos(2.0 * M_PI * legPhase(side));
      arms[s] = hangingArm(body, side, shoulders[s], flexion, kHangingElbowFlexion + 0.8 * std::max(0.0, flexion));
    }
    else
      arms[s] = hangingArm(body, side, shoulders[s], 0.0, kHangingElbowFlexion);
  }

  BodyPose pose;
  auto setSegment = [&](Segment segment, const Matrix3d& rotation, const Vector3d& origin)
  { pose.segment_frames[index(segment)] = world_T_body * frame(rotation, origin); };
  auto setJoint = [&](Joint joint, const Vector3d& position) { pose.joints[index(joint)] = world_T_body * position; };

  const Matrix3d upright = Matrix3d::Identity();
  setSegment(Segment::Head, upright, head);
  setSegment(Segment::Neck, upright, neck);
  setSegment(Segment::Torso, upright, spine_mid);
  setSegment(Segment::Pelvis, upright, pelvis);
  setJoint(Joint::Head, head);
  setJoint(Joint::Neck, neck);
  setJoint(Joint::SpineMid, spine_mid);
  setJoint(Joint::Pelvis, pelvis);
  for (Side side : kSides)
  {
    const std::size_t s = static_cast<std::size_t>(side);
    const ArmPose& arm = arms[s];
    setSegment(sided(Segment::UpperArmLeft, side), arm.upper_arm, shoulders[s]);
    setSegment(sided(Segment::ForearmLeft, side), arm.forearm, arm.elbow);
    setSegment(sided(Segment::HandLeft, side), arm.hand, arm.wrist);
    setJoint(sided(Joint::ShoulderLeft, side), shoulders[s]);
    setJoint(sided(Joint::ElbowLeft, side), arm.elbow);
    setJoint(sided(Joint::WristLeft, side), arm.wrist);
    setJoint(sided(Joint::HandLeft, side), arm.palm_centre);

    const LegPose& leg = legs[s];
    setSegment(sided(Segment::ThighLeft, side), leg.thigh, leg.hip);
    setSegment(sided(Segment::ShankLeft, side), leg.shank, leg.knee);
    setSegment(sided(Segment::FootLeft, side), leg.foot, leg.ankle);
    setJoint(sided(Joint::HipLeft, side), leg.hip);
    setJoint(sided(Joint::KneeLeft, side), leg.knee);
    setJoint(sided(Joint::AnkleLeft, side), leg.ankle);
    setJoint(sided(Joint::FootLeft, side), leg.ball_of_foot);
  }
  return pose;
}

}  // namespace human_model
