#pragma once
// Test fixture shared by the region and convex-MPC tests: a 2-D point robot among discs.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <recede/collision.hpp>

namespace recede::regions::testing {

/// 2-D point robot among discs (centre x, y, radius) [rad].
class DiscWorld final : public CollisionChecker {
 public:
  explicit DiscWorld(std::vector<Eigen::Vector3d> discs) : discs_(std::move(discs)) {}
  bool do_in_collision(const JointVector& q) override {
    for (const auto& d : discs_)
      if (std::hypot(q[0] - d.x(), q[1] - d.y()) < d.z()) return true;
    return false;
  }
  DistanceResult do_distance(const JointVector& q) override {
    double m = 1e9;
    for (const auto& d : discs_) m = std::min(m, std::hypot(q[0] - d.x(), q[1] - d.y()) - d.z());
    return {m, 0, 1};
  }
  std::unique_ptr<CollisionChecker> clone() const override {
    return std::make_unique<DiscWorld>(discs_);
  }
  std::string body_name(int body) const override { return body == 0 ? "point" : "disc"; }

 private:
  std::vector<Eigen::Vector3d> discs_;
};

}  // namespace recede::regions::testing
