#include "depth_safety/robot_depth_model.h"

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

namespace depth_safety
{
namespace
{

depth_render::DepthRenderer::Options rendererOptions(int max_width, int max_height)
{
  depth_render::DepthRenderer::Options o;
  o.max_width = max_width;
  o.max_height = max_height;
  o.llvmpipe_threads = 0;  // render on the renderer's own thread: one core per camera at most
  return o;
}

}  // namespace

void PaddingConfig::validate() const
{
  if (!(offset_m >= 0.0 && offset_m < 0.5))
    throw std::invalid_argument("padding 'offset_m' must be in [0, 0.5) m");
  if (!(scale >= 1.0 && scale < 2.0))
    throw std::invalid_argument("padding 'scale' must be in [1, 2)");
}

cell_model::TriangleMesh padMesh(const cell_model::TriangleMesh& mesh, const PaddingConfig& padding)
{
  padding.validate();
  cell_model::TriangleMesh out = mesh;
  if (padding.offset_m > 0.0)
  {
    // Vertices at the same place are one vertex here, whatever the file format split (STL and
    // assimp keep a vertex per face normal): otherwise the faces would move apart and leave cracks.
    std::map<std::array<long, 3>, std::size_t> welded;
    std::vector<std::size_t> weld_of(mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    {
      const auto& v = mesh.vertices[i];
      const std::array<long, 3> key{ std::lround(v.x() * 1e5f), std::lround(v.y() * 1e5f), std::lround(v.z() * 1e5f) };
      weld_of[i] = welded.emplace(key, welded.size()).first->second;
    }
    std::vector<Eigen::Vector3f> normals(welded.size(), Eigen::Vector3f::Zero());
    for (const auto& t : mesh.triangles)
    {
      // Area-weighted face normal; the sign follows the winding (outwards for closed meshes).
      const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
      for (auto i : t)
        normals[weld_of[i]] += n;
    }
    for (std::size_t i = 0; i < out.vertices.size(); ++i)
    {
      const Eigen::Vector3f& n = normals[weld_of[i]];
      if (n.norm() > 0.0f)
        out.vertices[i] += n.normalized() * static_cast<float>(padding.offset_m);
    }
  }
  if (padding.scale != 1.0 && !out.vertices.empty())
  {
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    for (const auto& v : out.vertices)
      centroid += v;
    centroid /= static_cast<float>(out.vertices.size());
    for (auto& v : out.vertices)
      v = centroid + (v - centroid) * static_cast<float>(padding.scale);
  }
  return out;
}

void nearestWithin(const cv::Mat& depth_m, int radius_px, cv::Mat& out)
{
  CV_Assert(depth_m.type() == CV_32FC1 && radius_px >= 0);
  if (radius_px == 0)
  {
    depth_m.copyTo(out);
    cv::patchNaNs(out, 0.0);
    return;
  }
  // Erosion is a minimum filter; "nothing" (0) must not win, so it becomes +inf and back.
  cv::Mat d = depth_m.clone();
  cv::patchNaNs(d, 0.0);  // REP 118's NaN "nothing" is 0 here
  d.setTo(std::numeric_limits<float>::infinity(), d <= 0.0f);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius_px + 1, 2 * radius_px + 1));
  cv::erode(d, out, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(std::numeric_limits<float>::infinity()));
  out.setTo(0.0f, out == std::numeric_limits<float>::infinity());
}

RobotDepthModel::RobotDepthModel(const cell_model::CellModel& model, const std::vector<std::string>& robot_links,
                                 const std::vector<std::string>& tool_links, const std::string& mount_link,
                                 const PaddingConfig& padding, int max_width, int max_height)
  : parts_info_(model, robot_links, tool_links, mount_link), renderer_(rendererOptions(max_width, max_height))
{
  padding.validate();
  const auto& links = parts_info_.links();
  for (std::size_t i = 0; i < links.size(); ++i)
    for (const auto& shape : model.loadShapes(cell_model::GeometrySet::Collision, { links[i] }))
    {
      const cell_model::TriangleMesh padded = padMesh(shape.mesh, padding);
      parts_.push_back({ i, shape.link, renderer_.addMesh(padded), shape.origin, padded.bounds() });
      if (parts_info_.isTool(i))
        parked_tools_.push_back({ i, shape.link, renderer_.addMesh(shape.mesh), shape.origin, shape.mesh.bounds() });
    }
  const std::set<std::string> not_background(links.begin(), links.end());
  std::vector<std::string> background_links;
  for (const auto& link : model.linkNames())
    if (!not_background.count(link))
      background_links.push_back(link);
  for (const auto& shape : model.loadShapes(cell_model::GeometrySet::Collision, background_links))
    background_.push_back({ 0, shape.link, renderer_.addMesh(shape.mesh), shape.origin, shape.mesh.bounds() });
  for (const auto& j : cell_model::jointsMoving(model, background_links))
    if (std::find(requiredJoints().begin(), requiredJoints().end(), j) == requiredJoints().end())
      background_joints_.push_back(j);
}

