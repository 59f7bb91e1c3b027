#pragma once
// Allocation-free narrow phase for convex primitive pairs (sphere, capsule, box, cylinder):
// GJK on the shapes' cores (a point, a segment, a box or a cylinder) with the sphere/capsule
// radius as a margin, and EPA with fixed-size buffers for penetration depth.
// Frames: each shape is centred at its frame's origin; segments and cylinders lie along z (FCL's
// and URDF's convention). Lengths in metres. Thread-safe: no state outside the call.
#include <Eigen/Core>

namespace recede::collision::convex {

/// A convex primitive: `core` swept by a ball of radius `margin_m`.
struct Convex {
  enum class Core { kPoint, kSegment, kBox, kCylinder };
  Core core = Core::kPoint;
  /// box: half extents; segment: (0, 0, half length); cylinder: (radius, 0, half length) [m]
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  double margin_m = 0.0;  ///< sphere/capsule radius [m]

  static Convex sphere(double radius_m);
  static Convex capsule(double radius_m, double length_m);  ///< length of the axis segment
  static Convex box(const Eigen::Vector3d& size_m);         ///< full side lengths
  static Convex cylinder(double radius_m, double length_m);
};

/// A shape placed in the world: x_W = R x_S + p.
struct Placed {
  const Convex* shape = nullptr;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

/// True when the shapes are closer than `extra_m` (>= 0) or touch/overlap (closed sets).
bool intersect(const Placed& a, const Placed& b, double extra_m = 0.0);

/// Signed distance [m]: > 0 the separation, < 0 minus the penetration depth (the shortest
/// translation that separates them; EPA, accurate to ~1e-6 m on curved shapes).
double signed_distance(const Placed& a, const Placed& b);

}  // namespace recede::collision::convex
