#pragma once
// Private to the spheres backend: scene obstacles as the model's primitives (boxes, cylinders,
// spheres, capsules; meshes as surface boxes, octrees as leaf boxes).
#include <recede/scene.hpp>

#include "spheres_model.hpp"

namespace recede::collision::detail {

/// Appends every obstacle of the scene, in scene order, to m's primitive arrays and names.
void add_scene_obstacles(SpheresModel& m, const Scene& scene, const SpheresOptions& options);

}  // namespace recede::collision::detail
