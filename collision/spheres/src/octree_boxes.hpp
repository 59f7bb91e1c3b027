#pragma once
// Occupied leaves of an OctoMap file (.bt binary or .ot full) as cubes in the octree frame.
#include <filesystem>
#include <vector>

namespace recede::collision {

struct OctreeLeaf {
  double center[3];
  double size_m;  ///< full edge length [m]
};

/// Throws ConfigError naming the file when it is missing or not an occupancy octree.
std::vector<OctreeLeaf> load_octree_leaves(const std::filesystem::path& file);

}  // namespace recede::collision
