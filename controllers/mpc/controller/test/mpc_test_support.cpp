#include "mpc_test_support.hpp"

#include <algorithm>
#include <cmath>

#include <recede/triple_integrator.hpp>

namespace recede::mpc::testing {

JointLimits panda_limits() {
  JointVector lo(7), up(7), v(7), a(7), j(7);
  lo << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  up << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  v << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61;
  a << 15, 7.5, 10, 12.5, 15, 20, 20;
  j << 7500, 3750, 5000, 6250, 7500, 10000, 10000;
  return JointLimits(lo, up, v, a, j);
}

MpcOptions default_options(MpcMode mode, int horizon, double q, double qd, double qdd, double r) {
  MpcOptions o;
  o.mode = mode;
  o.horizon = horizon;
  const int n = 7;
  o.q_weight = Eigen::MatrixXd::Zero(3, 3 * n);
  for (int j = 0; j < n; ++j) {
    o.q_weight(0, 3 * j) = q;
    o.q_weight(1, 3 * j + 1) = qd;
    o.q_weight(2, 3 * j + 2) = qdd;
  }
  o.r_weight = Eigen::MatrixXd::Constant(n, 1, r);
  return o;
}

JointVector random_configuration(const JointLimits& L, std::mt19937_64& rng) {
  JointVector q(L.dof());
  for (int i = 0; i < L.dof(); ++i)
    q[i] = std::uniform_real_distribution<double>(L.lower()[i], L.upper()[i])(rng);
  return q;
}

double distance_to_path(const Path& path, const JointVector& q) {
  if (path.size() == 1) return (q - path[0]).norm();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t s = 1; s < path.size(); ++s) {
    const JointVector d = path[s] - path[s - 1];
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((q - path[s - 1]).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (q - (path[s - 1] + t * d)).norm());
  }
  return best;
}

ClosedLoop run_closed_loop(Controller& c, const ControlTask& task, double max_s) {
  ClosedLoop r;
  const JointLimits& L = *task.limits;
  const int n = L.dof();
  const double dt = task.control_period_s;
  JointState x = task.start;
  Command cmd = Command::zeros(n);
  const long k_max = static_cast<long>(std::ceil(max_s / dt));
  long k = 0;
  for (; k < k_max; ++k) {
    r.status = c.step(static_cast<double>(k) * dt, x, cmd);
    if (r.status != ControlStatus::kRunning) break;
    for (int i = 0; i < n; ++i)
      r.worst_jerk_ratio = std::max({r.worst_jerk_ratio, std::abs(cmd.jerk_begin[i]) / L.jerk()[i],
                                     std::abs(cmd.jerk_end[i]) / L.jerk()[i]});
    integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, dt);
    r.worst_violation = std::max(r.worst_violation, L.worst_violation(x));
    r.max_path_deviation_rad = std::max(r.max_path_deviation_rad, distance_to_path(task.path, x.q));
  }
  r.steps = k;
  r.duration_s = static_cast<double>(k) * dt;
  r.final_state = x;
  return r;
}

}  // namespace recede::mpc::testing
