#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <recede/collision.hpp>
#include <recede/error.hpp>
#include <recede/features.hpp>
#include <recede/scene.hpp>
#include <recede/validator.hpp>

namespace recede {

double limit_violation(const TrajectorySample& x, const JointLimits& limits, std::string* what) {
  double worst = 0.0;
  auto consider = [&](double v, const char* kind, Eigen::Index j, double value, double limit) {
    if (v > worst) {
      worst = v;
      if (what != nullptr) {
        std::ostringstream os;
        os << kind << " of joint " << (j + 1) << " = " << value << " beyond limit " << limit;
        *what = os.str();
      }
    }
  };
  for (Eigen::Index j = 0; j < limits.dof(); ++j) {
    const double range = limits.upper()[j] - limits.lower()[j];
    consider((x.q[j] - limits.upper()[j]) / range, "position", j, x.q[j], limits.upper()[j]);
    consider((limits.lower()[j] - x.q[j]) / range, "position", j, x.q[j], limits.lower()[j]);
    consider((std::abs(x.qd[j]) - limits.velocity()[j]) / limits.velocity()[j], "velocity", j,
             x.qd[j], limits.velocity()[j]);
    consider((std::abs(x.qdd[j]) - limits.acceleration()[j]) / limits.acceleration()[j],
             "acceleration", j, x.qdd[j], limits.acceleration()[j]);
    if (x.jerk.size() == limits.dof())
      consider((std::abs(x.jerk[j]) - limits.jerk()[j]) / limits.jerk()[j], "jerk", j, x.jerk[j],
               limits.jerk()[j]);
  }
  return worst;
}

namespace {

/// Interpolation steps from sample k to k+1 (1 for the last sample).
int substeps(const Trajectory& trajectory, std::size_t k, double resolution_rad) {
  if (k + 1 >= trajectory.size()) return 1;
  const double span = (trajectory[k + 1].q - trajectory[k].q).cwiseAbs().maxCoeff();
  return std::max(1, static_cast<int>(std::ceil(span / resolution_rad)));
}

std::string text(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

/// "" when sample b follows a consistently (the tolerances of check_consistency), else what
/// disagrees first.
std::string disagreement(const TrajectorySample& a, const TrajectorySample& b,
                         const JointLimits& limits) {
  constexpr double kTimeTol = 1e-6;
  const double dt = b.t_s - a.t_s;
  auto eps = [](double x) { return 1e-9 * (1.0 + std::abs(x)); };
  for (Eigen::Index j = 0; j < limits.dof(); ++j) {
    const double J = limits.jerk()[j];
    const double vbar = 0.5 * (a.qd[j] + b.qd[j]), abar = 0.5 * (a.qdd[j] + b.qdd[j]);
    const double ep = std::abs(b.q[j] - a.q[j] - dt * vbar);
    const double tp = J * dt * dt * dt / 6 + kTimeTol * std::abs(vbar) + eps(a.q[j]);
    const double ev = std::abs(b.qd[j] - a.qd[j] - dt * abar);
    const double tv = J * dt * dt / 4 + kTimeTol * std::abs(abar) + eps(a.qd[j]);
    const double ea = std::abs(b.qdd[j] - a.qdd[j] - dt * a.jerk[j]);
    const double ta = J * dt + kTimeTol * std::abs(a.jerk[j]) + eps(a.qdd[j]);
    const std::string joint = " of joint " + std::to_string(j + 1) + " ";
    if (!(ep <= tp))
      return "positions and velocities disagree: the position" + joint + "moves " +
             text(b.q[j] - a.q[j]) + " rad in " + text(dt) + " s, the velocities imply " +
             text(dt * vbar) + " rad (difference " + text(ep) + ", tolerance " + text(tp) + ")";
    if (!(ev <= tv))
      return "velocities and accelerations disagree: the velocity" + joint + "changes " +
             text(b.qd[j] - a.qd[j]) + " rad/s in " + text(dt) + " s, the accelerations imply " +
             text(dt * abar) + " rad/s (difference " + text(ev) + ", tolerance " + text(tv) + ")";
    if (!(ea <= ta))
      return "accelerations and jerk disagree: the acceleration" + joint + "changes " +
             text(b.qdd[j] - a.qdd[j]) + " rad/s^2 in " + text(dt) + " s, the jerk implies " +
             text(dt * a.jerk[j]) + " rad/s^2 (difference " + text(ea) + ", tolerance " + text(ta) +
             ")";
  }
  return {};
}

}  // namespace

double validation_configurations(const Trajectory& trajectory, double resolution_rad) {
  double n = 0.0;
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    const double span =
        k + 1 < trajectory.size()
            ? (trajectory[k + 1].q - trajectory[k].q).cwiseAbs().maxCoeff() / resolution_rad
            : 1.0;
    n += std::max(1.0, std::ceil(span));
  }
  return n;
}

ConsistencyReport check_consistency(const Trajectory& trajectory, const JointLimits& limits) {
  ConsistencyReport r;
  auto fail = [&](double t, std::string what) {
    r.consistent = false;
    r.first_t_s = t;
    r.first = "t=" + text(t) + " s: " + std::move(what);
    return r;
  };
  if (trajectory.empty()) return r;
  if (!(std::abs(trajectory.front().t_s) <= 1e-6))
    return fail(trajectory.front().t_s, "the first sample is not at t = 0");
  for (std::size_t k = 0; k + 1 < trajectory.size(); ++k) {
    const TrajectorySample& a = trajectory[k];
    const TrajectorySample& b = trajectory[k + 1];
    if (!(b.t_s > a.t_s)) return fail(b.t_s, "time does not increase strictly");
    std::string what = disagreement(a, b, limits);
    if (!what.empty()) return fail(a.t_s, std::move(what));
  }
  return r;
}

ValidationReport validate_trajectory(const Trajectory& trajectory, const JointLimits& limits,
                                     CollisionChecker& checker, const ValidationOptions& options) {
  if (!(options.resolution_rad >= kMinResolutionRad && options.resolution_rad <= kMaxResolutionRad))
    throw std::invalid_argument("validation resolution must be in [1e-05, 0.1] rad");
  const double configurations = validation_configurations(trajectory, options.resolution_rad);
  if (configurations > kMaxValidationConfigurations)
    throw Error("the trajectory needs " + text(configurations) + " collision checks at " +
                text(options.resolution_rad) + " rad resolution, above the ceiling of " +
                text(kMaxValidationConfigurations));
  ValidationReport r;
  r.min_clearance_m = std::numeric_limits<double>::infinity();
  const bool moving = options.scene != nullptr && options.scene->dynamic();
  auto between = [&](const DistanceResult& d) {
    return checker.body_name(d.body_a) + " and " + checker.body_name(d.body_b);
  };
  MovingObstacles* const mover =
      moving ? &require_feature<MovingObstacles>(checker, "the validation collision checker")
             : nullptr;
  auto move_to = [&](double t) {
    if (mover != nullptr) mover->set_obstacle_poses(options.scene->poses_at(t));
  };
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    const TrajectorySample& s = trajectory[k];
    std::string what;
    const double v = limit_violation(s, limits, &what);
    r.max_limit_violation = std::max(r.max_limit_violation, v);
    if (v > options.limit_tolerance_rel && r.within_limits) {
      r.within_limits = false;
      r.first_limit_violation_t_s = s.t_s;
      if (r.first_violation.empty())
        r.first_violation = "t=" + std::to_string(s.t_s) + " s: " + what;
    }
    // Collision: this sample, and interpolated configurations up to the next one.
    const int sub = substeps(trajectory, k, options.resolution_rad);
    for (int i = 0; i < sub; ++i) {
      const double a = static_cast<double>(i) / sub;
      const JointVector q = i == 0 ? s.q : JointVector(s.q + a * (trajectory[k + 1].q - s.q));
      move_to(s.t_s + a * (k + 1 < trajectory.size() ? trajectory[k + 1].t_s - s.t_s : 0.0));
      ++r.configurations_checked;
      if (checker.in_collision(q)) {
        if (r.collision_free) {  // the first collision: it is also where the clearance is 0
          r.collision_free = false;
          const double t =
              s.t_s + a * (k + 1 < trajectory.size() ? trajectory[k + 1].t_s - s.t_s : 0.0);
          r.first_collision_t_s = t;
          const DistanceResult d = checker.distance(q);
          r.first_violation = "collision at t=" + std::to_string(t) + " s (" + between(d) +
                              ", distance " + std::to_string(d.distance_m) + " m)";
          if (r.min_clearance_m > 0.0) {
            r.min_clearance_m = 0.0;
            r.min_clearance_t_s = t;
            r.min_clearance_between = between(d);
          }
        }
      }
    }
    if (options.compute_clearance &&
        (k % static_cast<std::size_t>(std::max(1, options.clearance_stride)) == 0 ||
         k + 1 == trajectory.size())) {
      move_to(s.t_s);
      const DistanceResult d = checker.distance(s.q);
      if (d.distance_m < r.min_clearance_m) {
        r.min_clearance_m = d.distance_m;
        r.min_clearance_t_s = s.t_s;
        r.min_clearance_between = between(d);
      }
    }
  }
  return r;
}

}  // namespace recede
