#pragma once
// Private to the spheres backend: per moving frame, the group of links it carries, the group's
// bound, the obstacles it can reach (near lists, a BVH over long ones) and their AABB.
#include <vector>

#include "spheres_model.hpp"

namespace recede::collision::detail {

/// Fills m's group, near and BVH arrays and the group bounds and AABBs of links [0, nl).
/// anchor/reach per frame: its origin stays within reach of anchor in every configuration.
void build_near_lists(SpheresModel& m, int nl, const std::vector<Vec>& anchor,
                      const std::vector<double>& reach, const SpheresOptions& options);

}  // namespace recede::collision::detail
