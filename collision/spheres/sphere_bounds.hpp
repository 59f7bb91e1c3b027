#pragma once
// Private to the spheres backend: bounding balls around sets of spheres and a link's spheres
// split into clusters (the kernel's link, cluster and group bounds).
#include <vector>

#include <recede/collision/sphere_model.hpp>

#include "spheres_model.hpp"

namespace recede::collision::detail {

// A centre for a small ball around spheres (c, r): the centroid, improved by Badoiu-Clarkson
// steps towards the farthest sphere surface. Any centre is valid (the caller takes the radius as
// the max of |x - c_k| + r_k); this one is a few per cent tighter than the centroid.
Vec ball_centre(const std::vector<Vec>& c, const std::vector<double>& r);
// A link's spheres split into runs of at most max_size for the kernel's middle level (a cluster
// bound gates its spheres): recursive halving at the median centre along the widest axis of the
// centres' box, so a run's spheres sit close together. Indices into spheres, in run order.
std::vector<std::vector<int>> cluster_runs(const std::vector<Sphere>& spheres, int max_size);

}  // namespace recede::collision::detail
