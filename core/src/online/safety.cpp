#include "safety.hpp"

#include <algorithm>
#include <cmath>

#include "brake.hpp"

namespace recede::online {

double SafetyCheck::first_contact(TimedMotion& mo, double t, double until) const {
  const auto& m = mo.samples();
  const double hit = in_->timed->first_hit(m, t, until);
  for (const TimedConfig& c : m) {
    if (c.t_s >= hit) break;
    if (in_->exact_checker->in_collision(c.q)) return c.t_s;
  }
  return hit;
}

// Continue for check_period_s * 2^i (before the predicted contact), then brake.
std::optional<long> SafetyCheck::clear_fallback(const Prediction& pred, double t,
                                                const JointState& x, long j, double hit_c,
                                                double until) const {
  const Settings& cfg = in_->settings;
  const double dt = in_->control_period_s;
  const long last = pred.last_index();
  for (double delta = cfg.check_period_s; delta < hit_c - t; delta *= 2) {
    const long jd = std::min(last, j + std::lround(delta / dt));
    if (jd == j) break;
    TimedMotion fb(0.5 * cfg.check_resolution_rad);
    fb.add(t, x.q);
    for (long i = j + 1; i <= jd; ++i) fb.add(t + static_cast<double>(i - j) * dt, pred.state(i).q);
    add_brake(pred.state(jd), t + static_cast<double>(jd - j) * dt, *in_->limits, dt, fb);
    if (!std::isfinite(first_contact(fb, t, until))) return jd;
    if (jd == last) break;
  }
  return std::nullopt;
}

SafetyDecision SafetyCheck::decide(Prediction& pred, double t, const JointState& x) const {
  const Settings& cfg = in_->settings;
  const double dt = in_->control_period_s;
  const double until = t + cfg.lookahead_s;
  SafetyDecision d;
  TimedMotion cont(cfg.check_resolution_rad);
  d.j = pred.add_continue(t, x, cfg.lookahead_s, cont);
  d.hit_c = in_->timed->first_hit(cont.samples(), t, until);
  if (!std::isfinite(d.hit_c)) return d;
  if (const std::optional<long> jd = clear_fallback(pred, t, x, d.j, d.hit_c, until)) {
    d.why = fmt("contact predicted at t = %.3f s: continuing (continue %.3f s then brake: clear)",
                d.hit_c, static_cast<double>(*jd - d.j) * dt);
    d.kind = Decision::kFallback;
    return d;
  }
  TimedMotion br(0.5 * cfg.check_resolution_rad);
  br.add(t, x.q);
  const double t_rest = add_brake(x, t, *in_->limits, dt, br);
  const double hit_b = first_contact(br, t, until);
  if (!std::isfinite(hit_b)) {
    d.why = fmt("contact predicted at t = %.3f s: braking (clear)", d.hit_c);
    d.kind = Decision::kBrakeClear;
  } else if (hit_b >= t_rest + cfg.escape_budget_s + 0.2 || hit_b >= d.hit_c) {
    d.why = fmt("contact predicted at t = %.3f s, braked at t = %.3f s: braking, then escape",
                d.hit_c, hit_b);
    d.kind = Decision::kBrakeEscape;
  } else {
    d.why =
        fmt("contact predicted at t = %.3f s, braked at t = %.3f s: continuing", d.hit_c, hit_b);
    d.kind = Decision::kUnclear;
  }
  return d;
}

}  // namespace recede::online
