#include "moving_replan.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <recede/error.hpp>

#include "brake.hpp"
#include "common.hpp"

namespace recede::online {

namespace {

struct Candidate {
  long cont = 0;              // steps on the old path before braking
  std::vector<JointState> x;  // the motion's states from the replan's start
};

bool edge_ok(const LoopInput& in, const JointVector& a, const JointVector& b) {
  return in.plan_checker->motion_valid(a, b, 0.5 * in.settings.check_resolution_rad);
}

// Steps on the old path of the candidates, fastest at t_h first: c = h + one check period (the
// arm is still on the old path at t_h and goes on tracking it when the replan fails), h, 7/8 h,
// ..., 1/8 h (all before the predicted contact), then 0 (brake now).
std::vector<long> continue_steps(const LoopInput& in, const Prediction& pred, double t, long j,
                                 double hit_c, long h) {
  const double dt = in.control_period_s;
  const long stride = check_stride(in);
  const long last = pred.last_index();
  std::vector<long> conts;
  if (h + stride <= last - j && static_cast<double>(h + stride) * dt < hit_c - t)
    conts.push_back(h + stride);
  const long c_max = std::min(h, last - j);
  for (int i = 0; i < 8; ++i) {  // c_max, 7/8 c_max, ..., 1/8 c_max
    const long c = c_max * (8 - i) / 8;
    if (c >= 1 && static_cast<double>(c) * dt < hit_c - t && (conts.empty() || conts.back() != c))
      conts.push_back(c);
  }
  conts.push_back(0);
  return conts;
}

// The candidate committed motions (continue, then brake) that are clear (time-indexed, and the
// static scene unpadded) over the motion and a hold at its end for the look-ahead, so the
// fallback ends at rest where the arm can replan.
std::vector<Candidate> clear_candidates(const LoopInput& in, const SafetyCheck& safety,
                                        const Prediction& pred, double t, const JointState& x,
                                        long j, double hit_c, long h) {
  const double dt = in.control_period_s;
  std::vector<Candidate> out;
  for (const long c : continue_steps(in, pred, t, j, hit_c, h)) {
    Candidate cand{c, {x}};
    for (long i = 1; i <= c; ++i) cand.x.push_back(pred.state(j + i));
    brake_states(cand.x.back(), *in.limits, dt, static_cast<std::size_t>(h + 1), cand.x);
    TimedMotion fb(0.5 * in.settings.check_resolution_rad);
    for (std::size_t i = 0; i < cand.x.size(); ++i)
      fb.add(t + static_cast<double>(i) * dt, cand.x[i].q);
    const double until = t + static_cast<double>(cand.x.size()) * dt + in.settings.lookahead_s;
    if (!std::isfinite(safety.first_contact(fb, t, until))) out.push_back(std::move(cand));
  }
  return out;
}

// Greedy shortcut: from each kept waypoint straight to the farthest one reachable.
void shortcut(const LoopInput& in, Path& p, const Termination& term) {
  Path out{p.front()};
  std::size_t a = 0;
  while (a + 1 < p.size()) {
    std::size_t b = p.size() - 1;
    while (b > a + 1 && (term.expired() || !edge_ok(in, p[a], p[b]))) --b;
    out.push_back(p[b]);
    a = b;
  }
  p = std::move(out);
}

// Warm start: q_h joined to the latest old waypoint reachable by a valid straight edge whose
// rest of the old path is valid (empty when none).
Path reconnect(const LoopInput& in, const Path& path, const JointVector& q_h,
               const Termination& term) {
  std::size_t seg = 0;
  double best = kInf;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double d = segment_distance(q_h, path[i], path[i + 1]);
    if (d < best) best = d, seg = i;
  }
  Path cand;
  for (std::size_t i = path.size() - 1; i > seg && !term.expired(); --i) {
    if (i + 1 < path.size() && !edge_ok(in, path[i], path[i + 1])) break;
    if (edge_ok(in, q_h, path[i])) {
      cand.push_back(q_h);
      cand.insert(cand.end(), path.begin() + static_cast<std::ptrdiff_t>(i), path.end());
      break;
    }
  }
  return cand;
}

// One moving replan after its candidates are known: finds a plan from x(t_h) within the budget.
class Attempt {
 public:
  Attempt(const LoopInput& in, std::vector<Candidate> cands, long h, double t, Prediction& pred,
          Commit& commit, double& eval_wall_s)
      : in_(in),
        cands_(std::move(cands)),
        h_(h),
        t_(t),
        t_h_(t + static_cast<double>(h) * in.control_period_s),
        budget_s_(in.settings.moving_budget_s()),
        term_(budget_s_),
        pred_(pred),
        commit_(commit),
        eval_wall_s_(eval_wall_s) {}

