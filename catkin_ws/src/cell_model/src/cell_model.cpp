#include "cell_model/cell_model.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <kdl_parser/kdl_parser.hpp>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

#include "cell_model/conversions.h"
#include "cell_model/mesh_loader.h"
#include "cell_model/resource_path.h"

namespace cell_model
{
namespace
{

Eigen::Isometry3d toEigen(const urdf::Pose& p)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  return t;
}

JointType toJointType(int urdf_type)
{
  switch (urdf_type)
  {
    case urdf::Joint::REVOLUTE:
      return JointType::Revolute;
    case urdf::Joint::CONTINUOUS:
      return JointType::Continuous;
    case urdf::Joint::PRISMATIC:
      return JointType::Prismatic;
    case urdf::Joint::FLOATING:
      return JointType::Floating;
    case urdf::Joint::PLANAR:
      return JointType::Planar;
    default:
      return JointType::Fixed;
  }
}

LinkShape shapeOf(const std::string& link, const urdf::Pose& origin, const urdf::GeometrySharedPtr& geometry,
                  const std::string& base_dir, const char* set_name)
{
  LinkShape shape;
  shape.link = link;
  shape.origin = toEigen(origin);
  if (!geometry)
    throw ModelError("link '" + link + "' has a " + set_name + " element without geometry");
  switch (geometry->type)
  {
    case urdf::Geometry::MESH:
    {
      const auto& mesh = static_cast<const urdf::Mesh&>(*geometry);
      try
      {
        shape.source = resolveResourceUri(mesh.filename, base_dir);
        shape.mesh = loadMeshFile(shape.source, Eigen::Vector3f(static_cast<float>(mesh.scale.x),
                                                                static_cast<float>(mesh.scale.y),
                                                                static_cast<float>(mesh.scale.z)));
      }
      catch (const ResourceError& e)
      {
        throw ResourceError("link '" + link + "' " + set_name + ": " + e.what());
      }
      catch (const MeshLoadError& e)
      {
        throw MeshLoadError("link '" + link + "' " + set_name + ": " + e.what());
      }
      break;
    }
    case urdf::Geometry::BOX:
    {
      const auto& box = static_cast<const urdf::Box&>(*geometry);
      shape.source = "box";
      shape.mesh = makeBox(Eigen::Vector3f(static_cast<float>(box.dim.x), static_cast<float>(box.dim.y),
                                           static_cast<float>(box.dim.z)));
      break;
    }
    case urdf::Geometry::CYLINDER:
    {
      const auto& cyl = static_cast<const urdf::Cylinder&>(*geometry);
      shape.source = "cylinder";
      shape.mesh = makeCylinder(static_cast<float>(cyl.radius), static_cast<float>(cyl.length));
      break;
    }
    case urdf::Geometry::SPHERE:
    {
      shape.source = "sphere";
      shape.mesh = makeSphere(static_cast<float>(static_cast<const urdf::Sphere&>(*geometry).radius));
      break;
    }
  }
  return shape;
}

}  // namespace

CellModel CellModel::fromFile(const std::string& urdf_path)
{
  std::ifstream in(urdf_path);
  if (!in)
    throw ModelError("cannot read URDF file '" + urdf_path + "'");
  std::stringstream text;
  text << in.rdbuf();
  try
  {
    return fromString(text.str(), std::filesystem::absolute(urdf_path).parent_path().string());
  }
  catch (const ModelError& e)
  {
    throw ModelError("URDF file '" + urdf_path + "': " + e.what());
  }
}

CellModel CellModel::fromString(const std::string& urdf_xml, const std::string& base_dir)
{
  CellModel model;
  model.base_dir_ = base_dir;
  urdf::ModelInterfaceSharedPtr parsed = urdf::parseURDF(urdf_xml);
  if (!parsed)
    throw ModelError("the URDF does not parse (urdfdom rejected it; its console output says where)");
  model.name_ = parsed->getName();
  model.root_link_ = parsed->getRoot()->name;

  // Joints in a deterministic order: depth-first from the root, children by name.
  std::function<void(const urdf::LinkConstSharedPtr&)> visit = [&](const urdf::LinkConstSharedPtr& link) {
    std::vector<urdf::JointSharedPtr> children = link->child_joints;
    std::sort(children.begin(), children.end(),
              [](const urdf::JointSharedPtr& a, const urdf::JointSharedPtr& b) { return a->name < b->name; });
    for (const auto& j : children)
    {
      JointInfo info;
      info.name = j->name;
      info.type = toJointType(j->type);
      info.parent_link = j->parent_link_name;
      info.child_link = j->child_link_name;
      info.origin = toEigen(j->parent_to_joint_origin_transform);
      info.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
      if (j->limits)
      {
        info.lower = j->limits->lower;
        info.upper = j->limits->upper;
        info.max_velocity = j->limits->velocity;
      }
      model.joints_.push_back(info);
      visit(parsed->getLink(j->child_link_name));
    }
  };
  visit(parsed->getRoot());

  // KDL has no floating joint; kdl_parser would turn each into a fixed one with a warning.
  // Do it quietly on the parsed copy (JointInfo above keeps the true type).
  for (auto& entry : parsed->joints_)
    if (entry.second->type == urdf::Joint::FLOATING)
      entry.second->type = urdf::Joint::FIXED;
  if (!kdl_parser::treeFromUrdfModel(*parsed, model.tree_))
    throw ModelError("the URDF's kinematic tree cannot be built (kdl_parser)");
  model.urdf_ = parsed;
  return model;
}

