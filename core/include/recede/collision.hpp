#pragma once
// CollisionChecker: robot-vs-scene and robot self-collision queries in joint space.
// Threading: one checker object per thread. Queries are non-const (they use scratch space owned by
// the object, so no allocation per query); call clone() to get an independent checker for another
// thread. A plugin with Property::kThreadSafe also allows concurrent calls on one object.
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

/// The queries are public non-virtual functions that count, then call the private virtual do_*
/// functions a backend implements, so checks() is right whatever the backend does.
class CollisionChecker : public PluginObject {
 public:
  ~CollisionChecker() override;
  /// True when the robot at q touches an obstacle or itself (allowed pairs excluded). One check.
  bool in_collision(const JointVector& q) {
    ++checks_;
    return do_in_collision(q);
  }
  /// Minimum signed distance, see DistanceResult. Not counted as a check.
  DistanceResult distance(const JointVector& q) { return do_distance(q); }
  /// True when every configuration on the straight segment q0 -> q1, sampled so that no joint
  /// moves more than resolution_rad between samples (endpoints included), is collision-free.
  /// Counts the configurations the backend evaluates, at least one.
  bool motion_valid(const JointVector& q0, const JointVector& q1, double resolution_rad) {
    const std::uint64_t before = checks_;
    const bool valid = do_motion_valid(q0, q1, resolution_rad);
    if (checks_ == before) ++checks_;
    return valid;
  }
  /// An independent checker with the same model and scene (for another thread).
  virtual std::unique_ptr<CollisionChecker> clone() const = 0;
  /// Name of a body index from DistanceResult ("panda_link3/0", "obstacle:box1").
  virtual std::string body_name(int body) const = 0;
  /// Number of configurations evaluated so far by in_collision and motion_valid (and a backend's
  /// batched queries).
  std::uint64_t checks() const noexcept { return checks_; }

 protected:
  /// For a query that evaluates `n` configurations without going through in_collision (a batched
  /// kernel, a do_motion_valid with its own sampling, results of wrapped checkers): adds them to
  /// checks().
  void add_checks(std::uint64_t n) noexcept { checks_ += n; }

 private:
  virtual bool do_in_collision(const JointVector& q) = 0;
  virtual DistanceResult do_distance(const JointVector& q) = 0;
  /// The default samples in bisection order (coarse to fine) with in_collision.
  virtual bool do_motion_valid(const JointVector& q0, const JointVector& q1, double resolution_rad);

  std::uint64_t checks_ = 0;
};

/// Optional feature of a collision checker: obstacles that move without rebuilding the model.
class MovingObstacles {
 public:
  static constexpr Feature kFeature = Feature::kMovingObstacles;
  virtual ~MovingObstacles();
  /// Moves the scene's obstacles to the poses X_WO (base frame, in Scene::obstacles() order)
  /// without rebuilding the model; only this object changes (existing clones keep their poses,
  /// later clones copy the current ones). A wrong number of poses is a PluginError.
  virtual void set_obstacle_poses(const std::vector<Pose>& X_WO) = 0;
};

/// The bisection-order discrete motion check used by the default motion_valid.
bool motion_valid_discrete(CollisionChecker& checker, const JointVector& q0, const JointVector& q1,
                           double resolution_rad);

}  // namespace recede
