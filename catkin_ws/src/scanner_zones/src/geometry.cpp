#include "scanner_zones/geometry.h"

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace scanner_zones
{
namespace
{

namespace bg = boost::geometry;
using BgPoint = bg::model::d2::point_xy<double>;
using BgPolygon = bg::model::polygon<BgPoint>;

BgPolygon toBoost(const Polygon& polygon)
{
  BgPolygon out;
  for (const auto& v : polygon)
    bg::append(out.outer(), BgPoint(v.x(), v.y()));
  bg::correct(out);  // orientation and closing point, as boost::geometry wants them
  return out;
}

}  // namespace

void validatePolygon(const Polygon& polygon, const std::string& what)
{
  if (polygon.size() < 3)
    throw std::invalid_argument(what + ": a polygon needs at least 3 vertices, it has " + std::to_string(polygon.size()));
  for (const auto& v : polygon)
    if (!std::isfinite(v.x()) || !std::isfinite(v.y()))
      throw std::invalid_argument(what + ": a vertex is not a finite number");
  const BgPolygon p = toBoost(polygon);
  std::string why;
  if (!bg::is_valid(p, why))
    throw std::invalid_argument(what + ": not a simple polygon (" + why + ")");
  if (!(bg::area(p) > 1e-6))
    throw std::invalid_argument(what + ": the polygon has no area");
}

struct Region::Impl
{
  BgPolygon polygon;
};

Region::Region() = default;
Region::Region(const Polygon& polygon) : vertices_(polygon)
{
  if (!empty())
    impl_ = std::make_unique<Impl>(Impl{ toBoost(polygon) });
}
Region::~Region() = default;
Region::Region(const Region& other) : vertices_(other.vertices_)
{
  if (other.impl_)
    impl_ = std::make_unique<Impl>(*other.impl_);
}
Region& Region::operator=(const Region& other)
{
  if (this != &other)
  {
    vertices_ = other.vertices_;
    impl_ = other.impl_ ? std::make_unique<Impl>(*other.impl_) : nullptr;
  }
  return *this;
}

bool Region::contains(const Eigen::Vector2d& p) const
{
  return impl_ && bg::covered_by(BgPoint(p.x(), p.y()), impl_->polygon);
}

double Region::distanceTo(const Eigen::Vector2d& p) const
{
  if (!impl_)
    return std::numeric_limits<double>::infinity();
  return bg::distance(BgPoint(p.x(), p.y()), impl_->polygon);
}

Polygon convexHull(const std::vector<Eigen::Vector2d>& points)
{
  // Andrew's monotone chain: boost::geometry's hull spends most of its time in its robust
  // predicates, and this runs for every moving shape at every scan.
  if (points.size() < 3)
    return points;
  std::vector<Eigen::Vector2d> p = points;
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  Polygon hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i)  // lower chain
  {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0.0)
      --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i > 0; --i)  // upper chain
  {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0.0)
      --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k > 1 ? k - 1 : k);  // the last point repeats the first
  return hull;
}

}  // namespace scanner_zones
