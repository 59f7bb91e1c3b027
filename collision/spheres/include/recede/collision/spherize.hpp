#pragma once
// Spherizer: a set of spheres per link that COVERS the link's collision geometry (every point of
// every mesh triangle, every point of every primitive's surface). The surface is cut into small
// flat triangles ("elements"), each with a margin bounding how far the true surface strays from
// it (0 for mesh triangles and boxes; the chord sagitta for cylinders and spheres). A sphere
// covers an element when all three vertices lie within radius - margin of its centre (a sphere
// is convex), and every element is assigned to one sphere, so coverage holds by construction.
// Frames: link frames, metres.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <recede/collision/sphere_model.hpp>

namespace recede {
struct Link;
class RobotModel;
}  // namespace recede

namespace recede::collision {

struct SpherizeOptions {
  int total_spheres = 64;           ///< budget N over all links with geometry (>= their number)
  double element_size_m = 0.01;     ///< longest element edge after subdivision [m]
  double chord_tolerance_m = 5e-4;  ///< sagitta of the tessellation of curved primitives [m]
  int iterations = 25;              ///< Lloyd (k-centre) iterations per fit
  /// true: greedy on the estimated excess volume (each link starts with one sphere, the next
  /// goes where one more removes the most excess); false: split by surface area.
  bool greedy = true;
};

/// A flat surface triangle in the link frame with its coverage margin [m].
struct SurfaceElement {
  std::array<Eigen::Vector3d, 3> v;
  double margin_m = 0.0;
};

/// The surface elements of one link's collision geometry (meshes loaded with load_mesh).
std::vector<SurfaceElement> surface_elements(const Link& link, const SpherizeOptions& options);

struct LinkReport {
  std::string link;
  int spheres = 0;
  int elements = 0;
  double max_radius_m = 0.0;
  /// How far the sphere union sticks out of the geometry: max over sampled points of the union's
  /// boundary of the distance to the nearest surface sample [m] (a one-sided Hausdorff estimate).
  double max_overapprox_m = 0.0;
  /// That distance integrated over the union's boundary: the excess volume the spheres add [m^3].
  double excess_volume_m3 = 0.0;
};

struct SpherizeResult {
  SphereModel model;  ///< links in robot order; links without geometry are left out
  std::vector<LinkReport> report;
};

/// Spheres for every link with collision geometry, the budget split by size (see
/// SpherizeOptions::greedy); per link, the best of two k-centre fits (initialised along the
/// principal axis, and by farthest points) by estimated excess volume. Throws
/// ConfigError when the budget is smaller than the number of links with geometry, or a mesh cannot
/// be loaded.
SpherizeResult spherize(const RobotModel& robot, const SpherizeOptions& options);

}  // namespace recede::collision
