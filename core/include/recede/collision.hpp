#pragma once
// CollisionChecker: robot-vs-scene and robot self-collision queries in joint space.
// Threading: one checker object per thread. Queries are non-const (they use scratch space owned by
// the object, so no allocation per query); call clone() to get an independent checker for another
// thread. A plugin with the "thread_safe" capability also allows concurrent calls on one object.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <recede/plugin.hpp>
#include <recede/types.hpp>

namespace recede {

struct DistanceResult {
  /// Minimum distance between any robot body and an obstacle or a non-allowed robot body [m];
  /// negative is penetration depth when the backend computes it (else a negative sentinel).
  double distance_m = 0.0;
  int body_a = -1;  ///< see CollisionChecker::body_name
  int body_b = -1;
};

class CollisionChecker : public PluginObject {
 public:
  ~CollisionChecker() override;
  /// True when the robot at q touches an obstacle or itself (allowed pairs excluded).
  virtual bool in_collision(const JointVector& q) = 0;
  /// Minimum signed distance, see DistanceResult.
  virtual DistanceResult distance(const JointVector& q) = 0;
  /// True when every configuration on the straight segment q0 -> q1, sampled so that no joint
  /// moves more than resolution_rad between samples (endpoints included), is collision-free.
  /// The default samples in bisection order (coarse to fine) with in_collision.
  virtual bool motion_valid(const JointVector& q0, const JointVector& q1, double resolution_rad);
  /// An independent checker with the same model and scene (for another thread).
  virtual std::unique_ptr<CollisionChecker> clone() const = 0;
  /// Name of a body index from DistanceResult ("panda_link3/0", "obstacle:box1").
  virtual std::string body_name(int body) const = 0;
  /// Moves the scene's obstacles to the poses X_WO (base frame, in Scene::obstacles() order)
  /// without rebuilding the model; only this object changes (existing clones keep their poses,
  /// later clones copy the current ones). Backends with the
  /// "moving_obstacles" capability implement it; the default throws PluginError.
  virtual void set_obstacle_poses(const std::vector<Pose>& X_WO);
  /// Number of in_collision evaluations so far (including those inside motion_valid).
  std::uint64_t checks() const noexcept { return checks_; }

 protected:
  void count_check() noexcept { ++checks_; }

 private:
  std::uint64_t checks_ = 0;
};

/// The bisection-order discrete motion check used by the default motion_valid.
bool motion_valid_discrete(CollisionChecker& checker, const JointVector& q0, const JointVector& q1,
                           double resolution_rad);

}  // namespace recede