void RobotDepthModel::renderBackground(const depth_render::PinholeCamera& camera, const Eigen::Isometry3d& cell_T_optical,
                                       const cell_model::JointPositions& q, const std::string& mounted_tool, cv::Mat& depth_m)
{
  // The doors' joints come from the cell's PLC, often on a publisher of their own: one not known
  // is no door "closed", it is a background that cannot be drawn.
  std::string absent;
  for (const auto& j : background_joints_)
    if (q.count(j) == 0)
      absent += (absent.empty() ? "" : ", ") + j;
  if (!absent.empty())
    throw std::runtime_error("joint states: no position of " + absent + " (the static cell's joints)");
  const cell_model::LinkPoses poses = parts_info_.model().linkPoses(q, true);
  std::vector<depth_render::Instance> instances;
  instances.reserve(background_.size() + parked_tools_.size());
  for (const auto& p : background_)
    instances.push_back({ p.mesh, poses.at(p.link) * p.origin, 1 });
  for (const auto& t : parked_tools_)
    if (t.link != mounted_tool)
      instances.push_back({ t.mesh, poses.at(t.link) * t.origin, 1 });
  renderer_.render(camera, cell_T_optical, instances, output_, false);
  output_.depth.copyTo(depth_m);
}

void RobotDepthModel::render(const depth_render::PinholeCamera& camera, const Eigen::Isometry3d& cell_T_optical,
                             const cell_model::JointPositions& q, const std::string& mounted_tool, cv::Mat& depth_m,
                             cv::Mat* link_labels)
{
  parts_info_.checkJoints(q);
  const std::vector<Eigen::Isometry3d> poses = parts_info_.poses(q, mounted_tool);
  std::vector<depth_render::Instance> instances;
  instances.reserve(parts_.size());
  const Eigen::Isometry3d optical_T_cell = cell_T_optical.inverse();
  const cv::Rect whole(0, 0, camera.width, camera.height);
  cv::Rect region;  // where the robot can show
  for (const auto& p : parts_)
    if (!parts_info_.isTool(p.part) || p.link == mounted_tool)
    {
      instances.push_back({ p.mesh, poses[p.part] * p.origin, static_cast<std::uint16_t>(p.part + 1) });
      if (!whole_image_ && region != whole)
        region |= depth_render::projectedBounds(camera, optical_T_cell * instances.back().world_T_mesh, p.bounds);
    }
  const bool labels = link_labels != nullptr;
  if (whole_image_ || region == whole)
  {
    renderer_.render(camera, cell_T_optical, instances, output_, labels);
    output_.depth.copyTo(depth_m);
    if (labels)
      output_.labels.copyTo(*link_labels);
    return;
  }
  // Outside the region nothing of the robot can show: 0 ("no robot") there.
  depth_m.create(camera.height, camera.width, CV_32FC1);
  depth_m.setTo(0.0f);
  if (labels)
  {
    link_labels->create(camera.height, camera.width, CV_16UC1);
    link_labels->setTo(0);
  }
  renderer_.renderRegion(camera, cell_T_optical, instances, region, output_, labels);  // checks as render() does
  if (region.empty())
    return;
  cv::Mat depth_region = depth_m(region);
  output_.depth.copyTo(depth_region);
  if (labels)
  {
    cv::Mat labels_region = (*link_labels)(region);
    output_.labels.copyTo(labels_region);
  }
}

}  // namespace depth_safety
