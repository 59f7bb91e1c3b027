#pragma once
// CascadeChecker: two collision backends in series. A configuration is free when the fast
// backend says free; otherwise the exact backend decides. Precondition (not checked here): the
// fast model is conservative with respect to the exact one — every configuration the exact
// backend finds in collision, the fast one finds in collision too (for `spheres` with
// models/panda_reference_spheres.yaml against `fcl` on the reference meshes this is what
// SpheresAgreement.ReferenceMeshPandaVsFclMeshes in collision/spheres/test asserts: 0 false-free).
// Under it the cascade's verdicts equal the exact backend's; without it the cascade inherits the
// fast model's misses. Units: joint positions [rad], resolutions = largest per-joint step [rad].
// Threading: one object per thread (both inner backends use scratch state); clone() clones both.
#include <cstdint>
#include <memory>
#include <string>

#include <recede/collision.hpp>
#include <recede/plugin.hpp>

namespace recede::collision {

class CascadeChecker final : public CollisionChecker {
 public:
  /// Takes ownership of both backends (each keeps its plugin library loaded). Throws
  /// std::invalid_argument if either is null.
  CascadeChecker(PluginPtr<CollisionChecker> fast, PluginPtr<CollisionChecker> exact);
  ~CascadeChecker() override;
  std::unique_ptr<CollisionChecker> clone() const override;
  /// The exact backend's body names.
  std::string body_name(int body) const override;

  /// Counters of this object (not of its clones).
  std::uint64_t exact_queries() const noexcept { return exact_queries_; }
  std::uint64_t fast_motion_passes() const noexcept { return fast_motion_passes_; }
  std::uint64_t fast_motion_fails() const noexcept { return fast_motion_fails_; }

 private:
  /// fast.in_collision(q) && exact.in_collision(q) (the exact query only when the fast one hits).
  bool do_in_collision(const JointVector& q) override;
  /// The exact backend's distance.
  DistanceResult do_distance(const JointVector& q) override;
  /// The fast backend's motion check first (a pass is final: every sample is fast-free, hence
  /// free; its checks count here); if it fails, every sample of the edge (at most resolution_rad
  /// apart per joint, endpoints included, bisection order) is re-checked with this cascade's
  /// in_collision.
  bool do_motion_valid(const JointVector& q0, const JointVector& q1,
                       double resolution_rad) override;
  PluginPtr<CollisionChecker> fast_;
  PluginPtr<CollisionChecker> exact_;
  std::uint64_t exact_queries_ = 0;
  std::uint64_t fast_motion_passes_ = 0;
  std::uint64_t fast_motion_fails_ = 0;
};

}  // namespace recede::collision
