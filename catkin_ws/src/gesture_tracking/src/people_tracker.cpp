#include "gesture_tracking/people_tracker.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace gesture_tracking
{

void TrackingConfig::validate() const
{
  if (!(gate_m > 0.0) || !std::isfinite(gate_m))
    throw std::invalid_argument("tracking.gate_m: must be > 0");
  if (!(hold_s >= 0.0) || !std::isfinite(hold_s))
    throw std::invalid_argument("tracking.hold_s: must be >= 0");
}

PeopleTracker::PeopleTracker(const TrackerConfig& config, const DepthCamera& camera)
  : config_(config), segmenter_(config.segmentation, camera), estimator_(config.skeleton)
{
  config_.tracking.validate();
}

std::vector<TrackedPerson> PeopleTracker::update(const cv::Mat& depth, double stamp_s)
{
  const std::vector<PersonCloud> clouds = segmenter_.segment(depth, stamp_s);
  const Eigen::Vector3d camera = segmenter_.camera().cell_T_optical.translation();

  // Greedy nearest-first association on the floor position.
  std::vector<SkeletonEstimate> found;
  found.reserve(clouds.size());
  for (const PersonCloud& c : clouds)
    found.push_back(estimator_.estimate(c, camera));
  std::vector<int> track_of(found.size(), -1);
  std::vector<bool> taken(tracks_.size(), false);
  for (;;)
  {
    double best = config_.tracking.gate_m;
    int best_f = -1, best_t = -1;
    for (std::size_t f = 0; f < found.size(); ++f)
      for (std::size_t t = 0; t < tracks_.size(); ++t)
        if (track_of[f] < 0 && !taken[t])
        {
          const double d = (found[f].floor_xy - tracks_[t].skeleton.floor_xy).norm();
          if (d < best)
          {
            best = d;
            best_f = static_cast<int>(f);
            best_t = static_cast<int>(t);
          }
        }
    if (best_f < 0)
      break;
    track_of[static_cast<std::size_t>(best_f)] = best_t;
    taken[static_cast<std::size_t>(best_t)] = true;
  }

  std::vector<TrackedPerson> seen;
  for (std::size_t f = 0; f < found.size(); ++f)
  {
    if (track_of[f] < 0)
    {
      TrackedPerson t;
      t.id = next_id_++;
      t.first_seen_s = stamp_s;
      tracks_.push_back(t);
      track_of[f] = static_cast<int>(tracks_.size() - 1);
    }
    TrackedPerson& t = tracks_[static_cast<std::size_t>(track_of[f])];
    t.last_seen_s = stamp_s;
    t.skeleton = found[f];
    t.points = clouds[f].points.size();
    seen.push_back(t);
  }
  // Forget the tracks unseen for longer than the hold (also any from the future: a replay).
  std::vector<TrackedPerson> kept;
  for (const TrackedPerson& t : tracks_)
    if (stamp_s - t.last_seen_s <= config_.tracking.hold_s && t.last_seen_s <= stamp_s)
      kept.push_back(t);
  tracks_.swap(kept);
  return seen;
}

}  // namespace gesture_tracking
