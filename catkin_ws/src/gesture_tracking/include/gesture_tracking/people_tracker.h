// The people of one outer camera from frame to frame: segmentation, a skeleton each, and an id
// that stays with a person while they stay in view. ROS-free; one per camera, not thread-safe.
#pragma once

#include <string>
#include <vector>

#include "gesture_tracking/person_segmentation.h"
#include "gesture_tracking/skeleton_estimator.h"

namespace gesture_tracking
{

struct TrackingConfig
{
  double gate_m = 0.6;    ///< a person found this close to a track's last floor position is that track
  double hold_s = 1.5;    ///< a track not seen this long (data time) is dropped (hidden by a passer-by: kept)
  void validate() const;  ///< throws std::invalid_argument naming the key
};

struct TrackedPerson
{
  int id = 0;                 ///< unique per tracker, from 1
  double first_seen_s = 0.0;  ///< data time
  double last_seen_s = 0.0;
  SkeletonEstimate skeleton;  ///< the newest
  std::size_t points = 0;
};

struct TrackerConfig
{
  SegmentationConfig segmentation;
  SkeletonConfig skeleton;
  TrackingConfig tracking;
};

class PeopleTracker
{
public:
  PeopleTracker(const TrackerConfig& config, const DepthCamera& camera);

  void setCameraPose(const Eigen::Isometry3d& cell_T_optical) { segmenter_.setCameraPose(cell_T_optical); }

  /// One frame (see PersonSegmenter::segment for the image): the people seen in it, with their
  /// ids. Tracks not seen in this frame are not returned (they are kept for hold_s).
  std::vector<TrackedPerson> update(const cv::Mat& depth, double stamp_s);

  const PersonSegmenter& segmenter() const { return segmenter_; }

private:
  TrackerConfig config_;
  PersonSegmenter segmenter_;
  SkeletonEstimator estimator_;
  std::vector<TrackedPerson> tracks_;
  int next_id_ = 1;
};

}  // namespace gesture_tracking