std::vector<std::string> CellModel::linkNames() const
{
  std::vector<std::string> names;
  for (const auto& entry : urdf_->links_)
    names.push_back(entry.first);
  std::sort(names.begin(), names.end());
  return names;
}

bool CellModel::hasLink(const std::string& link) const { return urdf_->links_.count(link) > 0; }

const JointInfo& CellModel::joint(const std::string& name) const
{
  for (const auto& j : joints_)
    if (j.name == name)
      return j;
  throw ModelError("the description '" + name_ + "' has no joint '" + name + "'");
}

std::vector<std::string> CellModel::movableJointNames() const
{
  std::vector<std::string> names;
  for (const auto& j : joints_)
    if (j.movable())
      names.push_back(j.name);
  return names;
}

std::vector<std::string> CellModel::subtreeLinks(const std::string& link) const
{
  if (!hasLink(link))
    throw ModelError("the description '" + name_ + "' has no link '" + link + "'");
  std::vector<std::string> out{ link };
  for (std::size_t i = 0; i < out.size(); ++i)
    for (const auto& j : joints_)
      if (j.parent_link == out[i])
        out.push_back(j.child_link);
  return out;
}

std::vector<LinkShape> CellModel::loadShapes(GeometrySet set, const std::vector<std::string>& links) const
{
  std::vector<std::string> wanted = links.empty() ? linkNames() : links;
  std::vector<LinkShape> shapes;
  for (const auto& name : wanted)
  {
    const urdf::LinkConstSharedPtr link = urdf_->getLink(name);
    if (!link)
      throw ModelError("the description '" + name_ + "' has no link '" + name + "'");
    if (set == GeometrySet::Visual)
    {
      for (const auto& v : link->visual_array)
        shapes.push_back(shapeOf(name, v->origin, v->geometry, base_dir_, "visual"));
    }
    else
    {
      for (const auto& c : link->collision_array)
        shapes.push_back(shapeOf(name, c->origin, c->geometry, base_dir_, "collision"));
    }
  }
  return shapes;
}

LinkPoses CellModel::linkPoses(const JointPositions& positions, bool missing_as_zero) const
{
  LinkPoses poses;
  poses[root_link_] = Eigen::Isometry3d::Identity();
  std::function<void(KDL::SegmentMap::const_iterator, const KDL::Frame&)> descend =
      [&](KDL::SegmentMap::const_iterator element, const KDL::Frame& parent_pose) {
        for (const auto& child : GetTreeElementChildren(element->second))
        {
          const KDL::Segment& segment = GetTreeElementSegment(child->second);
          double q = 0.0;
          if (segment.getJoint().getType() != KDL::Joint::None)
          {
            const std::string& joint = segment.getJoint().getName();
            auto it = positions.find(joint);
            if (it != positions.end())
              q = it->second;
            else if (!missing_as_zero)
              throw ModelError("no position for joint '" + joint + "'");
            if (!std::isfinite(q))
              throw ModelError("position of joint '" + joint + "' is not finite");
          }
          const KDL::Frame pose = parent_pose * segment.pose(q);
          poses[child->first] = fromKdl(pose);
          descend(child, pose);
        }
      };
  descend(tree_.getRootSegment(), KDL::Frame::Identity());
  return poses;
}

KDL::Chain CellModel::chain(const std::string& root, const std::string& tip) const
{
  KDL::Chain out;
  if (!tree_.getChain(root, tip, out))
    throw ModelError("the description '" + name_ + "' has no chain from '" + root + "' to '" + tip + "'");
  return out;
}

Eigen::Isometry3d relativePose(const LinkPoses& poses, const std::string& frame, const std::string& child)
{
  auto f = poses.find(frame);
  auto c = poses.find(child);
  if (f == poses.end())
    throw ModelError("no pose for link '" + frame + "'");
  if (c == poses.end())
    throw ModelError("no pose for link '" + child + "'");
  return f->second.inverse() * c->second;
}

}  // namespace cell_model
