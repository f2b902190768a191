#include "cell_sim/cell_world.h"

#include <BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

namespace cell_sim
{
namespace
{

btTransform toBullet(const Eigen::Isometry3d& t)
{
  const Eigen::Matrix3d& r = t.linear();
  return btTransform(btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                     btVector3(t.translation().x(), t.translation().y(), t.translation().z()));
}

Eigen::Vector3d toEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// Connected components of a mesh (triangles sharing a vertex index), each as its vertex list.
std::vector<std::vector<btVector3>> components(const cell_model::TriangleMesh& mesh)
{
  std::vector<std::uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t v) {
    while (parent[v] != v)
      v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles)
  {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::map<std::uint32_t, std::vector<btVector3>> groups;
  std::set<std::uint32_t> used;
  for (const auto& t : mesh.triangles)
    for (auto v : t)
      if (used.insert(v).second)
        groups[find(v)].emplace_back(mesh.vertices[v].x(), mesh.vertices[v].y(), mesh.vertices[v].z());
  std::vector<std::vector<btVector3>> out;
  for (auto& g : groups)
    out.push_back(std::move(g.second));
  return out;
}

// Ray callback that skips the objects of one link (a scanner's own housing).
struct RayIgnoringLink : public btCollisionWorld::ClosestRayResultCallback
{
  RayIgnoringLink(const btVector3& from, const btVector3& to, int ignore) : ClosestRayResultCallback(from, to), ignore_(ignore) {}
  bool needsCollision(btBroadphaseProxy* proxy) const override
  {
    const auto* object = static_cast<const btCollisionObject*>(proxy->m_clientObject);
    if (ignore_ >= 0 && object->getUserIndex() == ignore_)
      return false;
    return ClosestRayResultCallback::needsCollision(proxy);
  }
  int ignore_;
};

}  // namespace

struct CellWorld::Impl
{
  struct ConvexPiece
  {
    std::unique_ptr<btConvexShape> shape;
    btTransform local;  ///< in the owner's frame (link shape origin, or person part)
  };
  struct LinkBody  // one visual/collision element of a link
  {
    std::string link;
    int link_index = 0;
    Eigen::Isometry3d origin;
    std::unique_ptr<btTriangleMesh> triangles;
    std::unique_ptr<btBvhTriangleMeshShape> ray_shape;
    std::unique_ptr<btCollisionObject> object;
    std::vector<ConvexPiece> pieces;
    btTransform world;
  };
  struct PartBody
  {
    std::string name;
    std::vector<ConvexPiece> pieces;
    std::unique_ptr<btCompoundShape> compound;
    std::unique_ptr<btCollisionObject> object;
    bool present = false;
    btTransform world;
  };
  struct PersonBody
  {
    std::string name;
    std::vector<PartBody> parts;
  };

  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{ &config };
  btDbvtBroadphase broadphase;
  btCollisionWorld world{ &dispatcher, &broadphase, &config };
  std::vector<std::string> link_names;  // index = user index of the link's objects
  std::vector<LinkBody> bodies;
  std::set<std::string> robot_links;
  std::string mounted_tool;
  std::vector<PersonBody> people;
  mutable std::map<std::size_t, std::pair<std::size_t, std::size_t>> last_closest_pair;  ///< per person
  mutable bool aabbs_dirty = true;

  void refresh() const
  {
    if (aabbs_dirty)
    {
      const_cast<btCollisionWorld&>(world).updateAabbs();
      aabbs_dirty = false;
    }
  }

