// A run with moving obstacles or a streamed scene: the checkers the online loop
// (core/src/online.cpp, docs/online.md) needs, the loop, its metrics, the conclusion.
#include <algorithm>
#include <deque>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include <recede/params.hpp>
#include <recede/registry.hpp>

#include "../online.hpp"
#include "metrics.hpp"
#include "run.hpp"

namespace recede::pipeline {

namespace {

/// The scene's moving and static obstacles, in scene order.
struct SceneParts {
  std::vector<Obstacle> moving, fixed;
};

SceneParts split_scene(const Scene& scene) {
  SceneParts parts;
  for (const auto& o : scene.obstacles())
    (o.motion.type != ObstacleMotion::Type::kStatic ? parts.moving : parts.fixed).push_back(o);
  return parts;
}

/// The planning backend's parameters for watching the moving obstacles alone: no self-collision,
/// padding_m + online.safety_margin_m.
ConfigNode watch_params(const Run& run, const ParamSchema& schema) {
  const Setup& s = run.setup;
  ConfigNode params = s.collision.params;
  bool has_padding = false;
  for (const auto& spec : schema.specs()) {
    has_padding = has_padding || spec.name == "padding_m";
    if (spec.name == "self_collision")
      params.set("self_collision", ConfigNode::make_scalar("false", {}, ""));
  }
  if (s.online.safety_margin_m > 0) {
    if (!has_padding)
      throw PluginError(
          "online.safety_margin_m needs a 'padding_m' parameter in collision "
          "plugin '" +
              s.collision.plugin + "' (set safety_margin_m: 0 to run without)",
          s.collision.plugin);
    const Params p = validate_params(schema, s.collision.params, s.collision.plugin);
    std::ostringstream v;
    v.precision(17);
    v << p.get_real("padding_m") + s.online.safety_margin_m;
    params.set("padding_m",
               ConfigNode::make_scalar(v.str(), run.config.mark(), "online.safety_margin_m"));
  }
  return params;
}

double max_speed_m_s(const std::vector<Obstacle>& obstacles) {
  double vmax = 0;
  for (const auto& o : obstacles) vmax = std::max(vmax, o.max_speed_m_s());
  return vmax;
}

/// The online loop's checkers. Static obstacles and self-collision: the planning backend as
/// configured (checked once per query). Moving obstacles: the same backend over them alone, with
/// padding_m + safety_margin_m, at sample times over a window (online::SweptChecker). Not
/// movable: the checkers refer to the scenes and to each other.
class OnlineCheckers {
 public:
  explicit OnlineCheckers(Run& run)
      : run_(run),
        schema_(Registry::instance().schema(Kind::kCollision, run.setup.collision.plugin)),
        parts_(split_scene(run.setup.scene)),
        moving_scene_(parts_.moving),
        static_scene_(parts_.fixed),
        moving_context_(*run.setup.robot, moving_scene_, run.setup.seed, run.logger),
        static_context_(*run.setup.robot, static_scene_, run.setup.seed, run.logger),
        watch_checker_(create(watch_params(run, schema_), moving_context_)),
        sample_dt_s_(obstacle_sample_dt(run.setup.online, max_speed_m_s(parts_.moving))),
        watch_(*watch_checker_, moving_scene_, sample_dt_s_),
        timed_(*watch_checker_, moving_scene_, sample_dt_s_, run.setup.online.timing_margin),
        // A second controller instance predicts the arm's motion (on the triple integrator).
        shadow_(Registry::instance().create<Controller>(Kind::kController,
                                                        run.setup.controller.plugin,
                                                        run.setup.controller.params, run.context)),
        static_checker_(create(run.setup.collision.params, static_context_)),
        plan_checker_(combined()),
        // The controller's predicted motion is checked as the validator would check it.
        exact_params_(exact_collision_params(run.setup, schema_)),
        exact_checker_(create(exact_params_, static_context_)) {}
  OnlineCheckers(const OnlineCheckers&) = delete;
  OnlineCheckers& operator=(const OnlineCheckers&) = delete;

  double sample_dt_s() const { return sample_dt_s_; }

  /// The checkers and the shadow controller into the loop's input.
  void wire(online::LoopInput& in) {
    in.shadow = shadow_.get();
    in.plan_checker = &plan_checker_;
    in.static_checker = &static_checker_;
    in.exact_checker = &exact_checker_;
    in.watch = &watch_;
    in.timed = &timed_;
  }

  /// A streamed scene at time t: when it changed, its scene replaces the static part (the moving
  /// obstacles stay the scene file's) in the checkers, and a validator over it from t on.
  bool update_scene(double t);

