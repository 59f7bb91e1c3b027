#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <recede/collision/mesh.hpp>
#include <recede/error.hpp>

namespace recede::collision {

namespace {
void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
             const Eigen::Vector3d& scale, TriangleMesh& out) {
  const aiMatrix4x4 X = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = X * mesh->mVertices[v];
      out.vertices.emplace_back(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      out.triangles.push_back({base + static_cast<int>(face.mIndices[0]),
                               base + static_cast<int>(face.mIndices[1]),
                               base + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c)
    collect(scene, node->mChildren[c], X, scale, out);
}
}  // namespace

TriangleMesh load_mesh(const std::filesystem::path& file, const Eigen::Vector3d& scale) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw ConfigError("mesh file does not exist", {file.string(), 0, 0});
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                           aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr)
    throw ConfigError(std::string("cannot read mesh: ") + importer.GetErrorString(),
                      {file.string(), 0, 0});
  TriangleMesh mesh;
  collect(scene, scene->mRootNode, aiMatrix4x4(), scale, mesh);
  if (mesh.triangles.empty()) throw ConfigError("mesh has no triangles", {file.string(), 0, 0});
  for (const auto& v : mesh.vertices)
    if (!v.allFinite()) throw ConfigError("mesh has non-finite vertices", {file.string(), 0, 0});
  return mesh;
}

}  // namespace recede::collision
