#pragma once
// Internal to the core: the online loop for scenes with moving obstacles (see docs/online.md).
// Times are simulated seconds since the start of execution; obstacles follow Scene::poses_at(t).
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
};

/// Copies of a checker with the obstacles at their poses at sample times over a window
/// [t0, t1]; a configuration collides when any copy says so. Sample spacing is at most
/// `sample_dt_s`, so with obstacle speed v a margin of v * sample_dt_s / 2 covers the gaps.
class SweptChecker final : public CollisionChecker {
 public:
  SweptChecker(const CollisionChecker& base, const Scene& scene, double sample_dt_s);
  void set_window(double t0_s, double t1_s);
  bool in_collision(const JointVector& q) override;
  DistanceResult distance(const JointVector& q) override;
  std::unique_ptr<CollisionChecker> clone() const override;
  std::string body_name(int body) const override;

 private:
  const Scene* scene_;
  double sample_dt_s_;
  std::vector<std::unique_ptr<CollisionChecker>> copies_;
  std::size_t active_ = 1;
};

/// Static scene + moving obstacles: collides when either part does. The planner sees this.
class CombinedChecker final : public CollisionChecker {
 public:
  CombinedChecker(std::unique_ptr<CollisionChecker> static_part, SweptChecker& moving)
      : static_(std::move(static_part)), moving_(&moving) {}
  bool in_collision(const JointVector& q) override;
  DistanceResult distance(const JointVector& q) override;
  std::unique_ptr<CollisionChecker> clone() const override;
  std::string body_name(int body) const override { return static_->body_name(body); }

 private:
  std::unique_ptr<CollisionChecker> static_;
  SweptChecker* moving_;                          // not owned (the loop moves its window)
  std::unique_ptr<CollisionChecker> own_moving_;  // clones own their copy
};

/// One recorded event of the online loop.
struct Event {
  double t_s = 0.0;
  std::string kind;         ///< plan, blocked, stopped, controller_failed, safe_stop
  std::string detail;       ///< reason / result
  double duration_s = 0.0;  ///< wall time of a plan/replan
  bool ok = true;
};

struct LoopInput {
  Planner* planner = nullptr;
  Controller* controller = nullptr;
  Simulator* simulator = nullptr;
  CollisionChecker* plan_checker = nullptr;  ///< static scene + `watch` (what the planner sees)
  SweptChecker* watch = nullptr;  ///< the moving obstacles (+ safety margin) over a time window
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
  int replans = 0;  ///< plans after the first
  std::vector<double> plan_times_s;
  bool safe_stop = false;  ///< ended at rest without a valid plan
  double first_plan_time_s = 0.0;
  std::string message;
};

/// Plans, tracks, re-checks every check_period_s, brakes and replans; appends every control
/// period's sample to `trajectory`.
LoopResult run(const LoopInput& in, Trajectory& trajectory);

/// A jerk command that brings every joint to rest as fast as the jerk and acceleration limits
/// allow (deadbeat on v + a|a|/(2J) = 0), with an exact two-step finish.
void brake_command(const JointState& x, const JointLimits& limits, double dt_s, Command& out);

}  // namespace recede::online
