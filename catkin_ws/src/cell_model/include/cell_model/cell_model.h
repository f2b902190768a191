// A robot or cell description (URDF): its links, joints, shapes and forward kinematics.
#pragma once

#include <Eigen/Geometry>
#include <kdl/chain.hpp>
#include <kdl/tree.hpp>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <urdf_model/model.h>
#include <vector>

#include "cell_model/triangle_mesh.h"

namespace cell_model
{

/// The description cannot be parsed, or a query names something it does not have, or a joint
/// position is not a finite number. what() names the file, link or joint.
class ModelError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

enum class GeometrySet
{
  Visual,     ///< <visual> elements: what rviz draws
  Collision,  ///< <collision> elements: the low-poly meshes the renderer and the physics use
};

enum class JointType
{
  Fixed,
  Revolute,
  Continuous,
  Prismatic,
  Floating,  ///< not moved by joint positions; robot_state_publisher does not publish it either
  Planar,
};

struct JointInfo
{
  std::string name;
  JointType type = JointType::Fixed;
  std::string parent_link;
  std::string child_link;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< child frame in parent frame at 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();           ///< unit axis in the joint frame
  double lower = 0.0;         ///< rad or m (revolute/prismatic only)
  double upper = 0.0;         ///< rad or m
  double max_velocity = 0.0;  ///< rad/s or m/s, as the URDF states it

  /// Revolute, continuous or prismatic: its position comes from joint states.
  bool movable() const
  {
    return type == JointType::Revolute || type == JointType::Continuous || type == JointType::Prismatic;
  }
};

/// One visual or collision element of a link, as a mesh in the element's own frame
/// (already scaled); `origin` places that frame in the link frame. `source` is the resolved mesh
/// file, or "box"/"cylinder"/"sphere" for a URDF primitive.
struct LinkShape
{
  std::string link;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  TriangleMesh mesh;
  std::string source;
};

/// Joint positions by joint name: radians for revolute/continuous, metres for prismatic.
using JointPositions = std::map<std::string, double>;
/// Pose of each link frame in the root link's frame (metres).
using LinkPoses = std::map<std::string, Eigen::Isometry3d>;

class CellModel
{
public:
  /// Parses a URDF file. Relative mesh paths are taken relative to its folder.
  static CellModel fromFile(const std::string& urdf_path);
  /// Parses URDF text; relative mesh paths are taken relative to `base_dir`.
  static CellModel fromString(const std::string& urdf_xml, const std::string& base_dir = "");

  const std::string& name() const { return name_; }
  const std::string& rootLink() const { return root_link_; }
  /// Every link, sorted by name.
  std::vector<std::string> linkNames() const;
  bool hasLink(const std::string& link) const;
  const std::vector<JointInfo>& joints() const { return joints_; }
  /// Throws ModelError when there is no such joint.
  const JointInfo& joint(const std::string& name) const;
  /// The joints whose positions move links (revolute, continuous, prismatic), in URDF order.
  std::vector<std::string> movableJointNames() const;
  /// `link` and every link below it in the tree.
  std::vector<std::string> subtreeLinks(const std::string& link) const;

  /// Loads the meshes of `links` (all links when empty) for the given set. Links without such
  /// elements contribute nothing. Throws MeshLoadError or ResourceError naming the link and file.
  std::vector<LinkShape> loadShapes(GeometrySet set, const std::vector<std::string>& links = {}) const;

  /// Forward kinematics of every link (orocos-kdl). Every movable joint must have a finite
  /// position in `positions` unless `missing_as_zero`; otherwise ModelError names the joint.
  /// Floating joints stay at their URDF origin.
  LinkPoses linkPoses(const JointPositions& positions, bool missing_as_zero = false) const;

  /// The KDL chain from link `root` to link `tip` (for solvers such as inverse kinematics).
  /// Throws ModelError when there is no such chain.
  KDL::Chain chain(const std::string& root, const std::string& tip) const;

private:
  CellModel() = default;

  std::string name_;
  std::string root_link_;
  std::string base_dir_;
  std::shared_ptr<const urdf::ModelInterface> urdf_;
  KDL::Tree tree_;
  std::vector<JointInfo> joints_;
};

/// Pose of link `child` in the frame of link `frame`, from one set of link poses.
/// Throws ModelError when either is missing.
Eigen::Isometry3d relativePose(const LinkPoses& poses, const std::string& frame, const std::string& child);

}  // namespace cell_model
