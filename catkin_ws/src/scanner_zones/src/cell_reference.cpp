#include "scanner_zones/cell_reference.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace scanner_zones
{

void ReferenceConfig::validate() const
{
  if (!(plane_height_m > 0.0 && plane_height_m < 3.0))
    throw std::invalid_argument("reference: plane_height_m must be in (0, 3) m");
  if (!(band_m >= 0.0 && band_m < 0.5))
    throw std::invalid_argument("reference: band_m must be in [0, 0.5) m");
  if (!(tolerance_m >= 0.0 && tolerance_m < 0.5))
    throw std::invalid_argument("reference: tolerance_m must be in [0, 0.5) m");
  if (!(resolution_m >= 0.001 && resolution_m <= 0.1))
    throw std::invalid_argument("reference: resolution_m must be in [0.001, 0.1] m");
  if (!(max_xy.x() > min_xy.x() && max_xy.y() > min_xy.y()) || (max_xy - min_xy).maxCoeff() / resolution_m > 20000)
    throw std::invalid_argument("reference: need min_xy < max_xy, at most 20000 cells a side");
}

namespace
{

// The part of a triangle inside min_z <= z <= max_z (Sutherland-Hodgman against the two planes).
std::vector<Eigen::Vector3d> clipToSlab(const std::array<Eigen::Vector3d, 3>& triangle, double min_z, double max_z)
{
  std::vector<Eigen::Vector3d> poly(triangle.begin(), triangle.end());
  auto clip = [](const std::vector<Eigen::Vector3d>& in, double z, bool keep_above) {
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < in.size(); ++i)
    {
      const Eigen::Vector3d& a = in[i];
      const Eigen::Vector3d& b = in[(i + 1) % in.size()];
      const bool a_in = keep_above ? a.z() >= z : a.z() <= z;
      const bool b_in = keep_above ? b.z() >= z : b.z() <= z;
      if (a_in)
        out.push_back(a);
      if (a_in != b_in)
        out.push_back(a + (b - a) * ((z - a.z()) / (b.z() - a.z())));
    }
    return out;
  };
  poly = clip(poly, min_z, true);
  if (!poly.empty())
    poly = clip(poly, max_z, false);
  return poly;
}

}  // namespace

CellReference::CellReference(const cell_model::CellModel& model, const cell_model::RobotParts& robot,
                             const ReferenceConfig& config)
  : config_(config), robot_(robot), model_(model)
{
  config_.validate();
  shapes_ = model_.loadShapes(cell_model::GeometrySet::Collision);
  for (const auto& shape : shapes_)
  {
    Eigen::AlignedBox3d box;
    for (const auto& v : shape.mesh.vertices)
      box.extend(v.cast<double>());
    boxes_.push_back(box);
  }
  std::map<std::string, bool> moving;  // by link
  for (const auto& link : robot_.links())
    moving[link] = true;
  for (std::size_t i = 0; i < shapes_.size(); ++i)
  {
    const std::string& link = shapes_[i].link;
    if (!moving.count(link))
      moving[link] = !cell_model::jointsMoving(model_, { link }).empty();
    (moving[link] ? moving_shapes_ : static_shapes_).push_back(i);
  }
  const int cols = static_cast<int>(std::ceil((config_.max_xy.x() - config_.min_xy.x()) / config_.resolution_m));
  const int rows = static_cast<int>(std::ceil((config_.max_xy.y() - config_.min_xy.y()) / config_.resolution_m));
  static_raster_ = cv::Mat::zeros(rows, cols, CV_8U);
  moving_raster_ = cv::Mat::zeros(rows, cols, CV_8U);
  cutStatic();
}

void CellReference::cutStatic()
{
  // Static links do not depend on joint positions: any will do.
  const cell_model::LinkPoses poses = model_.linkPoses({}, true);
  std::vector<Eigen::Isometry3d> link_poses;
  for (const auto& shape : shapes_)
    link_poses.push_back(cell_T_root_ * poses.at(shape.link));
  static_outlines_ = cut(static_shapes_, link_poses);
  static_raster_.setTo(0);
  drawPieces(static_outlines_, static_raster_);
}

