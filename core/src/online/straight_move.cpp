#include "straight_move.hpp"

#include <algorithm>
#include <cmath>

#include <recede/triple_integrator.hpp>

#include "brake.hpp"

namespace recede::online {

double straight_move_time(const JointVector& d, const JointLimits& limits) {
  double T = 0;
  for (Eigen::Index j = 0; j < d.size(); ++j) {
    const double l = std::abs(d[j]);
    T = std::max({T, 1.875 * l / (0.9 * limits.velocity()[j]),
                  std::sqrt(5.7736 * l / (0.9 * limits.acceleration()[j])),
                  std::cbrt(60.0 * l / (0.9 * limits.jerk()[j]))});
  }
  return T;
}

Move straight_move(const JointVector& from, const JointVector& to, const JointLimits& limits,
                   double dt, long hold_steps) {
  Move mv;
  const JointVector d = to - from;
  const auto steps =
      std::max(1L, static_cast<long>(std::ceil(straight_move_time(d, limits) / dt - 1e-9)));
  const double T = static_cast<double>(steps) * dt;
  JointState x = JointState::at_rest(from);
  const Eigen::Index n = from.size();
  mv.q.push_back(x.q);
  for (long i = 0; i < hold_steps; ++i) {
    mv.jerk.push_back(JointVector::Zero(n));
    mv.q.push_back(x.q);
  }
  JointVector jerk(n);
  for (long i = 0; i < steps; ++i) {
    const double u = static_cast<double>(i + 1) / static_cast<double>(steps);
    const double acc = (60 * u - 180 * u * u + 120 * u * u * u) / (T * T);
    for (Eigen::Index j = 0; j < n; ++j)
      jerk[j] = std::clamp((d[j] * acc - x.qdd[j]) / dt, -limits.jerk()[j], limits.jerk()[j]);
    integrate_linear_jerk(x, jerk, jerk, dt);
    mv.jerk.push_back(jerk);
    mv.q.push_back(x.q);
  }
  Command c;
  for (int i = 0; i < 5000 && !at_rest(x); ++i) {
    brake_command(x, limits, dt, c);
    integrate_linear_jerk(x, c.jerk_begin, c.jerk_end, dt);
    mv.jerk.push_back(c.jerk_begin);
    mv.q.push_back(x.q);
  }
  return mv;
}

}  // namespace recede::online
