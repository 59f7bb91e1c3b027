#include "escape.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>
#include <utility>
#include <vector>

#include "brake.hpp"
#include "common.hpp"

namespace recede::online {

namespace {

// Back along the executed route, at arc lengths `back` from the current position.
void add_targets_back(const Trajectory& executed, std::vector<JointVector>& targets) {
  const double back[] = {0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5};
  double arc = 0;
  std::size_t b = 0;
  for (std::size_t i = executed.size(); i-- > 1 && b < std::size(back);) {
    arc += (executed[i].q - executed[i - 1].q).norm();
    for (; b < std::size(back) && arc >= back[b]; ++b) targets.push_back(executed[i - 1].q);
  }
}

// Ahead along the path from the point closest to q, at arc lengths `ahead`.
void add_targets_ahead(const Path& path, const JointVector& q, std::vector<JointVector>& targets) {
  if (path.size() < 2) return;
  std::size_t best = 0;
  double best_d = kInf, u_best = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    double u = 0;
    const double d = segment_distance(q, path[i], path[i + 1], &u);
    if (d < best_d) best_d = d, best = i, u_best = u;
  }
  const double ahead[] = {0.1, 0.2, 0.35, 0.5, 0.75, 1.0};
  JointVector from = path[best] + u_best * (path[best + 1] - path[best]);
  double arc = 0;
  std::size_t a = 0;
  for (std::size_t i = best; i + 1 < path.size() && a < std::size(ahead); ++i) {
    const JointVector to = path[i + 1];
    const double len = (to - from).norm();
    for (; a < std::size(ahead) && arc + len >= ahead[a]; ++a)
      targets.push_back(from + (ahead[a] - arc) / len * (to - from));
    arc += len;
    from = to;
  }
}

// 16 random directions at each of four radii (seeded per search).
void add_targets_random(const JointVector& q, std::uint64_t seed, int search,
                        std::vector<JointVector>& targets) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(search));
  std::normal_distribution<double> normal;
  const auto n = static_cast<int>(q.size());
  for (const double radius : {0.15, 0.3, 0.5, 0.8})
    for (int i = 0; i < 16; ++i) {
      JointVector dir(n);
      for (int jj = 0; jj < n; ++jj) dir[jj] = normal(rng);
      targets.push_back(q + radius / dir.norm() * dir);
    }
}

// (move time, index) of the targets within the position limits and not at q, fastest first.
std::vector<std::pair<double, std::size_t>> by_move_time(const std::vector<JointVector>& targets,
                                                         const JointVector& q,
                                                         const JointLimits& limits) {
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const JointVector& g = targets[i];
    if ((g.array() < limits.lower().array() + 1e-3).any() ||
        (g.array() > limits.upper().array() - 1e-3).any())
      continue;
    if ((g - q).cwiseAbs().maxCoeff() < 1e-3) continue;
    order.emplace_back(straight_move_time(g - q, limits), i);
  }
  std::sort(order.begin(), order.end());
  return order;
}

// The straight edge to the target is valid; from within the padding: unpadded motion to a
// target outside it.
bool statically_valid(const LoopInput& in, const JointVector& q, const JointVector& target,
                      bool padded_start) {
  const double res = in.settings.check_resolution_rad;
  return padded_start ? !(in.static_checker->in_collision(target) ||
                          !in.exact_checker->motion_valid(q, target, 0.5 * res))
                      : in.static_checker->motion_valid(q, target, 0.5 * res);
}

}  // namespace

EscapeSearch find_escape(const LoopInput& in, const Trajectory& executed, const Path& path,
                         double t, const JointState& x, double hit_rest, bool padded_start,
                         int search) {
  const Settings& cfg = in.settings;
  const JointLimits& limits = *in.limits;
  const double dt = in.control_period_s;
  std::vector<JointVector> targets;
  add_targets_back(executed, targets);
  add_targets_ahead(path, x.q, targets);
  add_targets_random(x.q, in.seed, search, targets);
  const long hold = std::lround(cfg.escape_budget_s / dt);
  EscapeSearch out;
  double best_hit = hit_rest;
  int tried = 0;
  for (const auto& [T, i] : by_move_time(targets, x.q, limits)) {
    if (!statically_valid(in, x.q, targets[i], padded_start)) continue;
    ++tried;
    Move mv = straight_move(x.q, targets[i], limits, dt, hold);
    TimedMotion mo(cfg.check_resolution_rad);
    for (std::size_t s = 0; s < mv.q.size(); ++s) mo.add(t + static_cast<double>(s) * dt, mv.q[s]);
    const double t_end = t + static_cast<double>(mv.jerk.size()) * dt;
    const double hit =
        in.timed->first_hit(mo.samples(), t, t_end + cfg.replan_budget_s + cfg.lookahead_s);
    if (!std::isfinite(hit)) {
      out.move = std::move(mv);
      out.go = true;
      out.why = fmt("clear: %.3f s move of %.3f rad", T, (targets[i] - x.q).norm());
      return out;
    }
    if (hit > best_hit + 0.05) {
      out.move = std::move(mv);
      best_hit = hit;
      out.go = true;
    }
  }
  out.why = out.go ? fmt("no clear escape: the one hit latest (t = %.3f s, at rest hit at %.3f s)",
                         best_hit, hit_rest)
                   : "no escape among " + std::to_string(tried) + " statically valid moves";
  return out;
}

EscapeCheck recheck_escape(const LoopInput& in, const SafetyCheck& safety, const Escape& esc,
                           long k, double t, const JointState& x) {
  const double res = in.settings.check_resolution_rad;
  const double dt = in.control_period_s;
  EscapeCheck out;
  const auto i0 = static_cast<std::size_t>(k - esc.k0);
  if (i0 >= esc.move.q.size()) return out;
  TimedMotion mo(res);
  for (std::size_t s = i0; s < esc.move.q.size(); ++s)
    mo.add(t + static_cast<double>(s - i0) * dt, esc.move.q[s]);
  const double hit = safety.first_contact(mo, t, esc.until_s);
  if (!std::isfinite(hit)) return out;
  TimedMotion br(0.5 * res);
  br.add(t, x.q);
  add_brake(x, t, *in.limits, dt, br);
  const double hit_b = safety.first_contact(br, t, esc.until_s);
  if (hit_b > hit) {
    out.kind = EscapeCheck::Kind::kBrake;
    out.detail =
        fmt("the escape motion is no longer clear (contact at t = %.3f s): braking (", hit) +
        (std::isfinite(hit_b) ? fmt("hit at t = %.3f s)", hit_b) : "clear)");
  } else {
    out.kind = EscapeCheck::Kind::kContinue;
    out.detail =
        fmt("the escape motion is no longer clear (contact at t = %.3f s), braking is hit earlier: "
            "continuing",
            hit);
  }
  return out;
}

}  // namespace recede::online