void CellReference::setRootPose(const Eigen::Isometry3d& cell_T_root)
{
  if (cell_T_root.isApprox(cell_T_root_, 1e-12))
    return;
  cell_T_root_ = cell_T_root;
  cutStatic();
  ready_ = false;  // the moving parts follow at the next update()
}

CellReference::~CellReference() = default;

std::vector<Polygon> CellReference::cut(const std::vector<std::size_t>& shapes, const std::vector<Eigen::Isometry3d>& link_poses) const
{
  const double min_z = config_.plane_height_m - config_.band_m, max_z = config_.plane_height_m + config_.band_m;
  std::vector<Polygon> pieces;
  for (const std::size_t s : shapes)
  {
    const cell_model::LinkShape& shape = shapes_[s];
    const Eigen::Isometry3d pose = link_poses[s] * shape.origin;
    if (boxes_[s].isEmpty())
      continue;
    double box_lo = std::numeric_limits<double>::infinity(), box_hi = -box_lo;
    for (int corner = 0; corner < 8; ++corner)
    {
      const double z = (pose * boxes_[s].corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner))).z();
      box_lo = std::min(box_lo, z);
      box_hi = std::max(box_hi, z);
    }
    if (box_hi < min_z || box_lo > max_z)
      continue;  // nowhere near the scan plane
    std::vector<Eigen::Vector3d> vertices;
    vertices.reserve(shape.mesh.vertices.size());
    for (const auto& v : shape.mesh.vertices)
      vertices.push_back(pose * v.cast<double>());
    for (const auto& t : shape.mesh.triangles)
    {
      const std::array<Eigen::Vector3d, 3> triangle{ vertices[t[0]], vertices[t[1]], vertices[t[2]] };
      const double lo = std::min({ triangle[0].z(), triangle[1].z(), triangle[2].z() });
      const double hi = std::max({ triangle[0].z(), triangle[1].z(), triangle[2].z() });
      if (hi < min_z || lo > max_z)
        continue;
      Polygon piece;
      for (const auto& p : clipToSlab(triangle, min_z, max_z))
        piece.push_back(p.head<2>());
      if (!piece.empty())
        pieces.push_back(std::move(piece));
    }
  }
  return pieces;
}

void CellReference::drawPieces(const std::vector<Polygon>& pieces, cv::Mat& raster) const
{
  // A piece's outline drawn this thick grows it by the tolerance on every side.
  const int thickness = std::max(1, static_cast<int>(std::lround(2.0 * config_.tolerance_m / config_.resolution_m)));
  std::vector<cv::Point> px;
  for (const Polygon& piece : pieces)
  {
    px.clear();
    for (const auto& p : piece)
      px.push_back(toRaster(p));
    if (px.size() >= 3)
      cv::fillConvexPoly(raster, px, cv::Scalar(255));  // the projection of a planar convex piece is convex
    if (px.size() == 1)
      cv::circle(raster, px[0], thickness / 2, cv::Scalar(255), cv::FILLED);
    else
      cv::polylines(raster, px, true, cv::Scalar(255), thickness);
  }
}

