// Mesh files (STL, OBJ, DAE and whatever else assimp reads) as TriangleMesh.
#pragma once

#include <stdexcept>
#include <string>

#include "cell_model/triangle_mesh.h"

namespace cell_model
{

/// A mesh file is missing, unreadable, or holds no triangles. what() names the file.
class MeshLoadError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Loads every triangle of every node of `path`, each node's transform applied, then scaled by
/// `scale` (the URDF <mesh scale>). Polygons are triangulated, points and lines dropped.
/// COLLADA files: <unit> is applied and <up_axis> ignored, as rviz does. Throws MeshLoadError
/// naming `path`.
TriangleMesh loadMeshFile(const std::string& path, const Eigen::Vector3f& scale = Eigen::Vector3f::Ones());

}  // namespace cell_model
