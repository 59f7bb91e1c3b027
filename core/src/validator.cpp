#include <algorithm>
#include <cmath>
#include <sstream>

#include <recede/collision.hpp>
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

ValidationReport validate_trajectory(const Trajectory& trajectory, const JointLimits& limits,
                                     CollisionChecker& checker, const ValidationOptions& options) {
  if (!(options.resolution_rad > 0))
    throw std::invalid_argument("validation resolution must be > 0");
  ValidationReport r;
  r.min_clearance_m = std::numeric_limits<double>::infinity();
  const bool moving = options.scene != nullptr && options.scene->dynamic();
  auto between = [&](const DistanceResult& d) {
    return checker.body_name(d.body_a) + " and " + checker.body_name(d.body_b);
  };
  auto move_to = [&](double t) {
    if (moving) checker.set_obstacle_poses(options.scene->poses_at(t));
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
    const int sub =
        k + 1 < trajectory.size()
            ? std::max(
                  1, static_cast<int>(std::ceil((trajectory[k + 1].q - s.q).cwiseAbs().maxCoeff() /
                                                options.resolution_rad)))
            : 1;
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
