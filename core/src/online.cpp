#include "online.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include <recede/error.hpp>
#include <recede/triple_integrator.hpp>

namespace recede::online {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kMaxWindowSamples = 1e5;  ///< checker copies of one window, a memory bound
}  // namespace

SweptChecker::SweptChecker(const CollisionChecker& base, const Scene& scene, double sample_dt_s)
    : scene_(&scene), sample_dt_s_(sample_dt_s) {
  if (!(sample_dt_s > 0)) throw std::invalid_argument("SweptChecker: sample_dt_s must be > 0");
  copies_.push_back(base.clone());
  copies_.front()->set_obstacle_poses(scene.poses_at(0.0));
}

void SweptChecker::set_window(double t0_s, double t1_s) {
  const double span = std::max(0.0, t1_s - t0_s);
  const double samples = std::ceil(span / sample_dt_s_) + 1;
  if (!(samples <= kMaxWindowSamples))  // the pipeline refuses such configs before running
    throw std::invalid_argument("SweptChecker: more than 100000 obstacle samples in a window");
  const auto n = static_cast<std::size_t>(samples);
  while (copies_.size() < n) copies_.push_back(copies_.front()->clone());
  active_ = n;
  for (std::size_t i = 0; i < n; ++i) {
    const double t =
        n == 1 ? t0_s : t0_s + span * static_cast<double>(i) / static_cast<double>(n - 1);
    copies_[i]->set_obstacle_poses(scene_->poses_at(t));
  }
}

bool SweptChecker::in_collision(const JointVector& q) {
  count_check();
  for (std::size_t i = 0; i < active_; ++i)
    if (copies_[i]->in_collision(q)) return true;
  return false;
}

DistanceResult SweptChecker::distance(const JointVector& q) {
  DistanceResult best;
  best.distance_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < active_; ++i) {
    const DistanceResult d = copies_[i]->distance(q);
    if (d.distance_m < best.distance_m) best = d;
  }
  return best;
}

std::unique_ptr<CollisionChecker> SweptChecker::clone() const {
  auto c = std::make_unique<SweptChecker>(*copies_.front(), *scene_, sample_dt_s_);
  c->copies_.clear();
  for (const auto& k : copies_) c->copies_.push_back(k->clone());  // clones copy current poses
  c->active_ = active_;
  return c;
}

std::string SweptChecker::body_name(int body) const { return copies_.front()->body_name(body); }

bool CombinedChecker::in_collision(const JointVector& q) {
  count_check();
  return static_->in_collision(q) || moving_->in_collision(q);
}

DistanceResult CombinedChecker::distance(const JointVector& q) {
  const DistanceResult a = static_->distance(q), b = moving_->distance(q);
  return a.distance_m <= b.distance_m ? a : b;
}

std::unique_ptr<CollisionChecker> CombinedChecker::clone() const {
  auto m = moving_->clone();
  auto* swept = dynamic_cast<SweptChecker*>(m.get());
  auto c = std::make_unique<CombinedChecker>(static_->clone(), *swept);
  c->own_moving_ = std::move(m);
  return c;
}

void TimedMotion::add(double t_s, const JointVector& q) {
  if (kept_.empty() && !has_pending_) {
    kept_.push_back({t_s, q});
    return;
  }
  const JointVector& last = kept_.back().q;
  if (has_pending_ && (q - last).cwiseAbs().maxCoeff() > resolution_rad_)
    kept_.push_back(pending_);  // the last sample within the resolution of the kept one
  pending_.t_s = t_s;
  pending_.q = q;
  has_pending_ = true;
}

const std::vector<TimedConfig>& TimedMotion::samples() {
  if (has_pending_) kept_.push_back(pending_);
  has_pending_ = false;
  return kept_;
}

TimedChecker::TimedChecker(const CollisionChecker& base, const Scene& scene, double grid_dt_s,
                           double timing_margin)
    : checker_(base.clone()), scene_(&scene), grid_dt_s_(grid_dt_s), timing_margin_(timing_margin) {
  if (!(grid_dt_s > 0)) throw std::invalid_argument("TimedChecker: grid_dt_s must be > 0");
  if (!(timing_margin >= 0))
    throw std::invalid_argument("TimedChecker: timing_margin must be >= 0");
}

double TimedChecker::first_hit(const std::vector<TimedConfig>& m, double now_s, double until_s) {
  pairs_.clear();
  spans_.assign(m.size(), {0.0, 0.0});
  const std::size_t n = m.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double t = m[i].t_s;
    if (t > until_s) break;
    // The arm is at (within the resolution of) sample i from half-way after the previous sample
    // to half-way before the next; the last sample holds until until_s.
    double a = i == 0 ? t : 0.5 * (m[i - 1].t_s + t);
    double b = i + 1 < n ? 0.5 * (t + m[i + 1].t_s) : until_s;
    a = std::max(a, now_s);
    b = std::min(b, until_s);
    if (b < a) continue;
    spans_[i] = {a, b};
    const double e = timing_margin_ * std::max(0.0, t - now_s);
    const auto k0 = static_cast<long>(std::floor((a - e) / grid_dt_s_));
    const auto k1 = static_cast<long>(std::ceil((b + e) / grid_dt_s_));
    for (long k = k0; k <= k1; ++k) pairs_.emplace_back(k, i);
  }
  std::sort(pairs_.begin(), pairs_.end());
  long current = std::numeric_limits<long>::min();
  for (const auto& [k, i] : pairs_) {
    if (k != current) {
      checker_->set_obstacle_poses(scene_->poses_at(static_cast<double>(k) * grid_dt_s_));
      current = k;
    }
    if (checker_->in_collision(m[i].q))  // contact at the grid time, while the arm is there
      return std::clamp(static_cast<double>(k) * grid_dt_s_, spans_[i].first, spans_[i].second);
  }
  return std::numeric_limits<double>::infinity();
}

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

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool at_rest(const JointState& x) {
  return x.qd.cwiseAbs().maxCoeff() < 1e-6 && x.qdd.cwiseAbs().maxCoeff() < 1e-4;
}

