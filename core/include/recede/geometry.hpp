#pragma once
// Collision shapes, as values. Dimensions in metres; a shape's frame is at its centre, cylinders
// and capsules along local z.
#include <string>

#include <recede/types.hpp>

namespace recede {

enum class ShapeType { kBox, kCylinder, kSphere, kCapsule, kMesh, kOctree };
const char* to_string(ShapeType type) noexcept;

struct Shape {
  ShapeType type = ShapeType::kSphere;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: full side lengths [m]
  double radius = 0.0;                             ///< sphere, cylinder, capsule [m]
  double length = 0.0;  ///< cylinder/capsule: full length of the axis part [m]
  std::string file;     ///< mesh or octree file (absolute after loading)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< mesh scale
  /// Throws std::invalid_argument when a dimension is non-finite or not positive.
  void check() const;
};

}  // namespace recede
