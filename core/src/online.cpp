#include "online.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <recede/error.hpp>

namespace recede::online {

namespace {
using Clock = std::chrono::steady_clock;
}

SweptChecker::SweptChecker(const CollisionChecker& base, const Scene& scene, double sample_dt_s)
    : scene_(&scene), sample_dt_s_(sample_dt_s) {
  if (!(sample_dt_s > 0)) throw std::invalid_argument("SweptChecker: sample_dt_s must be > 0");
  copies_.push_back(base.clone());
  copies_.front()->set_obstacle_poses(scene.poses_at(0.0));
}

void SweptChecker::set_window(double t0_s, double t1_s) {
  const double span = std::max(0.0, t1_s - t0_s);
  const auto n = static_cast<std::size_t>(std::ceil(span / sample_dt_s_)) + 1;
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

bool at_rest(const JointState& x) {
  return x.qd.cwiseAbs().maxCoeff() < 1e-6 && x.qdd.cwiseAbs().maxCoeff() < 1e-4;
}

double path_length(const Path& p) {
  double l = 0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

// Closest point parameter of q on segment a-b and its distance.
double segment_distance(const JointVector& q, const JointVector& a, const JointVector& b) {
  const JointVector ab = b - a;
  const double l2 = ab.squaredNorm();
  const double u = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (q - (a + u * ab)).norm();
}

}  // namespace

LoopResult run(const LoopInput& in, Trajectory& trajectory) {
  enum class Mode { kStopped, kHolding, kTracking, kBraking };
  const Settings& cfg = in.settings;
  const double dt = in.control_period_s;
  LoopResult r;
  Mode mode = Mode::kStopped;
  double next_plan_t = 0.0, start_at = 0.0, pace = 0.0, t_started = 0.0;
  Path path;
  std::size_t seg = 0;
  int attempts = 0;
  bool planned_once = false;
  const long check_stride = std::max(1L, std::lround(cfg.check_period_s / dt));
  const int n = static_cast<int>(in.start.size());
  Command cmd{JointVector::Zero(n), JointVector::Zero(n), in.start, JointVector::Zero(n),
              JointVector::Zero(n)};
  auto event = [&](double t, std::string kind, std::string detail, double wall, bool ok) {
    r.events.push_back({t, std::move(kind), std::move(detail), wall, ok});
  };
  // Is the rest of the path (as far as the arm gets within twice the look-ahead at its pace)
  // free of the obstacles' positions over [t, t + lookahead]?
  auto remaining_valid = [&](double t, const JointState& x, std::string& why) {
    for (int step = 0; step < 3 && seg + 2 < path.size(); ++step)
      if (segment_distance(x.q, path[seg + 1], path[seg + 2]) <=
          segment_distance(x.q, path[seg], path[seg + 1]))
        ++seg;
    in.watch->set_window(t, t + cfg.lookahead_s);
    const double budget = std::isfinite(pace) ? 2.0 * pace * cfg.lookahead_s + 0.05
                                              : std::numeric_limits<double>::infinity();
    JointVector from = x.q;
    double arc = 0.0;
    for (std::size_t i = seg; i + 1 < path.size(); ++i) {
      JointVector to = path[i + 1];
      const double len = (to - from).norm();
      const bool last = arc + len > budget;
      if (last && len > 0) to = from + (budget - arc) / len * (to - from);
      if (!in.watch->motion_valid(from, to, cfg.check_resolution_rad)) {
        why = "segment " + std::to_string(i) + " blocked within the look-ahead";
        return false;
      }
      if (last) break;
      arc += len;
      from = to;
    }
    return true;
  };

  long k = 0;
  for (; k < in.max_steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const JointState x = in.simulator->state();
    if (mode == Mode::kStopped && t >= next_plan_t - 1e-12) {
      in.watch->set_window(t, t + (planned_once ? cfg.replan_budget_s : 0.0) + cfg.lookahead_s);
      const auto t0 = Clock::now();
      const double budget = planned_once ? cfg.replan_budget_s : in.first_plan_budget_s;
      PlanResult p = in.planner->plan({x.q, in.goal, in.plan_checker, in.limits,
                                       in.seed + static_cast<std::uint64_t>(attempts)},
                                      Termination(budget));
      if (p.status == PlanStatus::kInvalidStart && planned_once) {
        // An obstacle will reach the arm where it stands: plan with the shortest window that
        // covers the hold, so the arm can move out of the way (re-checked every check period).
        in.watch->set_window(t, t + cfg.replan_budget_s + cfg.check_period_s);
        p = in.planner->plan({x.q, in.goal, in.plan_checker, in.limits,
                              in.seed + static_cast<std::uint64_t>(attempts)},
                             Termination(budget));
        if (p.status == PlanStatus::kSolved) p.message = "dodge (short window)";
      }
      const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
      ++attempts;
      if (planned_once)
        ++r.replans;
      else
        r.first_plan_time_s = wall;
      r.plan_times_s.push_back(wall);
      const bool ok = p.status == PlanStatus::kSolved && p.path.size() >= 2;
      event(t, planned_once ? "replan" : "plan",
            std::string(to_string(p.status)) + (p.message.empty() ? "" : ": " + p.message), wall,
            ok);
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
        in.controller->start(ControlTask{x, path, in.limits, dt});
        const auto dur = in.controller->planned_duration_s();
        pace = dur && *dur > 0 ? path_length(path) / *dur : std::numeric_limits<double>::infinity();
        seg = 0;
        t_started = t;  // controllers count time from their start()
        mode = Mode::kTracking;
      } catch (const TaskError& e) {
        event(t, "controller_refused", e.what(), 0.0, false);
        mode = Mode::kStopped;
        next_plan_t = t + cfg.retry_period_s;
      }
    }
    if (mode == Mode::kTracking && k % check_stride == 0) {
      std::string why;
      const auto t0 = Clock::now();
      if (!remaining_valid(t, x, why)) {
        event(t, "blocked", why, std::chrono::duration<double>(Clock::now() - t0).count(), false);
        mode = Mode::kBraking;
      }
    }
    if (mode == Mode::kTracking) {
      const auto t0 = Clock::now();
      const ControlStatus st = in.controller->step(t - t_started, x, cmd);
      const double step_time = std::chrono::duration<double>(Clock::now() - t0).count();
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
      }
    }
    if (mode != Mode::kTracking) {
      brake_command(x, *in.limits, dt, cmd);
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
    r.safe_stop = mode != Mode::kTracking && at_rest(in.simulator->state());
    if (r.safe_stop)
      event(static_cast<double>(k) * dt, "safe_stop", "no valid plan in time", 0.0, false);
    r.message = r.safe_stop ? "stopped safely: no collision-free plan was found in time"
                            : "the goal was not reached within max_duration_s";
  }
  return r;
}

}  // namespace recede::online