 private:
  PluginPtr<CollisionChecker> create(const ConfigNode& params, Context& context) const {
    return Registry::instance().create<CollisionChecker>(
        Kind::kCollision, run_.setup.collision.plugin, params, context);
  }
  /// What the planner sees: the static checker and the moving obstacles' watch.
  PluginPtr<CollisionChecker> combined() {
    return PluginPtr<CollisionChecker>(
        std::make_unique<online::CombinedChecker>(static_checker_.inner().clone(), watch_),
        watch_checker_.library(), "combined");
  }

  Run& run_;
  ParamSchema schema_;
  SceneParts parts_;
  Scene moving_scene_, static_scene_;
  RunContext moving_context_, static_context_;
  PluginPtr<CollisionChecker> watch_checker_;
  double sample_dt_s_;
  online::SweptChecker watch_;
  online::TimedChecker timed_;
  PluginPtr<Controller> shadow_;
  // Swappable: a streamed scene replaces them when it changes (pointers stay valid).
  online::SwappableChecker static_checker_, plan_checker_;
  ConfigNode exact_params_;
  online::SwappableChecker exact_checker_;
  std::deque<Scene> stream_scenes_;  // the contexts below refer to them
  std::deque<RunContext> stream_contexts_;
};

bool OnlineCheckers::update_scene(double t) {
  const Setup& s = run_.setup;
  std::optional<Scene> next = run_.stream->update(t);  // TaskError when the stream broke
  if (!next) return false;
  stream_scenes_.push_back(std::move(*next));
  const Scene& fixed_now = stream_scenes_.back();
  RunContext& ctx = stream_contexts_.emplace_back(*s.robot, fixed_now, s.seed, run_.logger);
  static_checker_.reset(create(s.collision.params, ctx));
  exact_checker_.reset(create(exact_params_, ctx));
  plan_checker_.reset(combined());
  Scene with_moving = fixed_now;
  for (const auto& o : parts_.moving) with_moving.add(o);
  stream_scenes_.push_back(std::move(with_moving));
  RunContext& vctx =
      stream_contexts_.emplace_back(*s.robot, stream_scenes_.back(), s.seed, run_.logger);
  run_.stream_validators.push_back(
      {t,
       Registry::instance().create<CollisionChecker>(
           Kind::kCollision, s.validation_collision.plugin, s.validation_collision.params, vctx),
       &stream_scenes_.back()});
  return true;
}

/// The loop's input: the run's instances, its task and settings.
online::LoopInput loop_input(Run& run, OnlineCheckers& checkers) {
  const Setup& s = run.setup;
  online::LoopInput in;
  in.planner = run.plugins.planner.get();
  in.controller = run.plugins.controller.get();
  in.simulator = run.plugins.simulator.get();
  checkers.wire(in);
  if (run.stream) in.update_scene = [&checkers](double t) { return checkers.update_scene(t); };
  in.limits = &s.robot->limits();
  in.start = s.start;
  in.goal = s.goal;
  in.control_period_s = s.execution.control_period_s;
  in.max_steps = max_control_steps(s);
  in.seed = s.seed;
  in.first_plan_budget_s = s.planning_time_s;
  in.record_applied_jerk = run.plugins.dynamic_sim;
  in.settings = s.online;
  return in;
}

}  // namespace

RunOutcome run_online(Run& run) {
  const Setup& s = run.setup;
  OnlineCheckers checkers(run);
  if (run.stream) {  // the validator checks the scene file's scene until the stream changes it
    run.stream_validators.push_back({0.0, std::move(run.plugins.validator), &s.scene});
    const PluginPtr<CollisionChecker>& first = run.stream_validators.front().checker;
    run.plugins.validator = first.adopt(first->clone());
  }
  run.plugins.simulator->reset(JointState::at_rest(s.start), 0.0);
  const online::LoopInput in = loop_input(run, checkers);
  online::LoopResult lr = online::run(in, run.trajectory);
  run.metrics["planning_time_s"] = lr.first_plan_time_s;
  run.metrics["online"] = online_metrics(lr, s.online, checkers.sample_dt_s());
  run.events_csv = online_events_csv(lr.events);
  Execution e;
  e.status = lr.status;
  e.steps = lr.steps;
  e.max_steps = in.max_steps;
  e.step_times = std::move(lr.step_times_s);
  e.controller_time_s = lr.controller_time_s;
  e.running_message = lr.message;
  return conclude(run, e);
}

}  // namespace recede::pipeline
