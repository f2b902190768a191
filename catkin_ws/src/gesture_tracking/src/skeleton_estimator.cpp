#include "gesture_tracking/skeleton_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "human_model/anthropometry.h"

namespace gesture_tracking
{

using human_model::Joint;

namespace
{

std::size_t index(Joint j) { return static_cast<std::size_t>(j); }

/// A point in the person's frame: u to their left, v towards the camera, h up (m).
struct BodyPoint
{
  double u, v, h;
  float area;
  std::size_t i;  ///< index in the cloud
};

double median(std::vector<double> values)
{
  if (values.empty())
    return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

/// The k-th largest value (0 = the largest) or `fallback`.
double kthLargest(std::vector<double> values, std::size_t k, double fallback)
{
  if (values.empty())
    return fallback;
  k = std::min(k, values.size() - 1);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end(), std::greater<double>());
  return values[k];
}

}  // namespace

void SkeletonConfig::validate() const
{
  if (!(open_relief_m < closed_relief_m) || !(std::abs(open_relief_m) < 0.05) || !(std::abs(closed_relief_m) < 0.05))
    throw std::invalid_argument("skeleton.open_relief_m: must be below closed_relief_m, both within +-0.05 m");
  if (min_hand_points < 1)
    throw std::invalid_argument("skeleton.min_hand_points: must be >= 1");
  if (!(min_arm_area_m2 > 0.0))
    throw std::invalid_argument("skeleton.min_arm_area_m2: must be > 0");
  if (!(raised_height_ratio > 0.0) || !(raised_height_ratio < 0.4))
    throw std::invalid_argument("skeleton.raised_height_ratio: must be in (0, 0.4)");
}

bool isEstimatedJoint(Joint joint)
{
  switch (joint)
  {
    case Joint::Head:
    case Joint::Neck:
    case Joint::ShoulderLeft:
    case Joint::ShoulderRight:
    case Joint::ElbowLeft:
    case Joint::ElbowRight:
    case Joint::WristLeft:
    case Joint::WristRight:
    case Joint::HandLeft:
    case Joint::HandRight:
    case Joint::SpineMid:
    case Joint::Pelvis:
    case Joint::HipLeft:
    case Joint::HipRight:
      return true;
    default:
      return false;
  }
}

SkeletonEstimator::SkeletonEstimator(const SkeletonConfig& config) : config_(config) { config_.validate(); }

SkeletonEstimate SkeletonEstimator::estimate(const PersonCloud& person, const Eigen::Vector3d& camera_position) const
{
  SkeletonEstimate out;
  const std::vector<Eigen::Vector3f>& cloud = person.points;
  const double top_all = person.top_m;

  // 1. The trunk's column: the horizontal median of the points in the trunk's height band, for
  // now in the cell frame. The person faces the camera.
  std::vector<double> xs, ys;
  for (const Eigen::Vector3f& p : cloud)
    if (p.z() > 0.45 * top_all && p.z() < 0.75 * top_all)
    {
      xs.push_back(p.x());
      ys.push_back(p.y());
    }
  Eigen::Vector2d surface_xy = xs.empty() ? person.floor_xy : Eigen::Vector2d(median(xs), median(ys));
  Eigen::Vector2d forward = camera_position.head<2>() - surface_xy;
  forward = forward.norm() > 1e-6 ? Eigen::Vector2d(forward.normalized()) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d left(-forward.y(), forward.x());
  out.heading_rad = std::atan2(forward.y(), forward.x());

  std::vector<BodyPoint> body;
  body.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
  {
    const Eigen::Vector2d d = cloud[i].head<2>().cast<double>() - surface_xy;
    body.push_back({ d.dot(left), d.dot(forward), static_cast<double>(cloud[i].z()), person.pixel_area_m2[i], i });
  }

  // 2. The head's top (the column within a head's width of the trunk's axis; raised hands are
  // further out), the trunk's front surface, and whether the person sits: thighs reaching
  // towards the camera at seat height.
  std::vector<double> head_column;
  for (const BodyPoint& b : body)
    if (std::abs(b.u) < 0.12)
      head_column.push_back(b.h);
  const double top = kthLargest(head_column, 3, top_all);
  std::vector<double> front;
  for (const BodyPoint& b : body)
    if (std::abs(b.u) < 0.12 && b.h > 0.5 * top && b.h < 0.7 * top)
      front.push_back(b.v);
  const double front_v = front.empty() ? 0.0 : median(front);
  // The thighs' upper surface, between the trunk and the knees (the shanks below the knees and
  // the knees' fronts are lower).
  std::vector<double> thighs;
  for (const BodyPoint& b : body)
    if (b.h > 0.25 && b.h < 0.8 && b.v > front_v + 0.15 && b.v < front_v + 0.32 && std::abs(b.u) < 0.3)
      thighs.push_back(b.h);
  out.sitting = thighs.size() >= std::max<std::size_t>(20, cloud.size() / 40);

  // 3. Stature and the trunk's joints from the ratios. Standing, the head's top is the stature;
  // seated, the thighs' upper surface is one thigh radius above the hip joints, which are the
  // pelvis, trunk, neck and head (0.47 statures) below the top.
  const human_model::Anthropometry nominal = human_model::Anthropometry::fromStature(1.0);
  double stature = top;
  double hip_h;
  if (out.sitting)
  {
    const double upper = nominal.pelvis_height_m + nominal.torso_height_m + nominal.neck_length_m + nominal.head_height_m;
    const double thigh_top = kthLargest(thighs, thighs.size() / 4, 0.0);  // the upper quartile
    // thigh_top = hip_h + radius * stature and top = hip_h + upper * stature.
    stature = std::clamp((top - thigh_top) / (upper - nominal.thigh_radius_m), 1.2, 2.2);
    hip_h = top - upper * stature;
  }
  else
  {
    stature = std::clamp(top, 1.2, 2.2);
    hip_h = stature * (nominal.ankle_height_m + nominal.shank_length_m + nominal.thigh_length_m);
  }
  out.stature_m = stature;
  const human_model::Anthropometry b = human_model::Anthropometry::fromStature(stature);
  const double spine_h = hip_h + b.pelvis_height_m;
  const double shoulder_h = spine_h + b.torso_height_m;
  const double head_h = shoulder_h + b.neck_length_m + 0.5 * b.head_height_m;
  // The trunk's axis lies half a chest behind its front surface.
  const double axis_v = front_v - 0.5 * b.chest_depth_m;

  const Eigen::Vector2d axis_xy = surface_xy + axis_v * forward;
  out.floor_xy = axis_xy;
  auto cellPoint = [&](double u, double v, double h)
  {
    const Eigen::Vector2d xy = surface_xy + u * left + v * forward;
    return Eigen::Vector3d(xy.x(), xy.y(), h);
  };
  auto set = [&](Joint j, const Eigen::Vector3d& p, double confidence)
  {
    out.joints[index(j)] = p;
    out.estimated[index(j)] = true;
    out.confidence[index(j)] = confidence;
  };

  // The head: the centre of its points' u (it may lean), its centre one radius behind the face.
  std::vector<double> head_u;
  for (const BodyPoint& p : body)
    if (std::abs(p.u) < 0.15 && p.h > top - b.head_height_m)
      head_u.push_back(p.u);
  const double torso_confidence = front.size() >= 30 ? 0.8 : 0.4;
  set(Joint::Head, cellPoint(head_u.empty() ? 0.0 : median(head_u), axis_v, head_h), head_u.size() >= 20 ? 0.8 : 0.4);
  set(Joint::Neck, cellPoint(0.0, axis_v, shoulder_h), torso_confidence);
  set(Joint::SpineMid, cellPoint(0.0, axis_v, spine_h), torso_confidence);
  set(Joint::Pelvis, cellPoint(0.0, axis_v, hip_h), torso_confidence * 0.8);
  const double hip_offset = 0.25 * b.hip_breadth_m;
  set(Joint::HipLeft, cellPoint(hip_offset, axis_v, hip_h), torso_confidence * 0.8);
  set(Joint::HipRight, cellPoint(-hip_offset, axis_v, hip_h), torso_confidence * 0.8);

  // 4. The arms.
  const double shoulder_offset = 0.5 * b.shoulder_breadth_m - b.upper_arm_radius_m;
  const Eigen::Vector3d camera = camera_position;
  for (int side = 0; side < 2; ++side)
  {
    const double sign = side == 0 ? 1.0 : -1.0;  // left: +u
    const Joint shoulder_joint = side == 0 ? Joint::ShoulderLeft : Joint::ShoulderRight;
    const Joint elbow_joint = side == 0 ? Joint::ElbowLeft : Joint::ElbowRight;
    const Joint wrist_joint = side == 0 ? Joint::WristLeft : Joint::WristRight;
    const Joint hand_joint = side == 0 ? Joint::HandLeft : Joint::HandRight;
    HandEstimate& hand = side == 0 ? out.left : out.right;
    const Eigen::Vector3d shoulder = cellPoint(sign * shoulder_offset, axis_v, shoulder_h);
    set(shoulder_joint, shoulder, torso_confidence);

    // Points of this side clear of the trunk: beyond the shoulders, or above them beside the head.
    std::vector<std::size_t> arm;
    double arm_area = 0.0;
    for (const BodyPoint& p : body)
    {
      const double out_u = sign * p.u;
      if (out_u <= 0.0 || p.h < spine_h)
        continue;
      if (out_u > 0.5 * b.shoulder_breadth_m + 0.05 || (p.h > shoulder_h + 0.1 && out_u > b.head_radius_m + 0.04))
      {
        arm.push_back(p.i);
        arm_area += p.area;
      }
    }
    auto towardsCamera = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d((camera - p).normalized()); };
    if (arm_area < config_.min_arm_area_m2)
    {
      // Along the body: the ratios' hanging arm.
      const Eigen::Vector3d elbow = shoulder - Eigen::Vector3d(0, 0, b.upper_arm_length_m);
      const Eigen::Vector3d wrist = elbow - Eigen::Vector3d(0, 0, b.forearm_length_m);
      set(elbow_joint, elbow, 0.3);
      set(wrist_joint, wrist, 0.2);
      set(hand_joint, wrist - Eigen::Vector3d(0, 0, 0.5 * b.palm_length_m), 0.2);
      continue;
    }
    hand.tracked = true;
    // The far end: the mean of the few points farthest from the shoulder.
    std::vector<std::pair<double, std::size_t>> far;
    far.reserve(arm.size());
    for (std::size_t i : arm)
      far.emplace_back((cloud[i].cast<double>() - shoulder).norm(), i);
    const std::size_t n_far = std::min<std::size_t>(5, far.size());
    std::partial_sort(far.begin(), far.begin() + static_cast<std::ptrdiff_t>(n_far), far.end(),
                      [](const auto& a, const auto& c) { return a.first > c.first; });
    Eigen::Vector3d end = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < n_far; ++k)
      end += cloud[far[k].second].cast<double>();
    end /= static_cast<double>(n_far);

