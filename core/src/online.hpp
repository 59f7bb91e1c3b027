#pragma once
// Internal to the core: the online loop for scenes with moving obstacles (see docs/online.md).
// Times are simulated seconds since the start of execution; obstacles follow Scene::poses_at(t).
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <recede/collision.hpp>
#include <recede/controller.hpp>
#include <recede/joint_limits.hpp>
#include <recede/planner.hpp>
#include <recede/scene.hpp>
#include <recede/simulator.hpp>
#include <recede/trajectory.hpp>

namespace recede::online {

struct Settings {
  double lookahead_s = 0.5;            ///< the remaining path is checked against [t, t + this]
  double check_period_s = 0.01;        ///< how often [s]
  double check_resolution_rad = 0.01;  ///< joint-space resolution of those checks
  double replan_budget_s = 0.3;        ///< time limit of each replan; the arm holds meanwhile
  double retry_period_s = 0.1;         ///< after a failed replan, wait this long before the next
  double safety_margin_m = 0.02;       ///< added to the planning backend's padding_m online
  std::string stop_policy = "brake";   ///< the only policy: brake to rest, then replan
  /// Timing uncertainty of the time-indexed checks: an arm sample predicted at t + tau is checked
  /// against the obstacles over [t + tau - e, t + tau + e], e = timing_margin * tau [s/s].
  double timing_margin = 0.05;
  double escape_budget_s = 0.05;  ///< the search for an escape motion; the arm holds meanwhile
  /// When the predicted rest of the motion becomes invalid while a clear fallback exists, plan
  /// from the state x(t + replan_budget_s) of that committed fallback (hand over while moving)
  /// instead of braking to rest first.
  bool moving_replan = true;
  /// Budget of a replan from the moving state (t_h = t + this); 0 = replan_budget_s. A shorter
  /// budget than the at-rest replan's lets the arm still move at t_h with a look-ahead of ~1 s.
  double moving_replan_budget_s = 0.0;
  double moving_budget_s() const {
    return moving_replan_budget_s > 0 ? moving_replan_budget_s : replan_budget_s;
  }
};

/// Copies of a checker with the obstacles at their poses at sample times over a window
/// [t0, t1]; a configuration collides when any copy says so. Sample spacing is at most
/// `sample_dt_s`, so with obstacle speed v a margin of v * sample_dt_s / 2 covers the gaps.
class SweptChecker final : public CollisionChecker {
 public:
  SweptChecker(const CollisionChecker& base, const Scene& scene, double sample_dt_s);
  void set_window(double t0_s, double t1_s);
  std::unique_ptr<CollisionChecker> clone() const override;
  std::string body_name(int body) const override;

 private:
  bool do_in_collision(const JointVector& q) override;
  DistanceResult do_distance(const JointVector& q) override;
  void add_copy(std::unique_ptr<CollisionChecker> copy);
  const Scene* scene_;
  double sample_dt_s_;
  std::vector<std::unique_ptr<CollisionChecker>> copies_;
  std::vector<MovingObstacles*> moving_;  // copies_[i]'s MovingObstacles feature
  std::size_t active_ = 1;
};

/// A configuration at a time [s] (a sample of a predicted motion).
struct TimedConfig {
  double t_s = 0.0;
  JointVector q;
};

/// Samples of a motion in increasing time, thinned so that no joint moves more than
/// `resolution_rad` between consecutive kept samples (first and last always kept).
class TimedMotion {
 public:
  explicit TimedMotion(double resolution_rad) : resolution_rad_(resolution_rad) {}
  void add(double t_s, const JointVector& q);
  /// The kept samples (the motion holds the last one afterwards).
  const std::vector<TimedConfig>& samples();
  bool empty() const { return kept_.empty() && !has_pending_; }

 private:
  double resolution_rad_;
  std::vector<TimedConfig> kept_;
  TimedConfig pending_;
  bool has_pending_ = false;
};

/// Time-indexed check against the moving obstacles: each sample of a motion is checked against
/// the obstacles only over the time the arm is predicted to be there (half-way to its neighbour
/// samples, widened by the timing margin), with the obstacle poses of a fixed time grid of
/// spacing `grid_dt_s` (the base checker's padding must cover an obstacle's motion over
/// grid_dt_s / 2, as for SweptChecker).
class TimedChecker {
 public:
  TimedChecker(const CollisionChecker& base, const Scene& scene, double grid_dt_s,
               double timing_margin);
  /// Earliest predicted contact of `motion` (holding its last sample until until_s) with the
  /// obstacles over [now_s, until_s] (the time of the arm sample), +infinity when clear.
  /// Samples before now_s are ignored.
  double first_hit(const std::vector<TimedConfig>& motion, double now_s, double until_s);
  double grid_dt_s() const { return grid_dt_s_; }
  std::uint64_t checks() const { return checker_->checks(); }

 private:
  std::unique_ptr<CollisionChecker> checker_;
  MovingObstacles* moving_;  // checker_'s feature
  const Scene* scene_;
  double grid_dt_s_, timing_margin_;
  std::vector<std::pair<long, std::size_t>> pairs_;  // scratch: (grid index, sample index)
  std::vector<std::pair<double, double>> spans_;     // scratch: when the arm is at each sample
};

/// Forwards to a checker that can be replaced during a run (a streamed scene changed); pointers
/// to this object stay valid. clone() clones the current checker.
class SwappableChecker final : public CollisionChecker {
 public:
  explicit SwappableChecker(PluginPtr<CollisionChecker> inner) : inner_(std::move(inner)) {}
  void reset(PluginPtr<CollisionChecker> inner) { inner_ = std::move(inner); }
  CollisionChecker& inner() { return *inner_; }
  std::unique_ptr<CollisionChecker> clone() const override { return inner_->clone(); }
  std::string body_name(int body) const override { return inner_->body_name(body); }

