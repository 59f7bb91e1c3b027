#include "scurve.hpp"

#include <algorithm>
#include <cmath>

#include <recede/error.hpp>
#include <recede/triple_integrator.hpp>

namespace recede::control {

SCurveTimes scurve_times(double v, double a, double j) {
  SCurveTimes t;
  // Full profile: tj = a/j (or less if v is reached first), ta for the rest of the speed-up.
  if (v * j < a * a) {
    t.tj = std::sqrt(v / j);
    t.ta = 0;
  } else {
    t.tj = a / j;
    t.ta = v / a - t.tj;
  }
  const double vpeak = j * t.tj * (t.tj + t.ta);
  const double d_acc = vpeak * (2 * t.tj + t.ta);  // distance to speed up and slow down
  if (d_acc <= 1.0) {
    t.tv = (1.0 - d_acc) / vpeak;
    return t;
  }
  // The cruise speed is not reached: first try keeping the acceleration limit.
  t.tv = 0;
  t.tj = a / j;
  // 1 = vp (tj + vp/a)  with vp = a (tj + ta)  ->  vp^2/a + tj vp - 1 = 0
  const double vp = 0.5 * a * (-t.tj + std::sqrt(t.tj * t.tj + 4.0 / a));
  t.ta = vp / a - t.tj;
  if (t.ta < 0) {  // not even the acceleration limit: pure jerk phases, 1 = 2 j tj^3
    t.ta = 0;
    t.tj = std::cbrt(1.0 / (2.0 * j));
  }
  return t;
}

void SCurveController::start(const ControlTask& task) {
  if (task.limits == nullptr) throw TaskError("scurve: the task has no limits");
  if (task.path.empty()) throw TaskError("scurve: empty path");
  if (!(task.control_period_s > 0)) throw TaskError("scurve: control period must be > 0");
  const JointLimits& L = *task.limits;
  const int n = L.dof();
  if (task.start.q.size() != n)
    throw TaskError("scurve: the start state has the wrong number of joints");
  if (task.start.qd.cwiseAbs().maxCoeff() > 1e-9 || task.start.qdd.cwiseAbs().maxCoeff() > 1e-9)
    throw TaskError("scurve: starts only from rest (use an MPC controller for moving starts)");
  if ((task.path.front() - task.start.q).cwiseAbs().maxCoeff() > 1e-9)
    throw TaskError("scurve: the path does not begin at the start state");
  for (std::size_t i = 0; i < task.path.size(); ++i)
    if (task.path[i].size() != n || !task.path[i].allFinite() || !L.contains(task.path[i], 1e-9))
      throw TaskError("scurve: waypoint " + std::to_string(i) +
                      " is outside the joint limits or malformed");
  dt_ = task.control_period_s;
  blocks_.clear();
  long step = 0;
  for (std::size_t s = 1; s < task.path.size(); ++s) {
    const JointVector d = task.path[s] - task.path[s - 1];
    double v = std::numeric_limits<double>::infinity(), a = v, j = v;
    for (int i = 0; i < n; ++i) {
      const double di = std::abs(d[i]);
      if (di < 1e-15) continue;
      v = std::min(v, time_scale_ * L.velocity()[i] / di);
      a = std::min(a, time_scale_ * time_scale_ * L.acceleration()[i] / di);
      j = std::min(j, time_scale_ * time_scale_ * time_scale_ * L.jerk()[i] / di);
    }
    if (!std::isfinite(v)) continue;  // zero-length segment
    const SCurveTimes t = scurve_times(v, a, j);
    const long nj = std::max<long>(1, static_cast<long>(std::ceil(t.tj / dt_ - 1e-9)));
    const long na = static_cast<long>(std::ceil(t.ta / dt_ - 1e-9));
    const long nv = static_cast<long>(std::ceil(t.tv / dt_ - 1e-9));
    const double tj = nj * dt_, ta = na * dt_, tv = nv * dt_;
    const double J = 1.0 / (tj * (tj + ta) * (2 * tj + ta + tv));  // exact unit displacement
    const long counts[7] = {nj, na, nj, nv, nj, na, nj};
    const double signs[7] = {1, 0, -1, 0, -1, 0, 1};
    for (int p = 0; p < 7; ++p) {
      if (counts[p] == 0) continue;
      blocks_.push_back({step, counts[p], JointVector(d * (signs[p] * J))});
      step += counts[p];
    }
  }
  total_steps_ = step;
  duration_s_ = static_cast<double>(total_steps_) * dt_;
  cursor_ = 0;
  predicted_ = task.start;
  predicted_step_ = 0;
  message_ = "planned " + std::to_string(duration_s_) + " s over " +
             std::to_string(task.path.size() - 1) + " segments";
}

ControlStatus SCurveController::step(double t_s, const JointState& state, Command& out) noexcept {
  (void)state;
  const long k = std::lround(t_s / dt_);
  if (k >= total_steps_) {
    out.jerk_begin.setZero(predicted_.q.size());
    out.jerk_end.setZero(predicted_.q.size());
    out.q_ref = predicted_.q;
    out.qd_ref.setZero(predicted_.q.size());
    out.qdd_ref.setZero(predicted_.q.size());
    return ControlStatus::kFinished;
  }
  while (cursor_ + 1 < blocks_.size() && k >= blocks_[cursor_].first_step + blocks_[cursor_].steps)
    ++cursor_;
  while (cursor_ > 0 && k < blocks_[cursor_].first_step) --cursor_;
  const JointVector& jerk = blocks_[cursor_].jerk;
  out.jerk_begin = jerk;
  out.jerk_end = jerk;
  if (k == predicted_step_) {
    integrate_linear_jerk(predicted_, jerk, jerk, dt_);
    ++predicted_step_;
  }
  out.q_ref = predicted_.q;
  out.qd_ref = predicted_.qd;
  out.qdd_ref = predicted_.qdd;
  return ControlStatus::kRunning;
}

}  // namespace recede::control
