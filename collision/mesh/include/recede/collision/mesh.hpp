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
/// applied (Collada's up_axis ignored, as in ROS), scaled by `scale`. Throws recede::ConfigError
/// naming the file on a missing, corrupt or empty file. PLY is read by recede's own reader; STL
/// and OBJ by assimp in-process; other formats by assimp in a child process, so a reader that
/// hangs (longer than `reader_timeout_s`) or crashes on corrupt data is an error, not a crash.
TriangleMesh load_mesh(const std::filesystem::path& file, const Eigen::Vector3d& scale,
                       double reader_timeout_s = 10.0);

}  // namespace recede::collision
