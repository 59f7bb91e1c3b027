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

/// validation.resolution_rad (and `validate-trajectory --resolution-rad`) lies in this range.
inline constexpr double kMinResolutionRad = 1e-5;
inline constexpr double kMaxResolutionRad = 0.1;
/// validate_trajectory refuses (Error, exit 2) a trajectory that needs more collision checks.
inline constexpr double kMaxValidationConfigurations = 1e8;

struct ValidationOptions {
  double resolution_rad = 0.005;
  double limit_tolerance_rel = 1e-9;  ///< relative tolerance on every limit
  bool compute_clearance = true;      ///< min distance along the trajectory (slower)
  int clearance_stride = 1;           ///< distance every Nth sample
  /// A scene with moving obstacles: before each check the checker's obstacles are set to their
  /// poses at that time (the checker needs the MovingObstacles feature). Not owned; null = static.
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

/// Throws std::invalid_argument when options.resolution_rad is outside
/// [kMinResolutionRad, kMaxResolutionRad], Error (exit 2) when the trajectory needs more than
/// kMaxValidationConfigurations checks.
ValidationReport validate_trajectory(const Trajectory& trajectory, const JointLimits& limits,
                                     CollisionChecker& checker, const ValidationOptions& options);

/// The configurations validate_trajectory checks at `resolution_rad` (every sample, and the
/// interpolated ones between samples), as a double so that no trajectory overflows it.
double validation_configurations(const Trajectory& trajectory, double resolution_rad);

/// Do the columns of a trajectory agree with each other? Between samples k and k+1 (dt = t[k+1]
/// - t[k] > 0), per joint with jerk limit J, an honest trajectory (third derivative at most J in
/// magnitude between samples) satisfies, with the CSV time resolution dt_tol = 1e-6 s and
/// eps(x) = 1e-9 (1 + |x|):
///   position:     |dq   - dt (qd[k] + qd[k+1]) / 2|   <= J dt^3 / 6 + dt_tol |mean qd|   + eps(q)
///   velocity:     |dqd  - dt (qdd[k] + qdd[k+1]) / 2| <= J dt^2 / 4 + dt_tol |mean qdd| + eps(qd)
///   acceleration: |dqdd - dt jerk[k]|                 <= J dt       + dt_tol |jerk[k]|  + eps(qdd)
/// (trapezoid-rule error bounds, the position one doubled; the jerk column is the jerk at the
/// start of the period, which may change linearly to its end). Times must start at 0 (within
/// dt_tol) and increase strictly.
struct ConsistencyReport {
  bool consistent = true;
  std::optional<double> first_t_s;  ///< the sample where the first disagreement starts
  std::string first;                ///< what disagrees, by how much, against which tolerance
};
ConsistencyReport check_consistency(const Trajectory& trajectory, const JointLimits& limits);

/// Relative violation of sample x (position vs range, velocity/acceleration/jerk vs their
/// bounds); 0 when within. `what` receives a description of the worst one.
double limit_violation(const TrajectorySample& x, const JointLimits& limits, std::string* what);

}  // namespace recede
