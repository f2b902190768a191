// A person's skeleton and hand states from their points (PersonSegmenter), for a person facing the
// camera, standing or sitting, without a calibration pose. ROS-free.
//
// The body is measured where it shows and filled in from anthropometric ratios (Winter; Drillis
// & Contini, human_model::Anthropometry) where it does not: the head top and, seated, the thighs
// give the stature and the trunk's joints; an arm held away from the body is followed point by
// point (the elbow one upper arm from the shoulder, the hand at the far end, the wrist one forearm
// from the elbow). A hand's state is told by its relief: a fist is thicker than the forearm and
// stands out in front of it, an open palm is a flat plate behind the forearm's front. (Its length
// tells too, in principle: 0.108 statures open, 0.059 closed; but it is measured from a wrist
// placed by the ratios, and the fingers' edges are lost at a distance: the relief separates the
// two states at every distance, the length does not.)
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstddef>

#include "gesture_tracking/person_segmentation.h"
#include "human_model/person.h"

namespace gesture_tracking
{

enum class HandState
{
  Open,
  Closed,
  Unknown,
};

struct SkeletonConfig
{
  /// The hand's relief against the forearm (HandEstimate::relief_m, m): at most open_relief_m is
  /// an open hand, at least closed_relief_m a fist, unknown in between. Measured on the
  /// simulator at 1.5-3.5 m: open -24.5 to -1.2 mm, closed +3.5 to +22.5 mm.
  double open_relief_m = -0.003;
  double closed_relief_m = 0.002;
  /// Fewer hand points: the state is unknown (the hand is too far or hidden).
  int min_hand_points = 12;
  /// An arm counts as held away from the body with at least this area of its points (m^2).
  double min_arm_area_m2 = 0.004;
  /// A hand is raised this far above its shoulder (statures; the paper's poses have it ~0.26).
  double raised_height_ratio = 0.12;
  void validate() const;  ///< throws std::invalid_argument naming the key
};

struct HandEstimate
{
  HandState state = HandState::Unknown;
  double confidence = 0.0;  ///< of the state, 0..1
  bool raised = false;      ///< above the shoulder, forearm up
  bool tracked = false;     ///< the arm was followed in the points (false: the ratios' hanging arm)
  double length_m = 0.0;    ///< measured beyond the wrist
  int points = 0;           ///< hand points
  /// How far the hand's face stands in front of the forearm's (m, towards the camera): a fist
  /// is thicker than the forearm and stands out (~ +0.013 m for a 1.75 m person), an open palm is
  /// a flat plate behind the forearm's front (~ -0.015 m).
  double relief_m = 0.0;
};

using JointArray = std::array<Eigen::Vector3d, static_cast<std::size_t>(human_model::Joint::Count)>;

struct SkeletonEstimate
{
  Eigen::Vector2d floor_xy{ 0, 0 };  ///< under the pelvis (m, cell frame)
  double heading_rad = 0.0;          ///< faced direction (towards the camera), yaw from +x
  double stature_m = 0.0;
  bool sitting = false;
  /// Cell frame (m), indexed by human_model::Joint; only the joints with estimated[j] are set:
  /// head, neck, shoulders, elbows, wrists, hands, spine_mid, pelvis, hips.
  JointArray joints{};
  std::array<bool, static_cast<std::size_t>(human_model::Joint::Count)> estimated{};
  std::array<double, static_cast<std::size_t>(human_model::Joint::Count)> confidence{};
  HandEstimate left, right;
};

/// The joints a SkeletonEstimate has (the others are not estimated).
bool isEstimatedJoint(human_model::Joint joint);

class SkeletonEstimator
{
public:
  explicit SkeletonEstimator(const SkeletonConfig& config);
  /// camera_position: the optical centre in `cell` (m): the person is taken to face it. A person
  /// cut by the image's edge gets unknown hands, never raised ones.
  SkeletonEstimate estimate(const PersonCloud& person, const Eigen::Vector3d& camera_position) const;

private:
  SkeletonConfig config_;
};

}  // namespace gesture_tracking
