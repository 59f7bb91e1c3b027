#pragma once
// The independent trajectory validator: re-checks an executed trajectory with a collision checker
// the producer did not use (a fresh `fcl` instance in `recede run`), interpolating between samples
// so no joint moves more than `resolution_rad` between checks, and checks every limit.
#include <optional>
#include <string>

#include <recede/joint_limits.hpp>
#include <recede/trajectory.hpp>

namespace recede {

class CollisionChecker;
class Scene;

struct ValidationOptions {
  double resolution_rad = 0.005;
  double limit_tolerance_rel = 1e-9;  ///< relative tolerance on every limit
  bool compute_clearance = true;      ///< min distance along the trajectory (slower)
  int clearance_stride = 1;           ///< distance every Nth sample
  /// A scene with moving obstacles: before each check the checker's obstacles are set to their
  /// poses at that time (the checker needs set_obstacle_poses). Not owned; null = static.
  const Scene* scene = nullptr;
};

struct ValidationReport {
  bool collision_free = true;
  bool within_limits = true;
  double min_clearance_m = 0.0;  ///< +inf when nothing can be hit (no obstacles, no pairs)
  /// Where min_clearance_m was found: the sample time [s] and the two bodies
  /// ("panda_link7 and obstacle:box1", CollisionChecker::body_name; empty when nothing was hit).
  double min_clearance_t_s = 0.0;
  std::string min_clearance_between;
  double max_limit_violation = 0.0;  ///< relative (0 = within)
  std::optional<double> first_collision_t_s;
  std::optional<double> first_limit_violation_t_s;
  std::string first_violation;  ///< human-readable description of the first problem
  std::size_t configurations_checked = 0;
  bool ok() const { return collision_free && within_limits; }
};

ValidationReport validate_trajectory(const Trajectory& trajectory, const JointLimits& limits,
                                     CollisionChecker& checker, const ValidationOptions& options);

/// Relative violation of sample x (position vs range, velocity/acceleration/jerk vs their
/// bounds); 0 when within. `what` receives a description of the worst one.
double limit_violation(const TrajectorySample& x, const JointLimits& limits, std::string* what);

}  // namespace recede
