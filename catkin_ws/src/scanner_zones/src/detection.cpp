#include "scanner_zones/detection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

namespace scanner_zones
{

void DetectionConfig::validate() const
{
  if (!(cluster_gap_m > 0.0 && cluster_gap_m < 1.0))
    throw std::invalid_argument("detection: cluster_gap_m must be in (0, 1) m");
  if (!(min_width_m >= 0.0 && min_width_m < 0.5))
    throw std::invalid_argument("detection: min_width_m must be in [0, 0.5) m");
  if (min_points < 1)
    throw std::invalid_argument("detection: min_points must be at least 1");
  if (!(leg_pair_distance_m >= 0.0 && leg_pair_distance_m < 2.0))
    throw std::invalid_argument("detection: leg_pair_distance_m must be in [0, 2) m");
}

namespace
{

struct UnionFind
{
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i)
  {
    while (parent[i] != i)
      i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b)
  {
    a = find(a);
    b = find(b);
    if (a != b)
      parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

std::vector<Cluster> clusterPoints(const std::vector<Eigen::Vector2d>& points, const DetectionConfig& config)
{
  // A grid of cluster_gap_m cells: neighbours are in the 3x3 cells around a point.
  const double cell = config.cluster_gap_m, gap2 = cell * cell;
  auto key = [](long x, long y) { return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) | static_cast<std::uint32_t>(y); };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  grid.reserve(points.size());
  std::vector<std::pair<long, long>> cells(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    cells[i] = { static_cast<long>(std::floor(points[i].x() / cell)), static_cast<long>(std::floor(points[i].y() / cell)) };
    grid[key(cells[i].first, cells[i].second)].push_back(i);
  }
  UnionFind sets(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
      {
        const auto it = grid.find(key(cells[i].first + dx, cells[i].second + dy));
        if (it == grid.end())
          continue;
        for (const std::size_t j : it->second)
          if (j > i && (points[i] - points[j]).squaredNorm() < gap2)
            sets.join(i, j);
      }
  std::unordered_map<std::size_t, std::size_t> index;  // root -> cluster
  std::vector<Cluster> all;
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    const std::size_t root = sets.find(i);
    auto [it, added] = index.emplace(root, all.size());
    if (added)
      all.emplace_back();
    all[it->second].points.push_back(points[i]);
  }
  std::vector<Cluster> kept;
  for (Cluster& c : all)
  {
    if (c.points.size() < config.min_points)
      continue;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double width2 = 0.0;
    for (std::size_t a = 0; a < c.points.size(); ++a)
    {
      sum += c.points[a];
      for (std::size_t b = a + 1; b < c.points.size(); ++b)
        width2 = std::max(width2, (c.points[a] - c.points[b]).squaredNorm());
    }
    c.centre = sum / static_cast<double>(c.points.size());
    c.width_m = std::sqrt(width2);
    if (c.width_m >= config.min_width_m)
      kept.push_back(std::move(c));
  }
  return kept;
}

std::vector<DetectedPerson> pairLegs(const std::vector<Cluster>& clusters, const DetectionConfig& config)
{
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < clusters.size(); ++a)
    for (std::size_t b = a + 1; b < clusters.size(); ++b)
    {
      const double d = (clusters[a].centre - clusters[b].centre).norm();
      if (d <= config.leg_pair_distance_m)
        pairs.emplace_back(d, a, b);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> used(clusters.size(), false);
  std::vector<DetectedPerson> persons;
  for (const auto& [d, a, b] : pairs)
  {
    if (used[a] || used[b])
      continue;
    used[a] = used[b] = true;
    DetectedPerson p;
    p.position = 0.5 * (clusters[a].centre + clusters[b].centre);
    p.clusters = { a, b };
    p.width_m = std::max(clusters[a].width_m, clusters[b].width_m);
    persons.push_back(p);
  }
  const std::size_t paired = persons.size();
  for (std::size_t c = 0; c < clusters.size(); ++c)
  {
    if (used[c])
      continue;
    DetectedPerson* nearest = nullptr;
    double best = config.leg_pair_distance_m;
    for (std::size_t k = 0; k < paired; ++k)
    {
      const double d = (persons[k].position - clusters[c].centre).norm();
      if (d <= best)
      {
        best = d;
        nearest = &persons[k];
      }
    }
    if (nearest)
    {
      nearest->clusters.push_back(c);
      nearest->width_m = std::max(nearest->width_m, clusters[c].width_m);
    }
    else
      persons.push_back(DetectedPerson{ clusters[c].centre, { c }, clusters[c].width_m });
  }
  return persons;
}

void TrackingConfig::validate() const
{
  if (!(gate_m > 0.0 && gate_m < 3.0))
    throw std::invalid_argument("tracking: gate_m must be in (0, 3) m");
  if (!(hold_s >= 0.0 && hold_s < 60.0))
    throw std::invalid_argument("tracking: hold_s must be in [0, 60) s");
  if (!(exit_margin_m >= 0.0 && exit_margin_m < 3.0))
    throw std::invalid_argument("tracking: exit_margin_m must be in [0, 3) m");
}

PersonTracker::PersonTracker(const TrackingConfig& config) : config_(config) { config_.validate(); }

namespace
{

double distanceToBorder(const Region& region, const Eigen::Vector2d& p)
{
  const Polygon& v = region.vertices();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    const Eigen::Vector2d a = v[i], b = v[(i + 1) % v.size()];
    const double t = std::clamp((p - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-12), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

}  // namespace

const std::vector<Track>& PersonTracker::update(double stamp_s, const std::vector<DetectedPerson>& persons,
                                                const std::vector<Cluster>& clusters, const Region& cabin)
{
  if (stamp_s < last_stamp_s_)
    tracks_.clear();  // a bag starting over
  last_stamp_s_ = stamp_s;
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // distance, track, person
  for (std::size_t t = 0; t < tracks_.size(); ++t)
    for (std::size_t p = 0; p < persons.size(); ++p)
    {
      const double d = (tracks_[t].person.position - persons[p].position).norm();
      if (d <= config_.gate_m)
        pairs.emplace_back(d, t, p);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> track_used(tracks_.size(), false), person_used(persons.size(), false);
  auto fill = [&](Track& track, const DetectedPerson& person) {
    track.person = person;
    track.points.clear();
    for (const std::size_t c : person.clusters)
      track.points.insert(track.points.end(), clusters[c].points.begin(), clusters[c].points.end());
    track.last_seen_s = stamp_s;
    track.unseen_s = 0.0;
  };
  for (const auto& [d, t, p] : pairs)
  {
    if (track_used[t] || person_used[p])
      continue;
    track_used[t] = person_used[p] = true;
    fill(tracks_[t], persons[p]);
  }
  std::vector<Track> kept;
  for (std::size_t t = 0; t < tracks_.size(); ++t)
  {
    Track& track = tracks_[t];
    if (!track_used[t])
    {
      track.unseen_s = stamp_s - track.last_seen_s;
      const bool may_have_left =
          !cabin.contains(track.person.position) || distanceToBorder(cabin, track.person.position) < config_.exit_margin_m;
      if (may_have_left || track.unseen_s > config_.hold_s)
        continue;
    }
    kept.push_back(std::move(track));
  }
  for (std::size_t p = 0; p < persons.size(); ++p)
    if (!person_used[p])
    {
      Track track;
      track.id = next_id_++;
      fill(track, persons[p]);
      kept.push_back(std::move(track));
    }
  tracks_ = std::move(kept);
  return tracks_;
}

}  // namespace scanner_zones