    // The elbow: the arm's points one upper arm from the shoulder, behind their surface by the
    // forearm's radius; a straight arm when there are none.
    Eigen::Vector3d elbow_sum = Eigen::Vector3d::Zero();
    int elbow_n = 0;
    for (const auto& [distance, i] : far)
      if (std::abs(distance - b.upper_arm_length_m) < 0.04)
      {
        elbow_sum += cloud[i].cast<double>();
        ++elbow_n;
      }
    Eigen::Vector3d elbow = elbow_n >= 3 ? Eigen::Vector3d(elbow_sum / elbow_n)
                                         : Eigen::Vector3d(shoulder + b.upper_arm_length_m * (end - shoulder).normalized());
    if (elbow_n >= 3)
      elbow -= b.forearm_radius_m * towardsCamera(elbow);
    const Eigen::Vector3d direction = (end - elbow).norm() > 1e-6 ? Eigen::Vector3d((end - elbow).normalized())
                                                                  : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d wrist = elbow + b.forearm_length_m * direction;

    // The hand: the points beyond the wrist, near the forearm's line.
    Eigen::Vector3d hand_sum = Eigen::Vector3d::Zero();
    double length = 0.0;
    int hand_n = 0;
    for (std::size_t i : arm)
    {
      const Eigen::Vector3d rel = cloud[i].cast<double>() - wrist;
      const double along = rel.dot(direction);
      if (along < 0.0 || (rel - along * direction).norm() > b.hand_length_m)
        continue;
      hand_sum += cloud[i].cast<double>();
      length = std::max(length, along);
      ++hand_n;
    }
    hand.points = hand_n;
    hand.length_m = length;
    {
      // The relief: the hand's top (within 0.05 statures of the far end) against the middle of
      // the forearm, both as their points' median distance towards the camera.
      std::vector<double> hand_v, forearm_v;
      for (std::size_t i : arm)
      {
        const double along = (cloud[i].cast<double>() - elbow).dot(direction);
        const double to_end = (end - cloud[i].cast<double>()).dot(direction);
        if (to_end >= 0.0 && to_end < 0.05 * stature)
          hand_v.push_back(body[i].v);
        else if (along > 0.25 * b.forearm_length_m && along < 0.6 * b.forearm_length_m)
          forearm_v.push_back(body[i].v);
      }
      hand.relief_m = hand_v.size() >= 3 && forearm_v.size() >= 3 ? median(hand_v) - median(forearm_v) : 0.0;
    }
    const Eigen::Vector3d hand_centre =
        hand_n > 0 ? Eigen::Vector3d(hand_sum / hand_n + 0.5 * b.hand_thickness_m * -towardsCamera(hand_sum / hand_n))
                   : Eigen::Vector3d(wrist + 0.5 * b.palm_length_m * direction);
    set(elbow_joint, elbow, elbow_n >= 3 ? 0.8 : 0.5);
    set(wrist_joint, wrist, 0.6);
    set(hand_joint, hand_centre, hand_n >= config_.min_hand_points ? 0.8 : 0.4);
    hand.raised = hand_centre.z() > shoulder_h + config_.raised_height_ratio * stature && direction.z() > 0.7;

    // The hand's state from its relief.
    if (hand_n < config_.min_hand_points)
      continue;
    if (hand.relief_m <= config_.open_relief_m)
      hand.state = HandState::Open;
    else if (hand.relief_m >= config_.closed_relief_m)
      hand.state = HandState::Closed;
    const double mid = 0.5 * (config_.open_relief_m + config_.closed_relief_m);
    const double sure_at = 0.005;  // m from the middle: one is sure
    hand.confidence =
        hand.state == HandState::Unknown ? 0.0 : std::clamp(std::abs(hand.relief_m - mid) / sure_at, 0.0, 1.0);
  }
  if (person.cut_by_image_edge)
  {
    // Part of the person is out of view: what is highest may be a cut body (or someone else
    // beside them), not a raised hand. A gesture needs the whole person in the image.
    for (HandEstimate* hand : { &out.left, &out.right })
    {
      hand->raised = false;
      hand->state = HandState::Unknown;
      hand->confidence = 0.0;
    }
  }
  return out;
}

}  // namespace gesture_tracking