// Closest point parameter of q on segment a-b and its distance.
double segment_distance(const JointVector& q, const JointVector& a, const JointVector& b,
                        double* u_out = nullptr) {
  const JointVector ab = b - a;
  const double l2 = ab.squaredNorm();
  const double u = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  if (u_out) *u_out = u;
  return (q - (a + u * ab)).norm();
}

// Constant jerk over one period: the references are the state it reaches.
void constant_jerk(const JointState& x, const JointVector& jerk, double dt, Command& out) {
  out.jerk_begin = jerk;
  out.jerk_end = jerk;
  out.qdd_ref = x.qdd + jerk * dt;
  out.qd_ref = x.qd + x.qdd * dt + 0.5 * jerk * dt * dt;
  out.q_ref = x.q + x.qd * dt + 0.5 * x.qdd * dt * dt + jerk * (dt * dt * dt / 6.0);
}

// Brakes from x at time t_s with brake_command on the triple integrator, adding the samples
// after x to `out`; returns the time the arm is at rest.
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

// Brakes from x with brake_command on the triple integrator, appending the states after x to
// `out` until at rest and `out` holds at least min_size states (the brake continues at rest, as
// the loop executes it).
void brake_states(JointState x, const JointLimits& limits, double dt, std::size_t min_size,
                  std::vector<JointState>& out) {
  Command c;
  for (int i = 0; i < 100000 && (!at_rest(x) || out.size() < min_size); ++i) {
    brake_command(x, limits, dt, c);
    integrate_linear_jerk(x, c.jerk_begin, c.jerk_end, dt);
    out.push_back(x);
  }
}

double max_jump(const JointState& a, const JointState& b) {
  return std::max({(a.q - b.q).cwiseAbs().maxCoeff(), (a.qd - b.qd).cwiseAbs().maxCoeff(),
                   (a.qdd - b.qdd).cwiseAbs().maxCoeff()});
}

// Duration of a rest-to-rest straight move under quintic time scaling at 90 % of the limits.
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

// A rest-to-rest straight joint-space move `from` -> `to` after holding `hold_steps` periods
// (quintic time scaling, then an exact stop). jerk[i] is the command of period i, q[i] the
// position at its start (q.size() == jerk.size() + 1).
struct Move {
  std::vector<JointVector> jerk, q;
  JointVector target;
};