 private:
  bool do_in_collision(const JointVector& q) override { return inner_->in_collision(q); }
  DistanceResult do_distance(const JointVector& q) override { return inner_->distance(q); }
  bool do_motion_valid(const JointVector& q0, const JointVector& q1,
                       double resolution_rad) override {
    const std::uint64_t before = inner_->checks();
    const bool valid = inner_->motion_valid(q0, q1, resolution_rad);
    add_checks(inner_->checks() - before);
    return valid;
  }
  PluginPtr<CollisionChecker> inner_;
};

/// Static scene + moving obstacles: collides when either part does. The planner sees this.
class CombinedChecker final : public CollisionChecker {
 public:
  CombinedChecker(std::unique_ptr<CollisionChecker> static_part, SweptChecker& moving)
      : static_(std::move(static_part)), moving_(&moving) {}
  std::unique_ptr<CollisionChecker> clone() const override;
  std::string body_name(int body) const override { return static_->body_name(body); }

 private:
  bool do_in_collision(const JointVector& q) override;
  DistanceResult do_distance(const JointVector& q) override;
  std::unique_ptr<CollisionChecker> static_;
  SweptChecker* moving_;                          // not owned (the loop moves its window)
  std::unique_ptr<CollisionChecker> own_moving_;  // clones own their copy
};

/// One recorded event of the online loop.
struct Event {
  double t_s = 0.0;
  std::string kind;         ///< plan, replan, handover, blocked, stopped, escape, safe_stop, ...
  std::string detail;       ///< result
  double duration_s = 0.0;  ///< wall time of a plan/replan
  bool ok = true;
  // Replans only (empty / NaN otherwise):
  std::string reason;  ///< why the replan started
  /// "moving": started while the arm moved, planned from the committed motion's x(t_h) (which
  /// may be at rest: see handover_speed_rad_s); "rest": braked to rest first
  std::string from_state;
  std::string warm_start;  ///< "reconnect" (old path reconnected + shortcut) or "planner"
  double handover_t_s = std::numeric_limits<double>::quiet_NaN();  ///< when the plan takes over
  double handover_speed_rad_s = std::numeric_limits<double>::quiet_NaN();  ///< |qd(t_h)|
  /// handover events: max |x - x(t_h)| over q, qd, qdd between the arm and the state the new
  /// controller was started from (0 = exactly continuous)
  double handover_jump = std::numeric_limits<double>::quiet_NaN();
};

struct LoopInput {
  Planner* planner = nullptr;
  Controller* controller = nullptr;
  Simulator* simulator = nullptr;
  /// A second instance of the controller, rolled out on the triple integrator to predict where
  /// the arm will be and when (required).
  Controller* shadow = nullptr;
  CollisionChecker* plan_checker = nullptr;    ///< static scene + `watch` (what the planner sees)
  CollisionChecker* static_checker = nullptr;  ///< static scene + self-collision only
  CollisionChecker* exact_checker = nullptr;   ///< the same without padding (predicted motions)
  SweptChecker* watch = nullptr;  ///< the moving obstacles (+ safety margin) over a time window
  TimedChecker* timed = nullptr;  ///< the moving obstacles (+ safety margin), time-indexed
  /// Streamed scenes (SceneUpdates): called every check period; true when the static scene
  /// changed (the checkers above were updated in place); throws when the stream broke.
  std::function<bool(double t_s)> update_scene;
  const JointLimits* limits = nullptr;
  JointVector start, goal;
  double control_period_s = 1e-3;
  long max_steps = 0;
  std::uint64_t seed = 0;
  bool record_applied_jerk = false;   ///< dynamic simulators: record the simulated jerk
  double first_plan_budget_s = 10.0;  ///< the planner's time_limit_s (before execution starts)
  Settings settings;
};

struct LoopResult {
  ControlStatus status = ControlStatus::kRunning;
  long steps = 0;
  std::vector<double> step_times_s;
  double controller_time_s = 0.0;
  std::vector<Event> events;
  int replans = 0;           ///< plans after the first
  int escapes = 0;           ///< escape motions executed (the rest pose was about to be hit)
  int replans_moving = 0;    ///< replans from the moving state (attempted)
  int handovers_moving = 0;  ///< of which taken over at t_h
  std::vector<double> plan_times_s;
  bool safe_stop = false;  ///< ended at rest without a valid plan
  double first_plan_time_s = 0.0;
  std::string message;
};

/// Plans, tracks, checks every check_period_s (time-indexed) whether continuing, or continuing
/// a little and then braking, stays clear; else brakes; at rest, escapes when the rest pose is
/// about to be hit, replans; appends every control period's sample to `trajectory`.
LoopResult run(const LoopInput& in, Trajectory& trajectory);

/// A jerk command that brings every joint to rest as fast as the jerk and acceleration limits
/// allow (deadbeat on v + a|a|/(2J) = 0), with an exact two-step finish.
void brake_command(const JointState& x, const JointLimits& limits, double dt_s, Command& out);

}  // namespace recede::online
