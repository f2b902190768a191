// Triangle meshes as the depth renderer and the physics world consume them.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace cell_model
{

/// An indexed triangle soup. Units: metres. Frame: whatever its producer documents (meshes from
/// CellModel::loadShapes are in their geometry frame, the URDF's visual/collision origin).
/// Triangles are counter-clockwise seen from outside when the source mesh was.
struct TriangleMesh
{
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  std::size_t triangleCount() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }

  /// Appends `other` with every vertex mapped through `transform`.
  void append(const TriangleMesh& other, const Eigen::Affine3f& transform = Eigen::Affine3f::Identity());

  /// Axis-aligned bounds of the vertices (an empty box for an empty mesh).
  Eigen::AlignedBox3f bounds() const;
};

/// URDF primitives, tessellated (`segments` around round shapes). Centred on the origin like URDF's:
/// a box of full `size`; a cylinder of `radius` and `length` along z; a sphere of `radius`.
TriangleMesh makeBox(const Eigen::Vector3f& size);
TriangleMesh makeCylinder(float radius, float length, int segments = 24);
TriangleMesh makeSphere(float radius, int segments = 16);

}  // namespace cell_model