Move straight_move(const JointVector& from, const JointVector& to, const JointLimits& limits,
                   double dt, long hold_steps) {
  Move mv;
  mv.target = to;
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

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace

LoopResult run(const LoopInput& in, Trajectory& trajectory) {
  enum class Mode { kStopped, kHolding, kTracking, kBraking, kEscaping, kCommitted };
  if (!in.shadow || !in.timed || !in.static_checker || !in.exact_checker)
    throw std::invalid_argument(
        "online::run needs a shadow controller, a timed and a static checker");
  const Settings& cfg = in.settings;
  const JointLimits& limits = *in.limits;
  const double dt = in.control_period_s;
  const double res = cfg.check_resolution_rad;
  LoopResult r;
  Mode mode = Mode::kStopped;
  double next_plan_t = 0.0, start_at = 0.0, t_started = 0.0;
  Path path;
  int attempts = 0, escape_searches = 0, failures = 0, first_plan_retries = 0;
  bool moved = false;  // execution has started
  bool planned_once = false, force_check = false, warned = false, stream_broken = false;
  std::string stream_error;
  std::string last_reason = "first plan";  // why the arm stopped (the reason of a replan at rest)
  const long check_stride = std::max(1L, std::lround(cfg.check_period_s / dt));
  const int n = static_cast<int>(in.start.size());
  Command cmd{JointVector::Zero(n), JointVector::Zero(n), in.start, JointVector::Zero(n),
              JointVector::Zero(n)};
  auto event = [&](double t, std::string kind, std::string detail, double wall, bool ok) {
    Event e;
    e.t_s = t, e.kind = std::move(kind), e.detail = std::move(detail), e.duration_s = wall;
    e.ok = ok;
    r.events.push_back(std::move(e));
  };
  auto since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };

  // The controller's motion as the shadow instance predicts it: states at t0 + i * dt, extended
  // on demand; after `finished` the arm holds the last state.
  struct Prediction {
    double t0 = 0.0;
    std::vector<JointState> x;
    JointState sim;
    Command cmd;
    bool finished = true;
  } pred;
  // Sized: controllers write the command's coefficients (JointVector has inline storage, so an
  // empty command would keep size 0 and the rollout would integrate mismatched vectors).
  pred.cmd = Command{JointVector::Zero(n), JointVector::Zero(n), in.start, JointVector::Zero(n),
                     JointVector::Zero(n)};
  auto extend = [&](double until_s) {
    while (!pred.finished && pred.t0 + static_cast<double>(pred.x.size() - 1) * dt < until_s) {
      const double local = static_cast<double>(pred.x.size() - 1) * dt;
      if (in.shadow->step(local, pred.sim, pred.cmd) != ControlStatus::kRunning) {
        pred.finished = true;
        break;
      }
      integrate_linear_jerk(pred.sim, pred.cmd.jerk_begin, pred.cmd.jerk_end, dt);
      pred.x.push_back(pred.sim);
    }
  };
  // The predicted rest of the motion from the arm's state x at t, over `horizon_s`; returns the
  // prediction's index for t.
  auto add_continue = [&](double t, const JointState& x, double horizon_s, TimedMotion& mo) {
    extend(t + horizon_s + dt);
    const auto last = static_cast<long>(pred.x.size()) - 1;
    const long j = std::clamp(std::lround((t - pred.t0) / dt), 0L, last);
    mo.add(t, x.q);
    for (long i = j + 1; i <= last && static_cast<double>(i - j) * dt <= horizon_s + 1e-12; ++i)
      mo.add(t + static_cast<double>(i - j) * dt, pred.x[static_cast<std::size_t>(i)].q);
    return j;
  };

  // First time the predicted motion (thinned to a quarter of the check resolution) touches the
  // static scene or the robot itself (+infinity when never), and which bodies.
  auto static_hit = [&](double t, std::string& bodies, std::size_t from = 0) {
    TimedMotion mo(0.25 * res);
    for (std::size_t i = from; i < pred.x.size(); ++i)
      mo.add(t + static_cast<double>(i - from) * dt, pred.x[i].q);
    for (const TimedConfig& c : mo.samples())
      if (in.exact_checker->in_collision(c.q)) {
        const DistanceResult d = in.exact_checker->distance(c.q);
        bodies = in.exact_checker->body_name(d.body_a) + " and " +
                 in.exact_checker->body_name(d.body_b) + fmt(", %.2g m", d.distance_m);
        return c.t_s;
      }
    return kInf;
  };

  // Tracking: continue when the predicted rest of the motion is clear of the obstacles (at the
  // times the arm is there) over the look-ahead, or when continuing for a while and then braking
  // is (a fallback that stays clear); else brake. Neither clear: brake if the arm is at rest well
  // before the predicted contact (so it can escape), else take whichever is hit later.
  // A brake (or continue-then-brake) motion leaves the planned path: its first contact with the
  // moving obstacles (time-indexed) or the static scene / the robot itself (unpadded).
  auto brake_hit = [&](TimedMotion& mo, double t, double until) {
    const auto& m = mo.samples();
    double hit = in.timed->first_hit(m, t, until);
    for (const TimedConfig& c : m) {
      if (c.t_s >= hit) break;
      if (in.exact_checker->in_collision(c.q)) return c.t_s;
    }
    return hit;
  };
  enum class Decision { kClear, kFallback, kBrakeClear, kBrakeEscape, kUnclear };
  auto decide = [&](double t, const JointState& x, std::string& why, long& j, double& hit_c) {
    const double until = t + cfg.lookahead_s;
    TimedMotion cont(res);
    j = add_continue(t, x, cfg.lookahead_s, cont);
    hit_c = in.timed->first_hit(cont.samples(), t, until);
    if (!std::isfinite(hit_c)) return Decision::kClear;
    const auto last = static_cast<long>(pred.x.size()) - 1;
    for (double delta = cfg.check_period_s; delta < hit_c - t; delta *= 2) {
      const long jd = std::min(last, j + std::lround(delta / dt));
      if (jd == j) break;
      TimedMotion fb(0.5 * res);
      fb.add(t, x.q);
      for (long i = j + 1; i <= jd; ++i)
        fb.add(t + static_cast<double>(i - j) * dt, pred.x[static_cast<std::size_t>(i)].q);
      add_brake(pred.x[static_cast<std::size_t>(jd)], t + static_cast<double>(jd - j) * dt, limits,
                dt, fb);
      if (!std::isfinite(brake_hit(fb, t, until))) {
        why = fmt("contact predicted at t = %.3f s: continuing (continue %.3f s then brake: clear)",
                  hit_c, static_cast<double>(jd - j) * dt);
        return Decision::kFallback;
      }
      if (jd == last) break;
    }
    TimedMotion br(0.5 * res);
    br.add(t, x.q);
    const double t_rest = add_brake(x, t, limits, dt, br);
    const double hit_b = brake_hit(br, t, until);
    if (!std::isfinite(hit_b)) {
      why = fmt("contact predicted at t = %.3f s: braking (clear)", hit_c);
      return Decision::kBrakeClear;
    }
    if (hit_b >= t_rest + cfg.escape_budget_s + 0.2 || hit_b >= hit_c) {
      why = fmt("contact predicted at t = %.3f s, braked at t = %.3f s: braking, then escape",
                hit_c, hit_b);
      return Decision::kBrakeEscape;
    }
    why = fmt("contact predicted at t = %.3f s, braked at t = %.3f s: continuing", hit_c, hit_b);
    return Decision::kUnclear;
  };

  // Replanning from the moving state. The committed motion: the longest continue-on-the-old-path
  // (check_period_s * 2^i, before the predicted contact) then brake, or brake now, that is clear
  // over the look-ahead (time-indexed, and the static scene unpadded). The handover at
  // t_h = t + replan_budget_s from that motion's state x(t_h); the new plan (reconnect to the
  // old path + shortcut, else the planner) is accepted before t_h only when its predicted motion
  // from x(t_h) is clear and the attempt took no more wall time than the budget.
  struct Commit {
    long k0 = 0;                // step of x[0]
    long cont = 0;              // steps tracking the old path (the controller) before braking
    long handover = 0;          // step (from k0) of the handover
    std::vector<JointState> x;  // the committed motion's states at k0 + i
    bool accepted = false;
    Path path;
    Prediction old_pred;  // restored when the arm goes on tracking the old path
  } commit;
  int moving_failures = 0;   // consecutive failed moving replans on the current path
  double eval_wall_s = 0.0;  // wall time of the last accepted plan check (start + rollout)
  // Candidate committed motions, fastest at t_h first: continue on the old path for c steps
  // (c = h + one check period, h, 7/8 h, ..., 1/8 h, before the predicted contact) or none, then
  // brake; each clear (time-indexed, and the static scene unpadded) over the motion and a hold at
  // its end for the look-ahead (so the fallback ends at rest where the arm can replan).
  struct Candidate {
    long cont = 0;
    std::vector<JointState> x;
  };
  auto build_commits = [&](double t, const JointState& x, long j, double hit_c, long h) {
    std::vector<Candidate> out;
    const auto last = static_cast<long>(pred.x.size()) - 1;
    std::vector<long> conts;
    // First: continue one check period past t_h, then brake. When the replan fails, the arm is
    // still on the old path at t_h and goes on tracking it (the decision re-checks it then).
    if (h + check_stride <= last - j && static_cast<double>(h + check_stride) * dt < hit_c - t)
      conts.push_back(h + check_stride);
    const long c_max = std::min(h, last - j);
    for (int i = 0; i < 8; ++i) {  // c_max, 7/8 c_max, ..., 1/8 c_max
      const long c = c_max * (8 - i) / 8;
      if (c >= 1 && static_cast<double>(c) * dt < hit_c - t && (conts.empty() || conts.back() != c))
        conts.push_back(c);
    }
    conts.push_back(0);
    for (const long c : conts) {
      Candidate cand{c, {x}};
      for (long i = 1; i <= c; ++i) cand.x.push_back(pred.x[static_cast<std::size_t>(j + i)]);
      brake_states(cand.x.back(), limits, dt, static_cast<std::size_t>(h + 1), cand.x);
      TimedMotion fb(0.5 * res);
      for (std::size_t i = 0; i < cand.x.size(); ++i)
        fb.add(t + static_cast<double>(i) * dt, cand.x[i].q);
      const double until = t + static_cast<double>(cand.x.size()) * dt + cfg.lookahead_s;
      if (!std::isfinite(brake_hit(fb, t, until))) out.push_back(std::move(cand));
    }
    return out;
  };
  // Greedy shortcut: from each kept waypoint straight to the farthest one reachable.
  auto edge_ok = [&](const JointVector& a, const JointVector& b) {
    return in.plan_checker->motion_valid(a, b, 0.5 * res);
  };
  auto shortcut = [&](Path& p, const Termination& term) {
    Path out{p.front()};
    std::size_t a = 0;
    while (a + 1 < p.size()) {
      std::size_t b = p.size() - 1;
      while (b > a + 1 && (term.expired() || !edge_ok(p[a], p[b]))) --b;
      out.push_back(p[b]);
      a = b;
    }
    p = std::move(out);
  };
  // Returns false when no committed motion is clear (the loop then brakes or continues as
  // before); else the loop executes commit.x until t_h, where commit.accepted decides.
  // may_continue: the decision would go on tracking (case 2); then a committed motion that is at
  // rest by t_h is not worth it (the loop continues and re-decides, as before).
  auto moving_replan = [&](long k, double t, const JointState& x, long j, double hit_c,
                           const std::string& why, bool may_continue) {
    const double budget_s = cfg.moving_budget_s();
    const long h = std::max(1L, std::lround(budget_s / dt));
    const auto t0 = Clock::now();
    std::vector<Candidate> cands = build_commits(t, x, j, hit_c, h);
    if (cands.empty()) return false;
    if (may_continue && at_rest(cands.front().x[static_cast<std::size_t>(h)])) return false;
    const Termination term(budget_s);
    const double t_h = t + static_cast<double>(h) * dt;
    commit.k0 = k;
    commit.handover = h;
    commit.accepted = false;
    commit.old_pred = pred;
    last_reason = why;
    std::string detail, warm, tried;
    auto x_h_of = [&](const Candidate& c) -> const JointState& {
      return c.x[static_cast<std::size_t>(h)];
    };
    // The new plan from x_h: controller started from exactly x_h, its whole predicted motion
    // clear of the static scene and the robot (unpadded), and of the moving obstacles from t_h
    // over the look-ahead (time-indexed, timing margin counted from now).
    auto evaluate = [&](Path p, const JointState& x_h) {
      p.front() = x_h.q;
      const ControlTask task{x_h, p, in.limits, dt};
      try {
        in.shadow->start(task);
      } catch (const TaskError& e) {
        detail = std::string("controller refused: ") + e.what();
        return false;
      }
      pred.t0 = t_h;
      pred.x.assign(1, x_h);
      pred.sim = x_h;
      pred.finished = false;
      extend(static_cast<double>(in.max_steps) * dt);
      std::string bodies;
      const double hs = static_hit(t_h, bodies);
      if (std::isfinite(hs)) {
        detail =
            fmt("the predicted motion touches the static scene or the robot at t = %.3f s: ", hs) +
            bodies;
        return false;
      }
      TimedMotion mo(res);
      add_continue(t_h, x_h, cfg.lookahead_s, mo);
      const double hm = in.timed->first_hit(mo.samples(), t, t_h + cfg.lookahead_s);
      if (std::isfinite(hm)) {
        detail = fmt("the predicted motion meets a moving obstacle at t = %.3f s", hm);
        return false;
      }
      commit.path = std::move(p);
      return true;
    };
    // One geometric path from the fastest candidate's x(t_h); the slower candidates reuse it
    // (their position at t_h joined to its second waypoint when that edge is valid): the
    // controller may refuse a fast moving start.
    auto try_path = [&](const Path& p) {
      for (Candidate& c : cands) {
        if (term.expired()) {
          detail = "the budget ran out before the plan was checked";
          return false;
        }
        const JointState& x_h = x_h_of(c);
        if (&c != &cands.front() && !edge_ok(x_h.q, p[1])) continue;
        const auto tq = Clock::now();
        const bool evok = evaluate(p, x_h);
        if (evok) eval_wall_s = since(tq);
        if (!evok) tried += fmt("[%.2f rad/s: ", x_h.qd.norm()) + detail.substr(0, 90) + "] ";
        if (evok) {
          commit.x = c.x;  // a copy: an over-budget attempt falls back to another candidate
          commit.cont = c.cont;
          return true;
        }
      }
      return false;
    };
    const JointVector q_h = x_h_of(cands.front()).q;
    const double planned_speed = x_h_of(cands.front()).qd.norm();
    // The planner sees the moving obstacles swept over the look-ahead from t_h (over one check
    // period only when x(t_h) is inside that volume): the time-indexed check of the predicted
    // motion decides, the window steers the planner.
    in.watch->set_window(t_h, t_h + cfg.lookahead_s);
    if (in.plan_checker->in_collision(q_h)) in.watch->set_window(t_h, t_h + cfg.check_period_s);
    bool ok = false;
    // Warm start: the latest old waypoint reachable by a valid straight edge whose rest of the old
    // path is valid, then shortcut.
    if (path.size() >= 2 && !in.plan_checker->in_collision(q_h)) {
      std::size_t seg = 0;
      double best = kInf;
      for (std::size_t i = 0; i + 1 < path.size(); ++i) {
        const double d = segment_distance(q_h, path[i], path[i + 1]);
        if (d < best) best = d, seg = i;
      }
      Path cand;
      for (std::size_t i = path.size() - 1; i > seg && !term.expired(); --i) {
        if (i + 1 < path.size() && !edge_ok(path[i], path[i + 1])) break;
        if (edge_ok(q_h, path[i])) {
          cand.push_back(q_h);
          cand.insert(cand.end(), path.begin() + static_cast<std::ptrdiff_t>(i), path.end());
          break;
        }
      }
      if (!cand.empty()) {
        shortcut(cand, term);
        warm = "reconnect";
        ok = try_path(cand);
        if (!ok) detail = "reconnect: " + detail;
      }
    }
    if (!ok && !term.expired()) {
      // Keep time for checking the plan (controller start + rollout): as the last check took,
      // at first a quarter of the budget.
      const double left =
          budget_s - term.elapsed_s() -
          std::min(0.5 * budget_s, eval_wall_s > 0 ? 1.2 * eval_wall_s : 0.25 * budget_s);
      PlanResult p = in.planner->plan({q_h, in.goal, in.plan_checker, in.limits,
                                       in.seed + static_cast<std::uint64_t>(attempts++)},
                                      Termination(left));
      const std::string before = detail;
      warm = "planner";
      if (p.status == PlanStatus::kSolved && p.path.size() >= 2) {
        ok = try_path(p.path);
        if (!ok) detail = "planner: " + detail;
      } else {
        detail = std::string("planner: ") + to_string(p.status) +
                 (p.message.empty() ? "" : ": " + p.message);
      }
      if (!before.empty()) detail = before + "; " + detail;
    }
    const double wall = since(t0);
    const bool over = ok && wall > budget_s;
    if (!ok || over) {
      // The fallback: continue past t_h when that is clear (at t_h the loop goes on tracking the
      // old path as before), else the candidate that brakes soonest.
      Candidate& f = cands.front().cont > h ? cands.front() : cands.back();
      commit.x = std::move(f.x);
      commit.cont = f.cont;
    }
    if (over) {
      ok = false;
      detail = fmt("over budget (%.3f s wall > %.3f s)", wall, budget_s);
    } else if (ok) {
      detail = std::string("solved, takes over at t_h") +
               (warm == "reconnect" ? " (old path reconnected)" : "");
    } else if (term.expired() && detail.empty()) {
      detail = "no plan within the budget";
    }
    if (warm.empty()) warm = "none";
    if (!tried.empty()) detail += "; handovers refused: " + tried;
    commit.accepted = ok;
    ++r.replans;
    ++r.replans_moving;
    r.plan_times_s.push_back(wall);
    moving_failures = ok ? 0 : moving_failures + 1;
    const JointState& x_h = commit.x[static_cast<std::size_t>(h)];
    Event e;
    e.t_s = t, e.kind = "replan", e.detail = detail, e.duration_s = wall, e.ok = ok;
    e.reason = why;
    e.from_state = "moving";  // started while moving; the speed at t_h says how it ends
    e.warm_start = warm;
    e.handover_t_s = t_h;
    // accepted: |qd(t_h)| of the handover; else of the state the path was planned from
    e.handover_speed_rad_s = ok ? x_h.qd.norm() : planned_speed;
    r.events.push_back(std::move(e));
    return true;
  };

  // At rest, about to be hit: straight moves (back along the executed route, ahead along the
  // path, random directions), each time-indexed checked including a hold at its end over the
  // replan budget and the look-ahead; the shortest clear one, else the one hit latest.
  Move escape_move;
  long escape_k0 = 0;
  double escape_until = 0.0;
  bool escape_warned = false;
  auto escape = [&](double t, const JointState& x, double hit_rest, bool padded_start,
                    std::string& why) {
    std::vector<JointVector> targets;
    const double back[] = {0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5};
    {
      double arc = 0;
      std::size_t b = 0;
      for (std::size_t i = trajectory.size(); i-- > 1 && b < std::size(back);) {
        arc += (trajectory[i].q - trajectory[i - 1].q).norm();
        for (; b < std::size(back) && arc >= back[b]; ++b) targets.push_back(trajectory[i - 1].q);
      }
    }
    if (path.size() >= 2) {
      std::size_t best = 0;
      double best_d = kInf, u_best = 0;
      for (std::size_t i = 0; i + 1 < path.size(); ++i) {
        double u = 0;
        const double d = segment_distance(x.q, path[i], path[i + 1], &u);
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
    std::mt19937_64 rng(in.seed * 0x9E3779B97F4A7C15ULL +
                        static_cast<std::uint64_t>(escape_searches++));
    std::normal_distribution<double> normal;
    for (const double radius : {0.15, 0.3, 0.5, 0.8})
      for (int i = 0; i < 16; ++i) {
        JointVector dir(n);
        for (int jj = 0; jj < n; ++jj) dir[jj] = normal(rng);
        targets.push_back(x.q + radius / dir.norm() * dir);
      }
    std::vector<std::pair<double, std::size_t>> order;
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const JointVector& q = targets[i];
      if ((q.array() < limits.lower().array() + 1e-3).any() ||
          (q.array() > limits.upper().array() - 1e-3).any())
        continue;
      if ((q - x.q).cwiseAbs().maxCoeff() < 1e-3) continue;
      order.emplace_back(straight_move_time(q - x.q, limits), i);
    }
    std::sort(order.begin(), order.end());
    const long hold = std::lround(cfg.escape_budget_s / dt);
    double best_hit = hit_rest;
    bool found = false, fallback = false;
    int tried = 0;
    for (const auto& [T, i] : order) {
      // From within the padding: unpadded motion to a target outside it.
      if (padded_start ? (in.static_checker->in_collision(targets[i]) ||
                          !in.exact_checker->motion_valid(x.q, targets[i], 0.5 * res))
                       : !in.static_checker->motion_valid(x.q, targets[i], 0.5 * res))
        continue;
      ++tried;
      Move mv = straight_move(x.q, targets[i], limits, dt, hold);
      TimedMotion mo(res);
      for (std::size_t s = 0; s < mv.q.size(); ++s)
        mo.add(t + static_cast<double>(s) * dt, mv.q[s]);
      const double t_end = t + static_cast<double>(mv.jerk.size()) * dt;
      const double hit =
          in.timed->first_hit(mo.samples(), t, t_end + cfg.replan_budget_s + cfg.lookahead_s);
      if (!std::isfinite(hit)) {
        escape_move = std::move(mv);
        found = true;
        why = fmt("clear: %.3f s move of %.3f rad", T, (targets[i] - x.q).norm());
        break;
      }
      if (hit > best_hit + 0.05) {
        escape_move = std::move(mv);
        best_hit = hit;
        fallback = true;
      }
    }
    if (found) return true;
    if (fallback) {
      why = fmt("no clear escape: the one hit latest (t = %.3f s, at rest hit at %.3f s)", best_hit,
                hit_rest);
      return true;
    }
    why = "no escape among " + std::to_string(tried) + " statically valid moves";
    return false;
  };

  long k = 0;
  for (; k < in.max_steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const JointState x = in.simulator->state();
    if (in.update_scene && !stream_broken && k % check_stride == 0) {
      const auto t0 = Clock::now();
      try {
        if (in.update_scene(t)) {
          event(t, "scene_update", "the static scene changed", since(t0), true);
          if (mode == Mode::kCommitted) {
            // The committed motion and the new plan were checked on the old scene: brake.
            event(t, "blocked", "the static scene changed during a replan from the moving state",
                  since(t0), false);
            last_reason = "the static scene changed";
            mode = Mode::kBraking;
          } else if (mode == Mode::kTracking) {
            std::string bodies;
            const auto j = static_cast<std::size_t>(std::clamp(
                std::lround((t - pred.t0) / dt), 0L, static_cast<long>(pred.x.size()) - 1));
            const double hit = static_hit(t, bodies, j);
            if (std::isfinite(hit)) {
              event(
                  t, "blocked",
                  fmt("the updated scene is in the predicted motion at t = %.3f s: ", hit) + bodies,
                  since(t0), false);
              mode = Mode::kBraking;
              last_reason = "the updated scene is in the predicted motion";
            }
          } else if (mode == Mode::kHolding) {
            mode = Mode::kStopped;  // planned on the old scene: plan again
            next_plan_t = t;
          }
        }
      } catch (const std::exception& e) {
        stream_broken = true;
        stream_error = e.what();
        event(t, "stream_failed", stream_error, since(t0), false);
        if (mode == Mode::kTracking || mode == Mode::kHolding || mode == Mode::kCommitted)
          mode = Mode::kBraking;
      }
    }
    if (stream_broken && mode == Mode::kStopped) break;  // at rest: stop safely
    if (mode == Mode::kStopped && t >= next_plan_t - 1e-12 && planned_once) {
      // Will an obstacle reach the arm where it stands while it replans, or soon after?
      TimedMotion hold(res);
      hold.add(t, x.q);
      double hit =
          in.timed->first_hit(hold.samples(), t, t + cfg.replan_budget_s + cfg.lookahead_s);
      // Within the planner's padding of the static scene (a brake can end there): the planner
      // would call the start invalid, so move away first.
      const bool padded = in.static_checker->in_collision(x.q);
      if (padded) hit = std::min(hit, t + cfg.replan_budget_s);
      if (std::isfinite(hit)) {
        const auto t0 = Clock::now();
        std::string why;
        const bool go = escape(t, x, hit, padded, why);
        event(t, "escape",
              (padded ? std::string("at rest within the static padding: ")
                      : fmt("at rest, contact predicted at t = %.3f s: ", hit)) +
                  why,
              since(t0), go);
        if (go) {
          ++r.escapes;
          escape_k0 = k;
          escape_warned = false;
          escape_until = t + static_cast<double>(escape_move.jerk.size()) * dt +
                         cfg.replan_budget_s + cfg.lookahead_s;
          mode = Mode::kEscaping;
          moved = true;
        }
      }
    }
    if (mode == Mode::kStopped && t >= next_plan_t - 1e-12) {
      // After a failed attempt, every other one sees the obstacles swept over the hold only (the
      // full window can close a narrow passage; the time-indexed checks guard the execution).
      const bool short_window = planned_once && failures % 2 == 1;
      in.watch->set_window(t, t + (planned_once ? cfg.replan_budget_s : 0.0) +
                                  (short_window ? cfg.check_period_s : cfg.lookahead_s));
      const auto t0 = Clock::now();
      const double budget = planned_once ? cfg.replan_budget_s : in.first_plan_budget_s;
      PlanResult p = in.planner->plan({x.q, in.goal, in.plan_checker, in.limits,
                                       in.seed + static_cast<std::uint64_t>(attempts)},
                                      Termination(budget));
      if (p.status == PlanStatus::kInvalidStart && planned_once) {
        // An obstacle will reach the arm where it stands: plan with the shortest window that
        // covers the hold, so the arm can move out of the way (checked before it starts).
        in.watch->set_window(t, t + cfg.replan_budget_s + cfg.check_period_s);
        p = in.planner->plan({x.q, in.goal, in.plan_checker, in.limits,
                              in.seed + static_cast<std::uint64_t>(attempts)},
                             Termination(budget));
        if (p.status == PlanStatus::kSolved) p.message = "dodge (short window)";
      } else if (p.status == PlanStatus::kSolved && short_window) {
        p.message = "short window";
      }
      const double wall = since(t0);
      ++attempts;
      if (planned_once)
        ++r.replans;
      else
        r.first_plan_time_s += wall;
      r.plan_times_s.push_back(wall);
      const bool ok = p.status == PlanStatus::kSolved && p.path.size() >= 2;
      failures = ok ? 0 : failures + 1;
      event(t, planned_once ? "replan" : "plan",
            std::string(to_string(p.status)) + (p.message.empty() ? "" : ": " + p.message), wall,
            ok);
      if (planned_once) {
        Event& e = r.events.back();
        e.reason = last_reason;
        e.from_state = "rest";
        e.warm_start = "planner";
        e.handover_t_s = t + cfg.replan_budget_s;
        e.handover_speed_rad_s = 0.0;
      }
      if (ok) {
        path = std::move(p.path);
        path.front() = x.q;
        start_at = planned_once ? t + cfg.replan_budget_s : t;
        mode = Mode::kHolding;
      } else {
        // The failed attempt used the budget (the arm held meanwhile): retry after it.
        next_plan_t = t + std::max({budget, cfg.retry_period_s, dt});
      }
      planned_once = true;
    }
    if (mode == Mode::kHolding && t >= start_at - 1e-12) {
      try {
        const ControlTask task{x, path, in.limits, dt};
        in.shadow->start(task);
        pred.t0 = t;
        pred.x.assign(1, x);
        pred.sim = x;
        pred.finished = false;
        // The whole predicted motion against the static scene and the robot itself (the
        // controller's deviation from the path's segments can graze what the path avoids).
        const auto t0 = Clock::now();
        extend(static_cast<double>(in.max_steps) * dt);
        std::string bodies;
        const double hit = static_hit(t, bodies);
        if (std::isfinite(hit)) {
          event(t, "rejected",
                fmt("the predicted motion touches the static scene or the robot at t = %.3f s: ",
                    hit) +
                    bodies,
                since(t0), false);
          mode = Mode::kStopped;
          next_plan_t = t;
          // Nothing has moved yet: plan again as the first plan (no hold, the world waits).
          if (!moved && ++first_plan_retries <= 4) planned_once = false;
        } else {
          moved = true;
          in.controller->start(task);
          t_started = t;  // controllers count time from their start()
          mode = Mode::kTracking;
          force_check = true;
          moving_failures = 0;
        }
      } catch (const TaskError& e) {
        event(t, "controller_refused", e.what(), 0.0, false);
        mode = Mode::kStopped;
        next_plan_t = t + cfg.retry_period_s;
      }
    }
    if (mode == Mode::kCommitted && k - commit.k0 == commit.handover) {
      // The handover time t_h: the new plan takes over from exactly the committed state x(t_h).
      const JointState& xh = commit.x[static_cast<std::size_t>(commit.handover)];
      if (commit.accepted) {
        const double jump = max_jump(x, xh);
        Event e;
        e.t_s = t, e.kind = "handover", e.ok = false;
        e.handover_t_s = t;
        e.handover_speed_rad_s = x.qd.norm();
        e.handover_jump = jump;
        e.from_state = "moving";
        if (jump <= 1e-9) {
          try {
            in.controller->start({xh, commit.path, in.limits, dt});
            path = commit.path;
            t_started = t;
            mode = Mode::kTracking;
            force_check = true;
            moved = true;
            ++r.handovers_moving;
            e.ok = true;
            e.detail =
                fmt("the new plan takes over at %.3f rad/s (state jump %.2g)", x.qd.norm(), jump);
          } catch (const TaskError& err) {
            e.detail = std::string("controller refused: ") + err.what();
          }
        } else {
          e.detail = fmt("the arm is not at the committed state (jump %.3g): not taken over", jump);
        }
        r.events.push_back(std::move(e));
      }
      if (mode == Mode::kCommitted) {
        // Not taken over: go on with the committed motion (tracking the old path while it still
        // does, the decision re-checks it), else brake to rest and replan there.
        pred = std::move(commit.old_pred);
        pred.finished = true;  // the shadow now holds another task; the prediction is complete
        if (commit.handover < commit.cont) {
          mode = Mode::kTracking;
          force_check = true;
        } else {
          mode = Mode::kBraking;
        }
      }
    }
    if (mode == Mode::kTracking && (force_check || k % check_stride == 0)) {
      force_check = false;
      std::string why;
      const auto t0 = Clock::now();
      long j = 0;
      double hit_c = kInf;
      const Decision d = decide(t, x, why, j, hit_c);
      const bool go_on =
          d == Decision::kClear || d == Decision::kFallback || d == Decision::kUnclear;
      if ((d == Decision::kFallback || d == Decision::kBrakeClear) && cfg.moving_replan &&
          moving_failures < 3) {
        if (d == Decision::kBrakeClear) event(t, "blocked", why, since(t0), false);
        if (moving_replan(k, t, x, j, hit_c, why, d == Decision::kFallback)) {
          mode = Mode::kCommitted;
          warned = false;
        } else if (d == Decision::kBrakeClear) {
          mode = Mode::kBraking;
          last_reason = why;
        }
      } else if (!go_on) {
        event(t, "blocked", why, since(t0), false);
        mode = Mode::kBraking;
        last_reason = why;
        warned = false;
      } else if (d == Decision::kFallback) {
        warned = false;  // continuing: a clear fallback exists; the next check re-decides
      } else if (!why.empty() && !warned) {
        event(t, "unclear", why, since(t0), false);
        warned = true;
      } else if (why.empty()) {
        warned = false;
      }
    }
    // The committed motion of a moving replan tracks the old path for its first `cont` steps.
    bool controlled =
        mode == Mode::kTracking || (mode == Mode::kCommitted && k - commit.k0 < commit.cont);
    if (controlled) {
      const auto t0 = Clock::now();
      const ControlStatus st = in.controller->step(t - t_started, x, cmd);
      const double step_time = since(t0);
      r.step_times_s.push_back(step_time);
      r.controller_time_s += step_time;
      if (st == ControlStatus::kFinished) {
        trajectory.push_back({t, x.q, x.qd, x.qdd, cmd.jerk_begin});
        r.status = ControlStatus::kFinished;
        event(t, "goal", "reached", 0.0, true);
        break;
      }
      if (st == ControlStatus::kFailed) {
        event(t, "controller_failed", in.controller->message(), 0.0, false);
        mode = Mode::kBraking;
        last_reason = "the controller failed";
        controlled = false;
      }
    }
    if (mode == Mode::kEscaping && k > escape_k0 && k % check_stride == 0) {
      // Re-check the rest of the escape (time-indexed, and the static scene unpadded: a streamed
      // scene may have changed); no longer clear -> brake, unless braking is hit earlier.
      const auto i0 = static_cast<std::size_t>(k - escape_k0);
      if (i0 < escape_move.q.size()) {
        const auto t0 = Clock::now();
        TimedMotion mo(res);
        for (std::size_t s = i0; s < escape_move.q.size(); ++s)
          mo.add(t + static_cast<double>(s - i0) * dt, escape_move.q[s]);
        const double hit = brake_hit(mo, t, escape_until);
        if (std::isfinite(hit)) {
          TimedMotion br(0.5 * res);
          br.add(t, x.q);
          add_brake(x, t, limits, dt, br);
          const double hit_b = brake_hit(br, t, escape_until);
          if (hit_b > hit) {
            event(t, "blocked",
                  fmt("the escape motion is no longer clear (contact at t = %.3f s): braking (",
                      hit) +
                      (std::isfinite(hit_b) ? fmt("hit at t = %.3f s)", hit_b) : "clear)"),
                  since(t0), false);
            last_reason = "the escape motion was no longer clear";
            mode = Mode::kBraking;
          } else if (!escape_warned) {
            event(t, "unclear",
                  fmt("the escape motion is no longer clear (contact at t = %.3f s), braking is "
                      "hit earlier: continuing",
                      hit),
                  since(t0), false);
            escape_warned = true;
          }
        }
      }
    }
    if (mode == Mode::kEscaping) {
      const auto i = static_cast<std::size_t>(k - escape_k0);
      if (i < escape_move.jerk.size()) {
        constant_jerk(x, escape_move.jerk[i], dt, cmd);
      } else {
        brake_command(x, limits, dt, cmd);
        if (at_rest(x)) {
          event(t, "stopped", "escape done, replanning", 0.0, true);
          mode = Mode::kStopped;
          next_plan_t = t;
        }
      }
    } else if (!controlled) {
      brake_command(x, limits, dt, cmd);
      if (mode == Mode::kBraking && at_rest(x)) {
        event(t, "stopped", "at rest, replanning", 0.0, true);
        mode = Mode::kStopped;
        next_plan_t = t;
      }
    }
    trajectory.push_back({t, x.q, x.qd, x.qdd, cmd.jerk_begin});
    in.simulator->step(cmd, dt);
    if (in.record_applied_jerk) trajectory.back().jerk = in.simulator->applied_jerk();
  }
  r.steps = k;
  if (r.status != ControlStatus::kFinished) {
    r.safe_stop =
        mode != Mode::kTracking && mode != Mode::kEscaping && at_rest(in.simulator->state());
    const std::string why =
        stream_broken ? "the scene stream failed: " + stream_error : "no valid plan in time";
    if (r.safe_stop) event(static_cast<double>(k) * dt, "safe_stop", why, 0.0, false);
    r.message = r.safe_stop ? (stream_broken ? "stopped safely: " + why
                                             : "stopped safely: no collision-free plan was found "
                                               "in time")
                            : "the goal was not reached within max_duration_s";
  }
  return r;
}

}  // namespace recede::online
