#include "depth_safety/robot_depth_model.h"

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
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

RobotDepthModel::RobotDepthModel(const cell_model::CellModel& model, const std::vector<std::string>& robot_links,
                                 const std::vector<std::string>& tool_links, const std::string& mount_link,
                                 const PaddingConfig& padding, int max_width, int max_height)
  : model_(model), mount_link_(mount_link), renderer_(rendererOptions(max_width, max_height))
{
  padding.validate();
  if (!tool_links.empty() && !model_.hasLink(mount_link_))
    throw cell_model::ModelError("the description has no tool mount link '" + mount_link_ + "'");
  for (const auto& shape : model_.loadShapes(cell_model::GeometrySet::Collision, robot_links))
    parts_.push_back({ shape.link, renderer_.addMesh(padMesh(shape.mesh, padding)), shape.origin });
  for (const auto& shape : model_.loadShapes(cell_model::GeometrySet::Collision, tool_links))
    tools_.push_back({ shape.link, renderer_.addMesh(padMesh(shape.mesh, padding)), shape.origin });
  // The joints between the root and any robot link.
  const std::set<std::string> robot(robot_links.begin(), robot_links.end());
  std::set<std::string> needed;
  for (const auto& link : robot_links)
  {
    std::string child = link;
    for (bool moved = true; moved;)
    {
      moved = false;
      for (const auto& j : model_.joints())
        if (j.child_link == child)
        {
          if (j.movable())
            needed.insert(j.name);
          child = j.parent_link;
          moved = true;
          break;
        }
    }
  }
  required_joints_.assign(needed.begin(), needed.end());
}

void RobotDepthModel::render(const depth_render::PinholeCamera& camera, const Eigen::Isometry3d& cell_T_optical,
                             const cell_model::JointPositions& q, const std::string& mounted_tool, cv::Mat& depth_m)
{
  for (const auto& joint : required_joints_)
  {
    const auto it = q.find(joint);
    if (it == q.end())
      throw cell_model::ModelError("no position for robot joint '" + joint + "'");
    if (!std::isfinite(it->second))
      throw cell_model::ModelError("position of robot joint '" + joint + "' is not finite");
  }
  // Joints that move no robot link (doors) do not matter here.
  const cell_model::LinkPoses poses = model_.linkPoses(q, true);
  std::vector<depth_render::Instance> instances;
  instances.reserve(parts_.size() + tools_.size());
  for (const auto& p : parts_)
    instances.push_back({ p.mesh, poses.at(p.link) * p.origin, 1 });
  if (!mounted_tool.empty())
  {
    bool known = false;
    for (const auto& t : tools_)
      if (t.link == mounted_tool)
      {
        instances.push_back({ t.mesh, poses.at(mount_link_) * t.origin, 1 });
        known = true;
      }
    if (!known)
      throw cell_model::ModelError("unknown mounted tool '" + mounted_tool + "'");
  }
  renderer_.render(camera, cell_T_optical, instances, output_, false);
  output_.depth.copyTo(depth_m);
}

}  // namespace depth_safety
