// Plane geometry on the scan plane, in the cell frame (metres): polygons for zones and
// footprints, on boost::geometry.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace scanner_zones
{

/// A simple polygon, its vertices in order (either orientation), implicitly closed. Metres, in
/// the cell frame's x-y plane.
using Polygon = std::vector<Eigen::Vector2d>;

/// Throws std::invalid_argument naming `what` unless `polygon` has at least 3 vertices, finite
/// coordinates, a positive area and no self-intersection.
void validatePolygon(const Polygon& polygon, const std::string& what);

/// A polygon prepared for many queries.
class Region
{
public:
  Region();
  explicit Region(const Polygon& polygon);
  ~Region();
  Region(const Region& other);
  Region& operator=(const Region& other);

  const Polygon& vertices() const { return vertices_; }
  bool empty() const { return vertices_.size() < 3; }
  /// Whether `p` is inside or on the border (false for an empty region).
  bool contains(const Eigen::Vector2d& p) const;
  /// Distance from `p` (0 inside or on the border), metres; +inf for an empty region.
  double distanceTo(const Eigen::Vector2d& p) const;

private:
  struct Impl;
  Polygon vertices_;
  std::unique_ptr<Impl> impl_;
};

/// The convex hull of `points` (counter-clockwise; fewer than 3 points: the points themselves).
Polygon convexHull(const std::vector<Eigen::Vector2d>& points);

}  // namespace scanner_zones
