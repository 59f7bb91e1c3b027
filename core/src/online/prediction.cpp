#include "prediction.hpp"

#include <algorithm>
#include <cmath>

#include <recede/triple_integrator.hpp>

namespace recede::online {

// The command is sized: controllers write its coefficients (JointVector has inline storage, so
// an empty command would keep size 0 and the rollout would integrate mismatched vectors).
Prediction::Prediction(Controller& shadow, const JointVector& q0, double dt_s)
    : shadow_(&shadow),
      dt_s_(dt_s),
      cmd_{JointVector::Zero(q0.size()), JointVector::Zero(q0.size()), q0,
           JointVector::Zero(q0.size()), JointVector::Zero(q0.size())} {}

void Prediction::restart(double t_s, const JointState& x) {
  t0_s_ = t_s;
  x_.assign(1, x);
  sim_ = x;
  finished_ = false;
}

void Prediction::extend(double until_s) {
  const double dt = dt_s_;
  while (!finished_ && t0_s_ + static_cast<double>(x_.size() - 1) * dt < until_s) {
    const double local = static_cast<double>(x_.size() - 1) * dt;
    if (shadow_->step(local, sim_, cmd_) != ControlStatus::kRunning) {
      finished_ = true;
      break;
    }
    integrate_linear_jerk(sim_, cmd_.jerk_begin, cmd_.jerk_end, dt);
    x_.push_back(sim_);
  }
}

long Prediction::add_continue(double t, const JointState& x, double horizon_s, TimedMotion& mo) {
  const double dt = dt_s_;
  extend(t + horizon_s + dt);
  const long last = last_index();
  const long j = std::clamp(std::lround((t - t0_s_) / dt), 0L, last);
  mo.add(t, x.q);
  for (long i = j + 1; i <= last && static_cast<double>(i - j) * dt <= horizon_s + 1e-12; ++i)
    mo.add(t + static_cast<double>(i - j) * dt, state(i).q);
  return j;
}

long Prediction::index_at(double t_s) const {
  return std::clamp(std::lround((t_s - t0_s_) / dt_s_), 0L, last_index());
}

StaticHit first_static_hit(const Prediction& pred, double t, std::size_t from,
                           CollisionChecker& exact, double res, double dt) {
  TimedMotion mo(0.25 * res);
  for (std::size_t i = from; i < pred.size(); ++i)
    mo.add(t + static_cast<double>(i - from) * dt, pred.state(static_cast<long>(i)).q);
  for (const TimedConfig& c : mo.samples())
    if (exact.in_collision(c.q)) {
      const DistanceResult d = exact.distance(c.q);
      return {c.t_s, exact.body_name(d.body_a) + " and " + exact.body_name(d.body_b) +
                         fmt(", %.2g m", d.distance_m)};
    }
  return {};
}

}  // namespace recede::online