  ~Impl()
  {
    for (auto& b : bodies)
      world.removeCollisionObject(b.object.get());
    for (auto& p : people)
      for (auto& part : p.parts)
        if (part.present)
          world.removeCollisionObject(part.object.get());
  }
};

CellWorld::CellWorld(const cell_model::CellModel& model, const std::vector<std::string>& robot_links)
  : impl_(std::make_unique<Impl>())
{
  impl_->robot_links.insert(robot_links.begin(), robot_links.end());
  impl_->link_names = model.linkNames();
  for (const auto& shape : model.loadShapes(cell_model::GeometrySet::Collision))
  {
    Impl::LinkBody body;
    body.link = shape.link;
    body.link_index = static_cast<int>(std::find(impl_->link_names.begin(), impl_->link_names.end(), shape.link) -
                                       impl_->link_names.begin());
    body.origin = shape.origin;
    body.triangles = std::make_unique<btTriangleMesh>();
    for (const auto& t : shape.mesh.triangles)
    {
      const auto& a = shape.mesh.vertices[t[0]];
      const auto& b = shape.mesh.vertices[t[1]];
      const auto& c = shape.mesh.vertices[t[2]];
      body.triangles->addTriangle(btVector3(a.x(), a.y(), a.z()), btVector3(b.x(), b.y(), b.z()),
                                  btVector3(c.x(), c.y(), c.z()), false);
    }
    body.ray_shape = std::make_unique<btBvhTriangleMeshShape>(body.triangles.get(), true);
    body.object = std::make_unique<btCollisionObject>();
    body.object->setCollisionShape(body.ray_shape.get());
    body.object->setUserIndex(body.link_index);
    body.world = toBullet(shape.origin);
    body.object->setWorldTransform(body.world);
    // Convex pieces for distances, for every link: any tool link can become robot when mounted.
    for (auto& points : components(shape.mesh))
    {
      auto hull = std::make_unique<btConvexHullShape>(&points[0].x(), static_cast<int>(points.size()), sizeof(btVector3));
      hull->setMargin(0.0);  // the default 4 cm margin would inflate every piece
      hull->optimizeConvexHull();
      body.pieces.push_back({ std::move(hull), btTransform::getIdentity() });
    }
    impl_->world.addCollisionObject(body.object.get());
    impl_->bodies.push_back(std::move(body));
  }
}

CellWorld::~CellWorld() = default;

void CellWorld::setLinkPoses(const cell_model::LinkPoses& poses)
{
  for (auto& body : impl_->bodies)
  {
    auto it = poses.find(body.link);
    if (it == poses.end())
      continue;
    body.world = toBullet(it->second * body.origin);
    body.object->setWorldTransform(body.world);
  }
  impl_->aabbs_dirty = true;
}

void CellWorld::setMountedTool(const std::string& tool_link) { impl_->mounted_tool = tool_link; }

std::size_t CellWorld::addPerson(const std::string& name, const std::vector<human_model::PartShape>& shapes)
{
  Impl::PersonBody person;
  person.name = name;
  for (const auto& shape : shapes)
  {
    Impl::PartBody part;
    part.name = shape.name;
    part.compound = std::make_unique<btCompoundShape>();
    for (const auto& prim : shape.primitives)
    {
      std::unique_ptr<btConvexShape> s;
      switch (prim.type)
      {
        case human_model::ConvexPrimitive::Type::Capsule:
          s = std::make_unique<btCapsuleShapeZ>(prim.size.x(), 2.0 * prim.size.y());
          break;
        case human_model::ConvexPrimitive::Type::Box:
          s = std::make_unique<btBoxShape>(btVector3(prim.size.x(), prim.size.y(), prim.size.z()));
          s->setMargin(0.0);
          break;
        case human_model::ConvexPrimitive::Type::Sphere:
          s = std::make_unique<btSphereShape>(prim.size.x());
          break;
      }
      const btTransform local = toBullet(prim.local_pose);
      part.compound->addChildShape(local, s.get());
      part.pieces.push_back({ std::move(s), local });
    }
    part.object = std::make_unique<btCollisionObject>();
    part.object->setCollisionShape(part.compound.get());
    part.object->setUserIndex(-1 - static_cast<int>(impl_->people.size()));
    person.parts.push_back(std::move(part));
  }
  impl_->people.push_back(std::move(person));
  return impl_->people.size() - 1;
}

void CellWorld::setPersonParts(std::size_t person, const std::vector<human_model::PlacedPart>& parts)
{
  auto& p = impl_->people.at(person);
  std::vector<bool> wanted(p.parts.size(), false);
  for (const auto& placed : parts)
  {
    auto& part = p.parts.at(placed.shape);
    wanted[placed.shape] = true;
    part.world = toBullet(placed.world_T_part);
    part.object->setWorldTransform(part.world);
    if (!part.present)
    {
      impl_->world.addCollisionObject(part.object.get());
      part.present = true;
    }
  }
  for (std::size_t i = 0; i < p.parts.size(); ++i)
    if (!wanted[i] && p.parts[i].present)
    {
      impl_->world.removeCollisionObject(p.parts[i].object.get());
      p.parts[i].present = false;
    }
  impl_->aabbs_dirty = true;
}

std::size_t CellWorld::personCount() const { return impl_->people.size(); }

double CellWorld::castRay(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const
{
  impl_->refresh();
  const btVector3 a(from.x(), from.y(), from.z()), b(to.x(), to.y(), to.z());
  btCollisionWorld::ClosestRayResultCallback hit(a, b);
  impl_->world.rayTest(a, b, hit);
  return hit.hasHit() ? hit.m_closestHitFraction * (to - from).norm() : -1.0;
}

std::vector<float> CellWorld::castScan(const Eigen::Isometry3d& sensor_in_cell, double angle_min, double increment,
                                       std::size_t beams, double max_range, const std::string& ignore_link) const
{
  impl_->refresh();
  int ignore = -1;
  const auto it = std::find(impl_->link_names.begin(), impl_->link_names.end(), ignore_link);
  if (!ignore_link.empty() && it != impl_->link_names.end())
    ignore = static_cast<int>(it - impl_->link_names.begin());
  std::vector<float> ranges(beams, std::numeric_limits<float>::infinity());
  const Eigen::Vector3d origin = sensor_in_cell.translation();
  const btVector3 from(origin.x(), origin.y(), origin.z());
  for (std::size_t i = 0; i < beams; ++i)
  {
    const double angle = angle_min + increment * static_cast<double>(i);
    const Eigen::Vector3d end = sensor_in_cell * Eigen::Vector3d(max_range * std::cos(angle), max_range * std::sin(angle), 0.0);
    const btVector3 to(end.x(), end.y(), end.z());
    RayIgnoringLink hit(from, to, ignore);
    impl_->world.rayTest(from, to, hit);
    if (hit.hasHit())
      ranges[i] = static_cast<float>(hit.m_closestHitFraction * max_range);
  }
  return ranges;
}

PersonRobotDistance CellWorld::personRobotDistance(std::size_t person) const
{
  const auto& p = impl_->people.at(person);
  PersonRobotDistance best;
  best.distance_m = std::numeric_limits<double>::infinity();

  struct Candidate
  {
    const btConvexShape* shape;
    btTransform pose;
    btVector3 min, max;
    const std::string* name;
  };
  auto bounds = [](const btConvexShape* shape, const btTransform& pose, const std::string* name) {
    Candidate c{ shape, pose, {}, {}, name };
    shape->getAabb(pose, c.min, c.max);
    return c;
  };
  std::vector<Candidate> robot, body;
  for (const auto& b : impl_->bodies)
    if (impl_->robot_links.count(b.link) || b.link == impl_->mounted_tool)
      for (const auto& piece : b.pieces)
        robot.push_back(bounds(piece.shape.get(), b.world * piece.local, &b.link));
  for (const auto& part : p.parts)
    if (part.present)
      for (const auto& prim : part.pieces)
        body.push_back(bounds(prim.shape.get(), part.world * prim.local, &part.name));

  // The gap between two bounding boxes bounds their distance from below: GJK runs only on the
  // pairs whose boxes are closer than the best distance found so far. The closest pair changes
  // slowly, so the last one is tried first: the bound is tight from the start.
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver penetration;
  auto& last = impl_->last_closest_pair[person];
  auto evaluate = [&](std::size_t ia, std::size_t ib) {
    const Candidate& a = robot[ia];
    const Candidate& b = body[ib];
    double gap2 = 0.0;
    for (int k = 0; k < 3; ++k)
    {
      const double g = std::max({ 0.0, static_cast<double>(b.min[k] - a.max[k]), static_cast<double>(a.min[k] - b.max[k]) });
      gap2 += g * g;
    }
    if (gap2 >= best.distance_m * best.distance_m)
      return;
    btGjkPairDetector gjk(a.shape, b.shape, &simplex, &penetration);
    btGjkPairDetector::ClosestPointInput input;
    input.m_transformA = a.pose;
    input.m_transformB = b.pose;
    btPointCollector out;
    gjk.getClosestPoints(input, out, nullptr);
    if (!out.m_hasResult)
      return;
    const double d = std::max(0.0, static_cast<double>(out.m_distance));
    if (d < best.distance_m)
    {
      best.distance_m = d;
      best.person_point = toEigen(out.m_pointInWorld);
      best.robot_point = toEigen(out.m_pointInWorld + out.m_normalOnBInWorld * out.m_distance);
      best.robot_link = *a.name;
      best.person_part = *b.name;
      last = { ia, ib };
    }
  };
  const auto seed = last;
  if (seed.first < robot.size() && seed.second < body.size())
    evaluate(seed.first, seed.second);
  for (std::size_t ia = 0; ia < robot.size(); ++ia)
    for (std::size_t ib = 0; ib < body.size(); ++ib)
      if (ia != seed.first || ib != seed.second)
        evaluate(ia, ib);
  return best;
}

}  // namespace cell_sim
