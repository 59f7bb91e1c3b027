#pragma once
// The triple integrator (per joint: q, qd, qdd; input jerk), integrated exactly for a jerk that
// varies linearly from j0 to j1 over dt_s (first-order hold).
#include <recede/types.hpp>

namespace recede {

inline void integrate_linear_jerk(JointState& x, const JointVector& j0, const JointVector& j1,
                                  double dt_s) {
  const double dt = dt_s, dt2 = dt * dt, dt3 = dt2 * dt;
  for (Eigen::Index i = 0; i < x.q.size(); ++i) {
    const double a = x.qdd[i], v = x.qd[i], dj = j1[i] - j0[i];
    x.q[i] += v * dt + a * dt2 / 2.0 + j0[i] * dt3 / 6.0 + dj * dt3 / 24.0;
    x.qd[i] = v + a * dt + j0[i] * dt2 / 2.0 + dj * dt2 / 6.0;
    x.qdd[i] = a + j0[i] * dt + dj * dt / 2.0;
  }
}

}  // namespace recede
