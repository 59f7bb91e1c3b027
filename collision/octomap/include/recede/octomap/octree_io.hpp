#pragma once
// OctoMap octrees for collision: loading (.bt binary, .ot full), writing, building from point
// clouds, and listing occupied leaves. Coordinates are metres in the octree's own frame (the
// obstacle frame O of the Scene obstacle that carries the file). Every loader validates the file
// structure before OctoMap parses it (OctoMap's own readers recurse without bounds on corrupt
// data), so a bad file is a ConfigError naming the file and the problem, never a crash. No OctoMap
// include here: octomap::OcTree is only forward-declared.
#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>

namespace octomap {
class OcTree;
}

namespace recede::collision {

/// Loads an OcTree from `.bt` (binary: occupied/free bits) or `.ot` (full: log-odds per node);
/// the format is taken from the file's header, not its extension. Inner-node occupancy is
/// recomputed (max of children) after loading. Throws ConfigError (file + what is wrong).
std::shared_ptr<octomap::OcTree> load_octree(const std::filesystem::path& file);

/// Writes `.bt` or `.ot` by the extension of `file` (anything else is a ConfigError): to a fresh
/// file beside it (mode 0600), then renamed over it, so a symlink at `file` is never followed.
void save_octree(const octomap::OcTree& tree, const std::filesystem::path& file);

/// A new folder under the temporary folder, `<temp>/<prefix>XXXXXX` (mkdtemp: unique, mode 0700).
std::filesystem::path make_private_dir(const std::string& prefix);

/// Reads a point cloud: `.ply` (ascii, binary_little_endian or binary_big_endian; the vertex
/// element's x, y, z properties of any numeric type) or `.xyz`/`.txt` (one "x y z" per line, '#'
/// comments; extra columns ignored). Throws ConfigError naming the file (and line for text) on a
/// malformed, non-finite or empty cloud.
std::vector<Eigen::Vector3d> read_point_cloud(const std::filesystem::path& file);

struct PointCloudOctreeOptions {
  double resolution_m = 0.02;  ///< leaf size [m], > 0
  double max_range_m = -1.0;   ///< rays longer than this are truncated (<= 0: unlimited) [m]
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();  ///< ray start, octree frame [m]
};

/// An octree with every point's cell occupied and the cells on the rays from the sensor origin
/// to each point marked free (insert_point_cloud into a new tree of options.resolution_m).
/// Inserts a cloud into `tree` (at the tree's own resolution): each point's cell occupied, the cells on
/// the ray from the sensor origin free (octomap::OcTree::insertPointCloud, discretized), then the
/// inner nodes updated. Throws std::invalid_argument on an empty cloud, a non-finite point or
/// origin, a point outside the octree's range (+-32767 cells), or ray casting work above 1e9
/// cells (points x ray length / resolution), before the tree changes.
void insert_point_cloud(octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& points,
                        const PointCloudOctreeOptions& options);

std::shared_ptr<octomap::OcTree> octree_from_point_cloud(const std::vector<Eigen::Vector3d>& points,
                                                         const PointCloudOctreeOptions& options);

struct OctreeLeaf {
  Eigen::Vector3d center;  ///< octree frame [m]
  double size_m = 0.0;     ///< cube side [m]
  double probability = 0.0;
};

/// Leaves whose occupancy probability is >= `occupancy_threshold` (pruned leaves at their own,
/// coarser size).
std::vector<OctreeLeaf> occupied_leaves(const octomap::OcTree& tree, double occupancy_threshold);

}  // namespace recede::collision
