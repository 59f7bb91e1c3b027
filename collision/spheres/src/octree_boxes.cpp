// The only octomap include of the spheres backend.
#include "octree_boxes.hpp"

#include <memory>

#include <octomap/OcTree.h>

#include <recede/error.hpp>

namespace recede::collision {

std::vector<OctreeLeaf> load_octree_leaves(const std::filesystem::path& file) {
  const SourceMark mark{file.string(), 0, 0};
  if (!std::filesystem::exists(file))
    throw ConfigError("octree file not found: " + file.string(), mark);
  std::unique_ptr<octomap::OcTree> tree;
  if (file.extension() == ".bt") {
    tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(file.string()))
      throw ConfigError("cannot read OctoMap binary file " + file.string(), mark);
  } else {
    std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(file.string()));
    auto* oc = dynamic_cast<octomap::OcTree*>(t.get());
    if (oc == nullptr)
      throw ConfigError("not an occupancy OcTree (.ot/.bt expected): " + file.string(), mark);
    t.release();
    tree.reset(oc);
  }
  std::vector<OctreeLeaf> out;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it)
    if (tree->isNodeOccupied(*it)) {
      const octomap::point3d c = it.getCoordinate();
      out.push_back({{c.x(), c.y(), c.z()}, it.getSize()});
    }
  return out;
}

}  // namespace recede::collision
