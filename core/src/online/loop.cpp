#include "loop.hpp"

#include <algorithm>
#include <cmath>

#include <recede/error.hpp>

#include "brake.hpp"
#include "common.hpp"

namespace recede::online {

Loop::Loop(const LoopInput& in, Trajectory& trajectory)
    : in_(in),
      cfg_(in.settings),
      dt_(in.control_period_s),
      res_(in.settings.check_resolution_rad),
      check_stride_(check_stride(in)),
      trajectory_(trajectory),
      cmd_{JointVector::Zero(in.start.size()), JointVector::Zero(in.start.size()), in.start,
           JointVector::Zero(in.start.size()), JointVector::Zero(in.start.size())},
      pred_(*in.shadow, in.start, in.control_period_s),
      safety_(in),
      replanner_(in) {}

LoopResult Loop::run() {
  long k = 0;
  for (; k < in_.max_steps; ++k)
    if (!step(k)) break;
  finish(k);
  return std::move(r_);
}

bool Loop::step(long k) {
  const double t = static_cast<double>(k) * dt_;
  const JointState x = in_.simulator->state();
  if (in_.update_scene && !stream_broken_ && k % check_stride_ == 0) update_scene(t);
  if (stream_broken_ && mode_ == Mode::kStopped) return false;  // at rest: stop safely
  if (mode_ == Mode::kStopped) on_stopped(k, t, x);
  if (mode_ == Mode::kHolding && t >= start_at_ - 1e-12) start_tracking(t, x);
  if (mode_ == Mode::kCommitted && k - commit_.k0 == commit_.handover) hand_over(t, x);
  if (mode_ == Mode::kTracking && (force_check_ || k % check_stride_ == 0)) check_tracking(k, t, x);
  // The committed motion of a moving replan tracks the old path for its first `cont` steps.
  bool controlled =
      mode_ == Mode::kTracking || (mode_ == Mode::kCommitted && k - commit_.k0 < commit_.cont);
  if (controlled) {
    const ControlStatus st = step_controller(t, x);
    if (st == ControlStatus::kFinished) return false;
    if (st == ControlStatus::kFailed) controlled = false;
  }
  if (mode_ == Mode::kEscaping && k > escape_.k0 && k % check_stride_ == 0) check_escape(k, t, x);
  if (mode_ == Mode::kEscaping)
    escape_command(k, t, x);
  else if (!controlled)
    brake(t, x);
  trajectory_.push_back({t, x.q, x.qd, x.qdd, cmd_.jerk_begin});
  in_.simulator->step(cmd_, dt_);
  if (in_.record_applied_jerk) trajectory_.back().jerk = in_.simulator->applied_jerk();
  return true;
}

void Loop::event(double t, std::string kind, std::string detail, double wall_s, bool ok) {
  add_event(r_.events, t, std::move(kind), std::move(detail), wall_s, ok);
}

// ---------------------------------------------------------------------------- streamed scenes

void Loop::update_scene(double t) {
  const auto t0 = Clock::now();
  try {
    if (in_.update_scene(t)) on_scene_changed(t, t0);
  } catch (const std::exception& e) {
    stream_broken_ = true;
    stream_error_ = e.what();
    event(t, "stream_failed", stream_error_, since(t0), false);
    if (mode_ == Mode::kTracking || mode_ == Mode::kHolding || mode_ == Mode::kCommitted)
      mode_ = Mode::kBraking;
  }
}

void Loop::on_scene_changed(double t, Clock::time_point t0) {
  event(t, "scene_update", "the static scene changed", since(t0), true);
  if (mode_ == Mode::kCommitted) {
    // The committed motion and the new plan were checked on the old scene: brake.
    event(t, "blocked", "the static scene changed during a replan from the moving state", since(t0),
          false);
    last_reason_ = "the static scene changed";
    mode_ = Mode::kBraking;
  } else if (mode_ == Mode::kTracking) {
    const auto j = static_cast<std::size_t>(pred_.index_at(t));
    const StaticHit hit = first_static_hit(pred_, t, j, *in_.exact_checker, res_, dt_);
    if (std::isfinite(hit.t_s)) {
      event(
          t, "blocked",
          fmt("the updated scene is in the predicted motion at t = %.3f s: ", hit.t_s) + hit.bodies,
          since(t0), false);
      mode_ = Mode::kBraking;
      last_reason_ = "the updated scene is in the predicted motion";
    }
  } else if (mode_ == Mode::kHolding) {
    mode_ = Mode::kStopped;  // planned on the old scene: plan again
    next_plan_t_ = t;
  }
}

// ---------------------------------------------------------------------------- at rest

void Loop::on_stopped(long k, double t, const JointState& x) {
  if (t >= next_plan_t_ - 1e-12 && planned_once_) try_escape(k, t, x);
  if (mode_ == Mode::kStopped && t >= next_plan_t_ - 1e-12) plan_at_rest(t, x);
}

void Loop::try_escape(long k, double t, const JointState& x) {
  // Will an obstacle reach the arm where it stands while it replans, or soon after?
  TimedMotion hold(res_);
  hold.add(t, x.q);
  double hit = in_.timed->first_hit(hold.samples(), t, t + cfg_.replan_budget_s + cfg_.lookahead_s);
  // Within the planner's padding of the static scene (a brake can end there): the planner
  // would call the start invalid, so move away first.
  const bool padded = in_.static_checker->in_collision(x.q);
  if (padded) hit = std::min(hit, t + cfg_.replan_budget_s);
  if (!std::isfinite(hit)) return;
  const auto t0 = Clock::now();
  EscapeSearch found = find_escape(in_, trajectory_, path_, t, x, hit, padded, escape_searches_++);
  event(t, "escape",
        (padded ? std::string("at rest within the static padding: ")
                : fmt("at rest, contact predicted at t = %.3f s: ", hit)) +
            found.why,
        since(t0), found.go);
  if (!found.go) return;
  ++r_.escapes;
  escape_.move = std::move(found.move);
  escape_.k0 = k;
  escape_.warned = false;
  escape_.until_s = t + static_cast<double>(escape_.move.jerk.size()) * dt_ + cfg_.replan_budget_s +
                    cfg_.lookahead_s;
  mode_ = Mode::kEscaping;
  moved_ = true;
}

// The planner from x; an invalid start (an obstacle will reach the arm where it stands) is
// retried with the shortest window that covers the hold, so the arm can move out of the way.
PlanResult Loop::plan_from(double t, const JointState& x, double budget, bool short_window) {
  PlanResult p = in_.planner->plan({x.q, in_.goal, in_.plan_checker, in_.limits,
                                    in_.seed + static_cast<std::uint64_t>(attempts_)},
                                   Termination(budget));
  if (p.status == PlanStatus::kInvalidStart && planned_once_) {
    in_.watch->set_window(t, t + cfg_.replan_budget_s + cfg_.check_period_s);
    p = in_.planner->plan({x.q, in_.goal, in_.plan_checker, in_.limits,
                           in_.seed + static_cast<std::uint64_t>(attempts_)},
                          Termination(budget));
    if (p.status == PlanStatus::kSolved) p.message = "dodge (short window)";
  } else if (p.status == PlanStatus::kSolved && short_window) {
    p.message = "short window";
  }
  return p;
}

void Loop::plan_at_rest(double t, const JointState& x) {
  // After a failed attempt, every other one sees the obstacles swept over the hold only (the
  // full window can close a narrow passage; the time-indexed checks guard the execution).
  const bool short_window = planned_once_ && failures_ % 2 == 1;
  in_.watch->set_window(t, t + (planned_once_ ? cfg_.replan_budget_s : 0.0) +
                               (short_window ? cfg_.check_period_s : cfg_.lookahead_s));
  const auto t0 = Clock::now();
  const double budget = planned_once_ ? cfg_.replan_budget_s : in_.first_plan_budget_s;
  PlanResult p = plan_from(t, x, budget, short_window);
  const double wall = since(t0);
  ++attempts_;
  if (planned_once_)
    ++r_.replans;
  else
    r_.first_plan_time_s += wall;
  r_.plan_times_s.push_back(wall);
  const bool ok = p.status == PlanStatus::kSolved && p.path.size() >= 2;
  failures_ = ok ? 0 : failures_ + 1;
  event(t, planned_once_ ? "replan" : "plan",
        std::string(to_string(p.status)) + (p.message.empty() ? "" : ": " + p.message), wall, ok);
  if (planned_once_) {
    Event& e = r_.events.back();
    e.reason = last_reason_;
    e.from_state = "rest";
    e.warm_start = "planner";
    e.handover_t_s = t + cfg_.replan_budget_s;
    e.handover_speed_rad_s = 0.0;
  }
  if (ok) {
    path_ = std::move(p.path);
    path_.front() = x.q;
    start_at_ = planned_once_ ? t + cfg_.replan_budget_s : t;
    mode_ = Mode::kHolding;
  } else {
    // The failed attempt used the budget (the arm held meanwhile): retry after it.
    next_plan_t_ = t + std::max({budget, cfg_.retry_period_s, dt_});
  }
  planned_once_ = true;
}

// ---------------------------------------------------------------------------- holding a plan

void Loop::start_tracking(double t, const JointState& x) {
  try {
    const ControlTask task{x, path_, in_.limits, dt_};
    in_.shadow->start(task);
    pred_.restart(t, x);
    // The whole predicted motion against the static scene and the robot itself (the
    // controller's deviation from the path's segments can graze what the path avoids).
    const auto t0 = Clock::now();
    pred_.extend(static_cast<double>(in_.max_steps) * dt_);
    const StaticHit hit = first_static_hit(pred_, t, 0, *in_.exact_checker, res_, dt_);
    if (std::isfinite(hit.t_s)) {
      event(t, "rejected",
            fmt("the predicted motion touches the static scene or the robot at t = %.3f s: ",
                hit.t_s) +
                hit.bodies,
            since(t0), false);
      mode_ = Mode::kStopped;
      next_plan_t_ = t;
      // Nothing has moved yet: plan again as the first plan (no hold, the world waits).
      if (!moved_ && ++first_plan_retries_ <= 4) planned_once_ = false;
    } else {
      moved_ = true;
      in_.controller->start(task);
      t_started_ = t;  // controllers count time from their start()
      mode_ = Mode::kTracking;
      force_check_ = true;
      replanner_.reset_failures();
    }
  } catch (const TaskError& e) {
    event(t, "controller_refused", e.what(), 0.0, false);
    mode_ = Mode::kStopped;
    next_plan_t_ = t + cfg_.retry_period_s;
  }
}

// ---------------------------------------------------------------------------- committed motion

void Loop::hand_over(double t, const JointState& x) {
  // The handover time t_h: the new plan takes over from exactly the committed state x(t_h).
  const JointState& xh = commit_.x[static_cast<std::size_t>(commit_.handover)];
  if (commit_.accepted) r_.events.push_back(take_over(t, x, xh));
  if (mode_ != Mode::kCommitted) return;
  // Not taken over: go on with the committed motion (tracking the old path while it still does,
  // the decision re-checks it), else brake to rest and replan there.
  pred_ = std::move(*commit_.old_pred);
  pred_.mark_finished();  // the shadow now holds another task; the prediction is complete
  if (commit_.handover < commit_.cont) {
    mode_ = Mode::kTracking;
    force_check_ = true;
  } else {
    mode_ = Mode::kBraking;
  }
}

Event Loop::take_over(double t, const JointState& x, const JointState& xh) {
  const double jump = max_jump(x, xh);
  Event e;
  e.t_s = t, e.kind = "handover", e.ok = false;
  e.handover_t_s = t;
  e.handover_speed_rad_s = x.qd.norm();
  e.handover_jump = jump;
  e.from_state = "moving";
  if (jump > 1e-9) {
    e.detail = fmt("the arm is not at the committed state (jump %.3g): not taken over", jump);
    return e;
  }
  try {
    in_.controller->start({xh, commit_.path, in_.limits, dt_});
    path_ = commit_.path;
    t_started_ = t;
    mode_ = Mode::kTracking;
    force_check_ = true;
    moved_ = true;
    ++r_.handovers_moving;
    e.ok = true;
    e.detail = fmt("the new plan takes over at %.3f rad/s (state jump %.2g)", x.qd.norm(), jump);
  } catch (const TaskError& err) {
    e.detail = std::string("controller refused: ") + err.what();
  }
  return e;
}

// ---------------------------------------------------------------------------- tracking

void Loop::check_tracking(long k, double t, const JointState& x) {
  force_check_ = false;
  const auto t0 = Clock::now();
  const SafetyDecision d = safety_.decide(pred_, t, x);
  const std::string& why = d.why;
  const bool go_on =
      d.kind == Decision::kClear || d.kind == Decision::kFallback || d.kind == Decision::kUnclear;
  if ((d.kind == Decision::kFallback || d.kind == Decision::kBrakeClear) && cfg_.moving_replan &&
      replanner_.failures() < 3) {
    if (d.kind == Decision::kBrakeClear) event(t, "blocked", why, since(t0), false);
    if (replanner_.replan(k, t, x, d, path_, pred_, commit_, attempts_, r_)) {
      last_reason_ = why;
      mode_ = Mode::kCommitted;
      warned_ = false;
    } else if (d.kind == Decision::kBrakeClear) {
      mode_ = Mode::kBraking;
      last_reason_ = why;
    }
  } else if (!go_on) {
    event(t, "blocked", why, since(t0), false);
    mode_ = Mode::kBraking;
    last_reason_ = why;
    warned_ = false;
  } else if (d.kind == Decision::kFallback) {
    warned_ = false;  // continuing: a clear fallback exists; the next check re-decides
  } else if (!why.empty() && !warned_) {
    event(t, "unclear", why, since(t0), false);
    warned_ = true;
  } else if (why.empty()) {
    warned_ = false;
  }
}

ControlStatus Loop::step_controller(double t, const JointState& x) {
  const auto t0 = Clock::now();
  const ControlStatus st = in_.controller->step(t - t_started_, x, cmd_);
  const double step_time = since(t0);
  r_.step_times_s.push_back(step_time);
  r_.controller_time_s += step_time;
  if (st == ControlStatus::kFinished) {
    trajectory_.push_back({t, x.q, x.qd, x.qdd, cmd_.jerk_begin});
    r_.status = ControlStatus::kFinished;
    event(t, "goal", "reached", 0.0, true);
  } else if (st == ControlStatus::kFailed) {
    event(t, "controller_failed", in_.controller->message(), 0.0, false);
    mode_ = Mode::kBraking;
    last_reason_ = "the controller failed";
  }
  return st;
}

// ---------------------------------------------------------------------------- escaping

void Loop::check_escape(long k, double t, const JointState& x) {
  const auto t0 = Clock::now();
  const EscapeCheck c = recheck_escape(in_, safety_, escape_, k, t, x);
  if (c.kind == EscapeCheck::Kind::kBrake) {
    event(t, "blocked", c.detail, since(t0), false);
    last_reason_ = "the escape motion was no longer clear";
    mode_ = Mode::kBraking;
  } else if (c.kind == EscapeCheck::Kind::kContinue && !escape_.warned) {
    event(t, "unclear", c.detail, since(t0), false);
    escape_.warned = true;
  }
}

void Loop::escape_command(long k, double t, const JointState& x) {
  const auto i = static_cast<std::size_t>(k - escape_.k0);
  if (i < escape_.move.jerk.size()) {
    constant_jerk(x, escape_.move.jerk[i], dt_, cmd_);
    return;
  }
  brake_command(x, *in_.limits, dt_, cmd_);
  if (at_rest(x)) {
    event(t, "stopped", "escape done, replanning", 0.0, true);
    mode_ = Mode::kStopped;
    next_plan_t_ = t;
  }
}

// ---------------------------------------------------------------------------- braking, the end

void Loop::brake(double t, const JointState& x) {
  brake_command(x, *in_.limits, dt_, cmd_);
  if (mode_ == Mode::kBraking && at_rest(x)) {
    event(t, "stopped", "at rest, replanning", 0.0, true);
    mode_ = Mode::kStopped;
    next_plan_t_ = t;
  }
}

void Loop::finish(long k) {
  r_.steps = k;
  if (r_.status == ControlStatus::kFinished) return;
  r_.safe_stop =
      mode_ != Mode::kTracking && mode_ != Mode::kEscaping && at_rest(in_.simulator->state());
  const std::string why =
      stream_broken_ ? "the scene stream failed: " + stream_error_ : "no valid plan in time";
  if (r_.safe_stop) event(static_cast<double>(k) * dt_, "safe_stop", why, 0.0, false);
  r_.message = r_.safe_stop ? (stream_broken_ ? "stopped safely: " + why
                                              : "stopped safely: no collision-free plan was found "
                                                "in time")
                            : "the goal was not reached within max_duration_s";
}

}  // namespace recede::online
