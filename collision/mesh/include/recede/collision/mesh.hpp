#pragma once
// Triangle meshes for collision (vertices in metres, in the mesh's own frame, scale applied).
#include <array>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

namespace recede::collision {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Loads every mesh of a file (STL, OBJ, DAE, PLY, ... anything assimp reads), node transforms
/// applied, scaled by `scale`. Throws recede::ConfigError naming the file on a missing, corrupt
/// or empty file.
TriangleMesh load_mesh(const std::filesystem::path& file, const Eigen::Vector3d& scale);

}  // namespace recede::collision
