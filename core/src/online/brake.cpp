#include "brake.hpp"

#include <algorithm>
#include <cmath>

#include <recede/triple_integrator.hpp>

namespace recede::online {

void brake_command(const JointState& x, const JointLimits& limits, double dt, Command& out) {
  const Eigen::Index n = x.q.size();
  out.jerk_begin.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double J = limits.jerk()[j], A = limits.acceleration()[j];
    const double v = x.qd[j], a = x.qdd[j];
    double jerk = 0.0;
    // Exact two-step finish: (v, a) -> (0, 0) with j1, j2 = -(a + j1 dt) / dt.
    const double j1 = -(v + 1.5 * a * dt) / (dt * dt);
    const double j2 = -(a + j1 * dt) / dt;
    if (std::abs(j1) <= J && std::abs(j2) <= J && std::abs(a + j1 * dt) <= A) {
      jerk = j1;
    } else {
      // Deadbeat on the velocity reached if acceleration were ramped to zero at full jerk.
      const double lo = std::max(-J, (-A - a) / dt), hi = std::min(J, (A - a) / dt);
      auto f = [&](double jj) {
        const double a1 = a + jj * dt, v1 = v + a * dt + 0.5 * jj * dt * dt;
        return v1 + a1 * std::abs(a1) / (2 * J);
      };
      if (lo > hi) {
        jerk = a > 0 ? lo : hi;  // beyond the acceleration limit: back towards it
      } else if (f(lo) >= 0) {
        jerk = lo;
      } else if (f(hi) <= 0) {
        jerk = hi;
      } else {
        double l = lo, h = hi;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (l + h);
          (f(mid) < 0 ? l : h) = mid;
        }
        jerk = 0.5 * (l + h);
      }
    }
    out.jerk_begin[j] = jerk;
  }
  out.jerk_end = out.jerk_begin;
  out.qdd_ref = x.qdd + out.jerk_begin * dt;
  out.qd_ref = x.qd + x.qdd * dt + 0.5 * out.jerk_begin * dt * dt;
  out.q_ref = x.q + x.qd * dt + 0.5 * x.qdd * dt * dt + out.jerk_begin * (dt * dt * dt / 6.0);
}

bool at_rest(const JointState& x) {
  return x.qd.cwiseAbs().maxCoeff() < 1e-6 && x.qdd.cwiseAbs().maxCoeff() < 1e-4;
}

void constant_jerk(const JointState& x, const JointVector& jerk, double dt, Command& out) {
  out.jerk_begin = jerk;
  out.jerk_end = jerk;
  out.qdd_ref = x.qdd + jerk * dt;
  out.qd_ref = x.qd + x.qdd * dt + 0.5 * jerk * dt * dt;
  out.q_ref = x.q + x.qd * dt + 0.5 * x.qdd * dt * dt + jerk * (dt * dt * dt / 6.0);
}

double add_brake(JointState x, double t_s, const JointLimits& limits, double dt, TimedMotion& out) {
  Command c;
  for (int i = 0; i < 5000 && !at_rest(x); ++i) {
    brake_command(x, limits, dt, c);
    integrate_linear_jerk(x, c.jerk_begin, c.jerk_end, dt);
    t_s += dt;
    out.add(t_s, x.q);
  }
  return t_s;
}

void brake_states(JointState x, const JointLimits& limits, double dt, std::size_t min_size,
                  std::vector<JointState>& out) {
  Command c;
  for (int i = 0; i < 100000 && (!at_rest(x) || out.size() < min_size); ++i) {
    brake_command(x, limits, dt, c);
    integrate_linear_jerk(x, c.jerk_begin, c.jerk_end, dt);
    out.push_back(x);
  }
}

}  // namespace recede::online
