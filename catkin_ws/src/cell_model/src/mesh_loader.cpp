#include "cell_model/mesh_loader.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <filesystem>

namespace cell_model
{
namespace
{

void appendNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, TriangleMesh& out)
{
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned int m = 0; m < node.mNumMeshes; ++m)
  {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const auto base = static_cast<std::uint32_t>(out.vertices.size());
    for (unsigned int v = 0; v < mesh.mNumVertices; ++v)
    {
      const aiVector3D p = transform * mesh.mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned int f = 0; f < mesh.mNumFaces; ++f)
    {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices == 3)
        out.triangles.push_back({ base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2] });
    }
  }
  for (unsigned int c = 0; c < node.mNumChildren; ++c)
    appendNode(scene, *node.mChildren[c], transform, out);
}

}  // namespace

TriangleMesh loadMeshFile(const std::string& path, const Eigen::Vector3f& scale)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw MeshLoadError("mesh file '" + path + "' does not exist");
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // rviz draws COLLADA meshes in the file's own axes (it drops assimp's Y-up conversion) and
  // applies <unit>; do the same so that what rviz shows is what the pipeline renders.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr)
    throw MeshLoadError("mesh file '" + path + "' cannot be read: " + importer.GetErrorString());
  TriangleMesh mesh;
  appendNode(*scene, *scene->mRootNode, aiMatrix4x4(), mesh);
  if (mesh.empty())
    throw MeshLoadError("mesh file '" + path + "' holds no triangles");
  for (auto& v : mesh.vertices)
    v = v.cwiseProduct(scale);
  return mesh;
}

}  // namespace cell_model