  const JointState& x_h(const Candidate& c) const { return c.x[static_cast<std::size_t>(h_)]; }
  /// Reconnect to the old path, else the planner; true when a plan was accepted.
  bool search(const Path& path, int& attempts);
  /// Picks the executed motion, counts the replan and records its event.
  void finish(bool ok, double wall_s, const std::string& why, double planned_speed, int& failures,
              LoopResult& r);

 private:
  bool evaluate(Path p, const JointState& x_h);
  bool try_path(const Path& p);
  bool plan(const JointVector& q_h, int& attempts);

  const LoopInput& in_;
  std::vector<Candidate> cands_;
  const long h_;
  const double t_, t_h_, budget_s_;
  const Termination term_;
  Prediction& pred_;
  Commit& commit_;
  double& eval_wall_s_;
  std::string detail_, warm_, tried_;
};

// The new plan from x_h: controller started from exactly x_h, its whole predicted motion clear
// of the static scene and the robot (unpadded), and of the moving obstacles from t_h over the
// look-ahead (time-indexed, timing margin counted from now).
bool Attempt::evaluate(Path p, const JointState& x_h) {
  const double dt = in_.control_period_s;
  const double res = in_.settings.check_resolution_rad;
  p.front() = x_h.q;
  const ControlTask task{x_h, p, in_.limits, dt};
  try {
    in_.shadow->start(task);
  } catch (const TaskError& e) {
    detail_ = std::string("controller refused: ") + e.what();
    return false;
  }
  pred_.restart(t_h_, x_h);
  pred_.extend(static_cast<double>(in_.max_steps) * dt);
  const StaticHit hs = first_static_hit(pred_, t_h_, 0, *in_.exact_checker, res, dt);
  if (std::isfinite(hs.t_s)) {
    detail_ =
        fmt("the predicted motion touches the static scene or the robot at t = %.3f s: ", hs.t_s) +
        hs.bodies;
    return false;
  }
  TimedMotion mo(res);
  pred_.add_continue(t_h_, x_h, in_.settings.lookahead_s, mo);
  const double hm = in_.timed->first_hit(mo.samples(), t_, t_h_ + in_.settings.lookahead_s);
  if (std::isfinite(hm)) {
    detail_ = fmt("the predicted motion meets a moving obstacle at t = %.3f s", hm);
    return false;
  }
  commit_.path = std::move(p);
  return true;
}

// One geometric path from the fastest candidate's x(t_h); the slower candidates reuse it (their
// position at t_h joined to its second waypoint when that edge is valid): the controller may
// refuse a fast moving start.
bool Attempt::try_path(const Path& p) {
  for (Candidate& c : cands_) {
    if (term_.expired()) {
      detail_ = "the budget ran out before the plan was checked";
      return false;
    }
    const JointState& xh = x_h(c);
    if (&c != &cands_.front() && !edge_ok(in_, xh.q, p[1])) continue;
    const auto tq = Clock::now();
    const bool evok = evaluate(p, xh);
    if (evok) eval_wall_s_ = since(tq);
    if (!evok) tried_ += fmt("[%.2f rad/s: ", xh.qd.norm()) + detail_.substr(0, 90) + "] ";
    if (evok) {
      commit_.x = c.x;  // a copy: an over-budget attempt falls back to another candidate
      commit_.cont = c.cont;
      return true;
    }
  }
  return false;
}

// The planner from q_h, keeping time for checking the plan (controller start + rollout): as the
// last check took, at first a quarter of the budget.
bool Attempt::plan(const JointVector& q_h, int& attempts) {
  const double left =
      budget_s_ - term_.elapsed_s() -
      std::min(0.5 * budget_s_, eval_wall_s_ > 0 ? 1.2 * eval_wall_s_ : 0.25 * budget_s_);
  PlanResult p = in_.planner->plan({q_h, in_.goal, in_.plan_checker, in_.limits,
                                    in_.seed + static_cast<std::uint64_t>(attempts++)},
                                   Termination(left));
  const std::string before = detail_;
  warm_ = "planner";
  bool ok = false;
  if (p.status == PlanStatus::kSolved && p.path.size() >= 2) {
    ok = try_path(p.path);
    if (!ok) detail_ = "planner: " + detail_;
  } else {
    detail_ = std::string("planner: ") + to_string(p.status) +
              (p.message.empty() ? "" : ": " + p.message);
  }
  if (!before.empty()) detail_ = before + "; " + detail_;
  return ok;
}

bool Attempt::search(const Path& path, int& attempts) {
  const Settings& cfg = in_.settings;
  const JointVector q_h = x_h(cands_.front()).q;
  // The planner sees the moving obstacles swept over the look-ahead from t_h (over one check
  // period only when x(t_h) is inside that volume): the time-indexed check of the predicted
  // motion decides, the window steers the planner.
  in_.watch->set_window(t_h_, t_h_ + cfg.lookahead_s);
  if (in_.plan_checker->in_collision(q_h)) in_.watch->set_window(t_h_, t_h_ + cfg.check_period_s);
  bool ok = false;
  if (path.size() >= 2 && !in_.plan_checker->in_collision(q_h)) {
    Path cand = reconnect(in_, path, q_h, term_);
    if (!cand.empty()) {
      shortcut(in_, cand, term_);
      warm_ = "reconnect";
      ok = try_path(cand);
      if (!ok) detail_ = "reconnect: " + detail_;
    }
  }
  if (!ok && !term_.expired()) ok = plan(q_h, attempts);
  return ok;
}

void Attempt::finish(bool ok, double wall, const std::string& why, double planned_speed,
                     int& failures, LoopResult& r) {
  const bool over = ok && wall > budget_s_;
  if (!ok || over) {
    // The fallback: continue past t_h when that is clear (at t_h the loop goes on tracking the
    // old path as before), else the candidate that brakes soonest.
    Candidate& f = cands_.front().cont > h_ ? cands_.front() : cands_.back();
    commit_.x = std::move(f.x);
    commit_.cont = f.cont;
  }
  if (over) {
    ok = false;
    detail_ = fmt("over budget (%.3f s wall > %.3f s)", wall, budget_s_);
  } else if (ok) {
    detail_ = std::string("solved, takes over at t_h") +
              (warm_ == "reconnect" ? " (old path reconnected)" : "");
  } else if (term_.expired() && detail_.empty()) {
    detail_ = "no plan within the budget";
  }
  if (warm_.empty()) warm_ = "none";
  if (!tried_.empty()) detail_ += "; handovers refused: " + tried_;
  commit_.accepted = ok;
  ++r.replans;
  ++r.replans_moving;
  r.plan_times_s.push_back(wall);
  failures = ok ? 0 : failures + 1;
  const JointState& xh = commit_.x[static_cast<std::size_t>(h_)];
  Event e;
  e.t_s = t_, e.kind = "replan", e.detail = detail_, e.duration_s = wall, e.ok = ok;
  e.reason = why;
  e.from_state = "moving";  // started while moving; the speed at t_h says how it ends
  e.warm_start = warm_;
  e.handover_t_s = t_h_;
  // accepted: |qd(t_h)| of the handover; else of the state the path was planned from
  e.handover_speed_rad_s = ok ? xh.qd.norm() : planned_speed;
  r.events.push_back(std::move(e));
}

}  // namespace

bool MovingReplanner::replan(long k, double t, const JointState& x, const SafetyDecision& d,
                             const Path& path, Prediction& pred, Commit& commit, int& attempts,
                             LoopResult& r) {
  const double dt = in_->control_period_s;
  const long h = std::max(1L, std::lround(in_->settings.moving_budget_s() / dt));
  const auto t0 = Clock::now();
  std::vector<Candidate> cands = clear_candidates(*in_, safety_, pred, t, x, d.j, d.hit_c, h);
  if (cands.empty()) return false;
  // Continuing is the decision anyway: a committed motion at rest by t_h is not worth it.
  if (d.kind == Decision::kFallback && at_rest(cands.front().x[static_cast<std::size_t>(h)]))
    return false;
  const double planned_speed = cands.front().x[static_cast<std::size_t>(h)].qd.norm();
  Attempt attempt(*in_, std::move(cands), h, t, pred, commit, eval_wall_s_);
  commit.k0 = k;
  commit.handover = h;
  commit.accepted = false;
  commit.old_pred = pred;
  const bool ok = attempt.search(path, attempts);
  attempt.finish(ok, since(t0), d.why, planned_speed, failures_, r);
  return true;
}

}  // namespace recede::online
