// A run on a static scene: plan, check the controller's predicted motion (preflight), execute on
// the simulator, conclude.
#include <algorithm>
#include <chrono>
#include <optional>
#include <sstream>
#include <string>

#include <recede/registry.hpp>

#include "../preflight.hpp"
#include "metrics.hpp"
#include "run.hpp"

namespace recede::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

/// The planning problem and its latest plan.
struct Planning {
  PlanningProblem problem;
  PlanResult plan;
  double planning_time_s = 0.0;  ///< over every plan
};

/// Plans with problem.seed; returns an error message when the plan cannot be executed.
std::optional<std::string> make_plan(Run& run, Planning& p) {
  const Setup& s = run.setup;
  const auto t_plan = Clock::now();
  p.plan = run.plugins.planner->plan(p.problem, Termination(s.planning_time_s));
  p.planning_time_s += std::chrono::duration<double>(Clock::now() - t_plan).count();
  const PlanResult& plan = p.plan;
  nlohmann::json& m = run.metrics;
  m["planning_time_s"] = p.planning_time_s;
  m["plan"] = plan_metrics(plan);
  if (plan.status != PlanStatus::kSolved)
    return std::string("planner '") + s.planner.plugin + "' returned " + to_string(plan.status) +
           (plan.message.empty() ? "" : ": " + plan.message);
  if (plan.path.size() < 2 || (plan.path.front() - s.start).cwiseAbs().maxCoeff() > 1e-9 ||
      (plan.path.back() - s.goal).cwiseAbs().maxCoeff() > 1e-9)
    return "planner '" + s.planner.plugin +
           "' returned a path that does not start at the start and end at the goal";
  double path_length = 0;
  for (std::size_t i = 1; i < plan.path.size(); ++i)
    path_length += (plan.path[i] - plan.path[i - 1]).norm();
  m["plan"]["path_length_rad"] = path_length;
  return std::nullopt;
}

/// Preflight (docs/architecture.md): a second controller instance rolled out on the triple
/// integrator, its motion checked against the scene without the planner's padding at the
/// validator's resolution. A predicted collision means a new plan (new seed), never execution.
/// Returns an error message when no plan is left to execute.
std::optional<std::string> preflight(Run& run, Planning& p) {
  const Setup& s = run.setup;
  Registry& registry = Registry::instance();
  const auto t_pre = Clock::now();
  auto exact = registry.create<CollisionChecker>(
      Kind::kCollision, s.collision.plugin,
      exact_collision_params(s, registry.schema(Kind::kCollision, s.collision.plugin)),
      run.context);
  auto shadow = registry.create<Controller>(Kind::kController, s.controller.plugin,
                                            s.controller.params, run.context);
  const long max_steps = max_control_steps(s);
  nlohmann::json rejected = nlohmann::json::array();
  auto record = [&] {
    run.metrics["preflight"] = {
        {"rejected_plans", rejected},
        {"time_s", std::chrono::duration<double>(Clock::now() - t_pre).count()}};
  };
  for (int attempt = 0;; ++attempt) {
    const ControlTask pre{JointState::at_rest(s.start), p.plan.path, &s.robot->limits(),
                          s.execution.control_period_s};
    preflight::Hit hit;
    try {
      hit = preflight::check_predicted_motion(*shadow, pre, *exact, s.validation.resolution_rad,
                                              max_steps);
    } catch (const TaskError&) {
      break;  // the executing controller refuses the same task, with the reason
    }
    if (!hit.collides) break;
    rejected.push_back({{"seed", p.problem.seed}, {"t_s", hit.t_s}, {"bodies", hit.bodies}});
    record();
    if (attempt >= s.execution.preflight_replans) {
      std::ostringstream msg;
      msg << "not executed: the controller's predicted motion collides for every one of "
          << attempt + 1 << " plan(s) (first at t=" << rejected.front()["t_s"].get<double>()
          << " s, " << hit.bodies << "); see execution.preflight_replans";
      return msg.str();
    }
    p.problem.seed = s.seed + static_cast<std::uint64_t>(attempt) + 1;
    run.plugins.planner->clear();
    if (auto error = make_plan(run, p)) return *error + " (re-plan after preflight)";
  }
  record();
  return std::nullopt;
}

/// Control + simulate along `path`, then conclude.
RunOutcome execute(Run& run, const Path& path) {
  const Setup& s = run.setup;
  Controller& controller = *run.plugins.controller;
  Simulator& simulator = *run.plugins.simulator;
  const ControlTask task{JointState::at_rest(s.start), path, &s.robot->limits(),
                         s.execution.control_period_s};
  const auto t_ctrl0 = Clock::now();
  try {
    controller.start(task);
  } catch (const TaskError& e) {
    run.metrics["controller_time_s"] =
        std::chrono::duration<double>(Clock::now() - t_ctrl0).count();
    return finish(
        run, false,
        std::string("controller '") + s.controller.plugin + "' refused the task: " + e.what());
  }
  Execution e;
  e.controller_time_s = std::chrono::duration<double>(Clock::now() - t_ctrl0).count();
  simulator.reset(task.start, 0.0);
  Command cmd = Command::hold(s.start);
  e.max_steps = max_control_steps(s);
  e.step_times.reserve(static_cast<std::size_t>(std::min<long>(e.max_steps, 1000000)));
  for (; e.steps < e.max_steps; ++e.steps) {
    const double t = static_cast<double>(e.steps) * s.execution.control_period_s;
    const JointState& x = simulator.state();
    const auto t0 = Clock::now();
    e.status = controller.step(t, x, cmd);
    const double dt_step = std::chrono::duration<double>(Clock::now() - t0).count();
    e.step_times.push_back(dt_step);
    e.controller_time_s += dt_step;
    run.trajectory.push_back({t, x.q, x.qd, x.qdd, cmd.jerk_begin});
    if (e.status != ControlStatus::kRunning) break;
    simulator.step(cmd, s.execution.control_period_s);
    // A dynamic simulator's jerk is what the arm did (finite difference), not what was asked.
    if (run.plugins.dynamic_sim) run.trajectory.back().jerk = simulator.applied_jerk();
  }
  return conclude(run, e);
}

}  // namespace

RunOutcome run_static(Run& run) {
  const Setup& s = run.setup;
  Planning p{{s.start, s.goal, run.plugins.checker.get(), &s.robot->limits(), s.seed}, {}, 0.0};
  if (auto error = make_plan(run, p)) return finish(run, false, *error);
  if (s.execution.preflight_check)
    if (auto error = preflight(run, p)) return finish(run, false, *error);
  return execute(run, p.plan.path);
}

}  // namespace recede::pipeline
