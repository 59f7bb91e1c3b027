#include <cmath>
#include <stdexcept>

#include <recede/geometry.hpp>

namespace recede {

const char* to_string(ShapeType type) noexcept {
  switch (type) {
    case ShapeType::kBox:
      return "box";
    case ShapeType::kCylinder:
      return "cylinder";
    case ShapeType::kSphere:
      return "sphere";
    case ShapeType::kCapsule:
      return "capsule";
    case ShapeType::kMesh:
      return "mesh";
    case ShapeType::kOctree:
      return "octree";
  }
  return "?";
}

void Shape::check() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  switch (type) {
    case ShapeType::kBox:
      if (!positive(size.x()) || !positive(size.y()) || !positive(size.z()))
        throw std::invalid_argument("box size must be three positive finite lengths [m]");
      break;
    case ShapeType::kSphere:
      if (!positive(radius))
        throw std::invalid_argument("sphere radius must be positive and finite [m]");
      break;
    case ShapeType::kCylinder:
    case ShapeType::kCapsule:
      if (!positive(radius) || !positive(length))
        throw std::invalid_argument(std::string(to_string(type)) +
                                    " radius and length must be positive and finite [m]");
      break;
    case ShapeType::kMesh:
    case ShapeType::kOctree:
      if (file.empty()) throw std::invalid_argument(std::string(to_string(type)) + " needs a file");
      if (!positive(scale.x()) || !positive(scale.y()) || !positive(scale.z()))
        throw std::invalid_argument("scale must be positive and finite");
      break;
  }
}

Pose Pose::from_position_quaternion(const Eigen::Vector3d& p, double qx, double qy, double qz,
                                    double qw) {
  const double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
  if (!(n > 1e-12) || !std::isfinite(n))
    throw std::invalid_argument("quaternion must be non-zero and finite");
  qx /= n, qy /= n, qz /= n, qw /= n;
  Pose X;
  X.p = p;
  X.R << 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw),  //
      2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw),     //
      2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy);
  return X;
}

Pose Pose::from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  const double cr = std::cos(rpy.x()), sr = std::sin(rpy.x());
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  Pose X;
  X.p = xyz;
  X.R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,     //
      -sp, cp * sr, cp * cr;
  return X;
}

}  // namespace recede
