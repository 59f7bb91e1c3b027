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

/// kKCentre: k-centre Lloyd fits + greedy budget (total_spheres spheres are used up).
/// kCover: excess-bounded greedy set cover (total_spheres is an upper bound; see spherize()).
enum class SpherizeMethod { kKCentre, kCover };

struct SpherizeOptions {
  SpherizeMethod method = SpherizeMethod::kKCentre;
  int total_spheres = 64;           ///< budget N over all links with geometry (>= their number)
  double element_size_m = 0.01;     ///< longest element edge after subdivision [m]
  double chord_tolerance_m = 5e-4;  ///< sagitta of the tessellation of curved primitives [m]
  int iterations = 25;              ///< Lloyd (k-centre) iterations per fit
  /// true: greedy on the estimated excess volume (each link starts with one sphere, the next
  /// goes where one more removes the most excess); false: split by surface area.
  bool greedy = true;
  /// kCover: target bound E on how far a sphere sticks out beyond the surface [m] (interior
  /// centres get radius d + E, d = distance to the surface; surface centres radius E).
  double max_excess_m = 0.005;
  /// kCover: interior candidate grid spacing; the grid uses min(grid_m, smallest extent / 6) [m].
  double grid_m = 0.01;
  /// kCover: when the cover needs more than total_spheres, E is raised by this factor and every
  /// link refitted, until it fits (at most 40 steps; then ConfigError).
  double excess_growth = 1.15;
  /// Surface elements of one link at most (80 bytes each); more is an error (element_size_m
  /// too small for the link).
  int max_elements_per_link = 2'000'000;
};

/// A flat surface triangle in the link frame with its coverage margin [m].
struct SurfaceElement {
  std::array<Eigen::Vector3d, 3> v;
  double margin_m = 0.0;
};

/// The surface elements of one link's collision geometry (meshes loaded with load_mesh).
/// Throws std::length_error beyond options.max_elements_per_link elements.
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
  /// kCover: the excess bound E the link was fitted with (options.max_excess_m, or larger when
  /// the budget forced it up) [m]; 0 for kKCentre.
  double target_excess_m = 0.0;
};

struct SpherizeResult {
  SphereModel model;  ///< links in robot order; links without geometry are left out
  std::vector<LinkReport> report;
};

/// Spheres for every link with collision geometry.
/// kKCentre: the budget split by size (see SpherizeOptions::greedy); per link, the best of two
/// k-centre fits (initialised along the principal axis, and by farthest points) by estimated
/// excess volume.
/// kCover: per link, candidate centres = grid points inside the link's closed surface (majority
/// of 3 parity rays, per collision geometry) with radius d + E, plus every element's enclosing-ball
/// centre with radius max(E, its own need); greedy set cover by element area, an own ball for any
/// element left over, then pruning (drop spheres whose elements others cover; shrink to the
/// elements assigned where they lie deepest). If the total exceeds total_spheres, E is raised
/// for all links by excess_growth until it fits; the E used is in LinkReport::target_excess_m.
/// Throws ConfigError when an option is out of range (non-positive or non-finite sizes, fewer
/// than 1 sphere), the robot has no collision geometry, the budget is smaller than the number of
/// links with geometry, a link needs more than max_elements_per_link elements, a mesh cannot be
/// loaded, or (kCover) the budget cannot be met.
SpherizeResult spherize(const RobotModel& robot, const SpherizeOptions& options);

}  // namespace recede::collision