void CellReference::update(const cell_model::JointPositions& q, const std::string& mounted_tool)
{
  if (ready_ && q == last_q_ && mounted_tool == last_tool_)
    return;
  const cell_model::LinkPoses all = model_.linkPoses(q, false);  // every joint: doors and robot
  robot_.checkJoints(q);
  const std::vector<Eigen::Isometry3d> part_poses = robot_.poses(q, mounted_tool);
  std::map<std::string, std::size_t> part_index;
  for (std::size_t i = 0; i < robot_.links().size(); ++i)
    part_index[robot_.links()[i]] = i;
  std::vector<Eigen::Isometry3d> link_poses(shapes_.size(), Eigen::Isometry3d::Identity());
  std::vector<Eigen::Vector2d> robot_points;
  for (const std::size_t s : moving_shapes_)
  {
    const std::string& link = shapes_[s].link;
    const auto part = part_index.find(link);
    link_poses[s] = cell_T_root_ * (part != part_index.end() ? part_poses[part->second] : all.at(link));
    const bool is_robot = part != part_index.end() && (!robot_.isTool(part->second) || link == mounted_tool);
    if (is_robot)  // the footprint from each shape's bounding box: a little larger, far cheaper
    {
      const Eigen::Isometry3d pose = link_poses[s] * shapes_[s].origin;
      for (int corner = 0; corner < 8; ++corner)
        robot_points.push_back((pose * boxes_[s].corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner))).head<2>());
    }
  }
  // Each moving shape's cut as one convex piece (the hull of its cut): robot links and doors are
  // convex or nearly so, and one piece per shape keeps this cheap enough for every scan.
  // The tolerance is added as a Minkowski sum with an octagon around the disk of radius
  // tolerance_m, so that one filled convex polygon per shape is all there is to draw.
  moving_outlines_.clear();
  const double grow = config_.tolerance_m / std::cos(M_PI / 8.0);
  if (moving_cache_.size() != shapes_.size())
    moving_cache_.assign(shapes_.size(), {});
  for (const std::size_t s : moving_shapes_)
  {
    MovingCut& cache = moving_cache_[s];
    if (!cache.valid || !cache.pose.isApprox(link_poses[s], 1e-12))  // a shape that did not move keeps its cut
    {
      std::vector<Eigen::Vector2d> cut_points, grown;
      for (const Polygon& piece : cut({ s }, link_poses))
        cut_points.insert(cut_points.end(), piece.begin(), piece.end());
      for (const auto& p : convexHull(cut_points))
        for (int k = 0; k < 8; ++k)
          grown.push_back(p + grow * Eigen::Vector2d(std::cos(k * M_PI / 4.0), std::sin(k * M_PI / 4.0)));
      cache.outline = grown.empty() ? Polygon() : convexHull(grown);
      cache.pose = link_poses[s];
      cache.valid = true;
    }
    if (!cache.outline.empty())
      moving_outlines_.push_back(cache.outline);
  }
  moving_raster_(moving_dirty_).setTo(0);
  std::vector<cv::Point> px;
  for (const Polygon& piece : moving_outlines_)
  {
    px.clear();
    for (const auto& p : piece)
      px.push_back(toRaster(p));
    if (px.size() >= 3)
      cv::fillConvexPoly(moving_raster_, px, cv::Scalar(255));
  }
  moving_dirty_ = cv::Rect();
  const int margin = 2;
  for (const Polygon& piece : moving_outlines_)
    for (const auto& p : piece)
    {
      const cv::Point px = toRaster(p);
      moving_dirty_ |= cv::Rect(px.x - margin, px.y - margin, 2 * margin + 1, 2 * margin + 1);
    }
  moving_dirty_ &= cv::Rect(0, 0, moving_raster_.cols, moving_raster_.rows);
  footprint_ = convexHull(robot_points);
  footprint_region_ = Region(footprint_);
  last_q_ = q;
  last_tool_ = mounted_tool;
  ready_ = true;
}

cv::Point CellReference::toRaster(const Eigen::Vector2d& p) const
{
  return { static_cast<int>(std::lround((p.x() - config_.min_xy.x()) / config_.resolution_m)),
           static_cast<int>(std::lround((p.y() - config_.min_xy.y()) / config_.resolution_m)) };
}

bool CellReference::isReference(const Eigen::Vector2d& p) const
{
  if (!(std::abs(p.x()) < 1e6 && std::abs(p.y()) < 1e6))
    return false;  // far outside (or not a number): never on the raster
  const cv::Point px = toRaster(p);
  if (px.x < 0 || px.y < 0 || px.x >= static_raster_.cols || px.y >= static_raster_.rows)
    return false;
  return static_raster_.at<std::uint8_t>(px) != 0 || (ready_ && moving_raster_.at<std::uint8_t>(px) != 0);
}

std::vector<Polygon> CellReference::outlines() const
{
  std::vector<Polygon> out = static_outlines_;
  out.insert(out.end(), moving_outlines_.begin(), moving_outlines_.end());
  return out;
}

}  // namespace scanner_zones
