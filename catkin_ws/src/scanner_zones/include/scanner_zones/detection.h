// Intruders on the scan plane: clusters of the scan points that are not reference, those at least
// the detection capability wide, and legs paired into persons.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "scanner_zones/geometry.h"

namespace scanner_zones
{

struct DetectionConfig
{
  double cluster_gap_m = 0.10;        ///< points closer than this belong to one cluster (m)
  double min_width_m = 0.07;          ///< the detection capability: narrower clusters are noise (m)
  std::size_t min_points = 3;         ///< ... as are clusters of fewer points
  double leg_pair_distance_m = 0.6;   ///< two clusters this close (centre to centre) are one person's legs (m)
  void validate() const;              ///< throws std::invalid_argument naming the field
};

struct Cluster
{
  std::vector<Eigen::Vector2d> points;  ///< cell frame, m
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double width_m = 0.0;  ///< the largest distance between two of its points
};

struct DetectedPerson
{
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< between the legs (cell frame, m)
  std::vector<std::size_t> clusters;                   ///< indices into the clusters it came from
  double width_m = 0.0;                                ///< widest cluster
};

struct TrackingConfig
{
  double gate_m = 0.5;          ///< a person found this close to where a track was is that track (m)
  double hold_s = 1.0;          ///< a track not seen is kept this long (hidden behind something) ...
  double exit_margin_m = 0.4;   ///< ... unless it was last seen this close to the cabin's border (leaving)
  void validate() const;        ///< throws std::invalid_argument naming the field
};

/// A person followed over the scans. A person cannot vanish in the middle of the cabin: one that
/// is not seen (hidden behind the table's leg from one scanner and behind the robot from the
/// other) is held where it was last seen, for hold_s.
struct Track
{
  int id = 0;
  DetectedPerson person;                ///< as last seen (clusters: indices of that evaluation)
  std::vector<Eigen::Vector2d> points;  ///< its clusters' points as last seen (cell frame, m)
  double last_seen_s = 0.0;             ///< data time
  double unseen_s = 0.0;                ///< 0: seen in the newest scans
};

class PersonTracker
{
public:
  explicit PersonTracker(const TrackingConfig& config);
  /// The persons found at `stamp_s` (with the clusters they index); returns every track to report:
  /// the seen ones, and those held. Stamps going backwards start afresh.
  const std::vector<Track>& update(double stamp_s, const std::vector<DetectedPerson>& persons, const std::vector<Cluster>& clusters,
                                   const Region& cabin);
  const std::vector<Track>& tracks() const { return tracks_; }
  void clear() { tracks_.clear(); }

private:
  TrackingConfig config_;
  std::vector<Track> tracks_;
  double last_stamp_s_ = -1.0;
  int next_id_ = 1;
};

/// Single-linkage clusters of `points` with gaps below cluster_gap_m, keeping those at least
/// min_width_m wide with at least min_points points. Order: by the first point's index.
std::vector<Cluster> clusterPoints(const std::vector<Eigen::Vector2d>& points, const DetectionConfig& config);

/// Pairs clusters into persons, nearest pairs first (each cluster in one person); a cluster left
/// over joins the person whose centre is within leg_pair_distance_m (a leg seen by the two
/// scanners from opposite sides can come out as two clusters), or else is a person itself (the
/// other leg hidden, or an object: either way an intruder).
std::vector<DetectedPerson> pairLegs(const std::vector<Cluster>& clusters, const DetectionConfig& config);

}  // namespace scanner_zones
