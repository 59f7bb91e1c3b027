// The end of a run: settling, the independent validation of what was executed, the verdict.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include <recede/registry.hpp>
#include <recede/validator.hpp>

#include "metrics.hpp"
#include "outputs.hpp"
#include "run.hpp"

namespace recede::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

/// A streamed scene: each part of the trajectory against the scene of its time.
ValidationReport validate_streamed(const Trajectory& trajectory, const JointLimits& limits,
                                   std::vector<StreamValidator>& validators,
                                   const ValidationOptions& vo, bool dynamic) {
  ValidationReport report;
  report.min_clearance_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < validators.size(); ++i) {
    const double t0 = validators[i].t_s;
    const double t1 =
        i + 1 < validators.size() ? validators[i + 1].t_s : std::numeric_limits<double>::infinity();
    Trajectory part;
    for (const auto& smp : trajectory)
      if (smp.t_s >= t0 && smp.t_s < t1) part.push_back(smp);
    if (part.empty()) continue;
    ValidationOptions vp = vo;
    vp.scene = dynamic ? validators[i].scene : nullptr;
    const ValidationReport r = validate_trajectory(part, limits, *validators[i].checker, vp);
    if (report.first_violation.empty()) report.first_violation = r.first_violation;
    report.collision_free = report.collision_free && r.collision_free;
    report.within_limits = report.within_limits && r.within_limits;
    if (r.min_clearance_m < report.min_clearance_m) {
      report.min_clearance_m = r.min_clearance_m;
      report.min_clearance_t_s = r.min_clearance_t_s;
      report.min_clearance_between = r.min_clearance_between;
    }
    report.max_limit_violation = std::max(report.max_limit_violation, r.max_limit_violation);
    report.configurations_checked += r.configurations_checked;
  }
  return report;
}

/// The approximate checkers of validation.additional on the executed trajectory: verdicts for
/// metrics.json only (the run's success is the exact validator's).
nlohmann::json additional_verdicts(const Setup& s, Context& context, const Trajectory& trajectory,
                                   const ValidationOptions& vo) {
  nlohmann::json out = nlohmann::json::array();
  for (const Stage& st : s.validation_additional) {
    auto checker = Registry::instance().create<CollisionChecker>(Kind::kCollision, st.plugin,
                                                                 st.params, context);
    const ValidationReport r = validate_trajectory(trajectory, s.robot->limits(), *checker, vo);
    out.push_back({{"plugin", st.plugin},
                   {"params", node_json(st.params)},
                   {"collision_free", r.collision_free},
                   {"within_limits", r.within_limits},
                   {"first_violation", r.first_violation},
                   {"configurations_checked", r.configurations_checked}});
  }
  return out;
}

/// A dynamic simulator may still be moving when the controller is done: hold the goal (zero
/// jerk, goal references at rest) until the arm settles within tolerance or settle_time_s passes.
/// `k` is the step the controller finished at; returns the number of settle steps.
long settle(Run& run, long k) {
  const Setup& s = run.setup;
  Simulator& simulator = *run.plugins.simulator;
  const Command hold = Command::hold(s.goal);
  const auto max_settle =
      static_cast<long>(std::ceil(s.execution.settle_time_s / s.execution.control_period_s));
  auto settled = [&] {
    const JointState& x = simulator.state();
    return (x.q - s.goal).cwiseAbs().maxCoeff() <= s.execution.goal_tolerance_rad &&
           x.qd.cwiseAbs().maxCoeff() <= s.execution.goal_velocity_tolerance_rad_s;
  };
  long steps = 0;
  while (!settled() && steps < max_settle) {
    simulator.step(hold, s.execution.control_period_s);
    ++steps;
    const JointState& x = simulator.state();
    run.trajectory.push_back({static_cast<double>(k + steps) * s.execution.control_period_s, x.q,
                              x.qd, x.qdd, simulator.applied_jerk()});
  }
  return steps;
}

/// Where the arm ended, against the goal.
struct Ending {
  double error_rad, speed_rad_s;
};

/// The executed motion's last sample and how it ended, into the metrics.
Ending record_execution(Run& run, const Execution& e, long settle_steps) {
  const Setup& s = run.setup;
  const Simulator& simulator = *run.plugins.simulator;
  if (e.status == ControlStatus::kRunning && e.steps == e.max_steps) {
    const JointState& x = simulator.state();
    run.trajectory.push_back({static_cast<double>(e.steps) * s.execution.control_period_s, x.q,
                              x.qd, x.qdd, JointVector::Zero(s.robot->dof())});
  }
  if (!run.trajectory.empty()) run.trajectory.back().jerk.setZero();
  const JointState& xf = simulator.state();
  const Ending end{(xf.q - s.goal).cwiseAbs().maxCoeff(), xf.qd.cwiseAbs().maxCoeff()};
  nlohmann::json& m = run.metrics;
  m["controller_time_s"] = e.controller_time_s;
  m["execution_time_s"] = run.trajectory.empty() ? 0.0 : run.trajectory.back().t_s;
  m["final_error_rad"] = end.error_rad;
  m["final_speed_rad_s"] = end.speed_rad_s;
  m["settle_time_s"] = static_cast<double>(settle_steps) * s.execution.control_period_s;
  m["controller"] = controller_metrics(e.status, run.plugins.controller->message(), e.step_times);
  m["simulator_events"] = simulator_events(simulator);
  return end;
}

struct Validation {
  ValidationReport report;
  ConsistencyReport consistency;
};

/// The independent validation of what was executed, into the metrics.
Validation validate_execution(Run& run) {
  const Setup& s = run.setup;
  ValidationOptions vo;
  vo.resolution_rad = s.validation.resolution_rad;
  vo.clearance_stride = s.validation.clearance_stride;
  if (s.scene.dynamic()) vo.scene = &s.scene;  // obstacles where they were at each time
  const auto t_val = Clock::now();
  const JointLimits& limits = s.robot->limits();
  Validation v{
      run.stream_validators.empty()
          ? validate_trajectory(run.trajectory, limits, *run.plugins.validator, vo)
          : validate_streamed(run.trajectory, limits, run.stream_validators, vo, s.scene.dynamic()),
      check_consistency(run.trajectory, limits)};
  const ValidationReport& report = v.report;
  nlohmann::json& m = run.metrics;
  nlohmann::json additional = additional_verdicts(s, run.context, run.trajectory, vo);
  m["validation"] = validation_metrics(s, report, v.consistency, std::move(additional),
                                       std::chrono::duration<double>(Clock::now() - t_val).count());
  m["collision_free"] = report.collision_free;
  m["max_limit_violation"] = report.max_limit_violation;
  m["min_clearance_m"] = json_number(report.min_clearance_m);
  if (std::isfinite(report.min_clearance_m)) {  // where: a task's own endpoint, or the path
    m["min_clearance_t_s"] = report.min_clearance_t_s;
    m["min_clearance_between"] = report.min_clearance_between;
  }
  return v;
}

/// Why the run failed, or nothing when it succeeded.
std::optional<std::string> failure(const Run& run, const Execution& e, const Ending& end,
                                   const Validation& v) {
  const Setup& s = run.setup;
  if (e.status == ControlStatus::kFailed)
    return "controller '" + s.controller.plugin + "' failed: " + run.plugins.controller->message();
  if (e.status == ControlStatus::kRunning)
    return e.running_message.empty() ? "the goal was not reached within max_duration_s = " +
                                           std::to_string(s.execution.max_duration_s)
                                     : e.running_message;
  if (end.error_rad > s.execution.goal_tolerance_rad ||
      end.speed_rad_s > s.execution.goal_velocity_tolerance_rad_s)
    return "not converged: final error " + std::to_string(end.error_rad) + " rad, speed " +
           std::to_string(end.speed_rad_s) + " rad/s";
  if (!v.report.collision_free)
    return "the executed trajectory collides: " + v.report.first_violation;
  if (!v.report.within_limits)
    return "the executed trajectory violates limits: " + v.report.first_violation;
  if (!v.consistency.consistent)
    return "the executed trajectory is inconsistent: " + v.consistency.first;
  return std::nullopt;
}

}  // namespace

long max_control_steps(const Setup& s) {
  return static_cast<long>(std::ceil(s.execution.max_duration_s / s.execution.control_period_s));
}

RunOutcome finish(Run& run, bool success, const std::string& message) {
  const RunOutcome out = verdict(run.metrics, success, message);
  if (!run.out_dir.empty())
    write_run_outputs(run.out_dir, out, run.resolved, run.trajectory, *run.setup.robot,
                      run.events_csv);
  return out;
}

RunOutcome conclude(Run& run, const Execution& execution) {
  const long settle_steps =
      execution.status == ControlStatus::kFinished ? settle(run, execution.steps) : 0;
  const Ending end = record_execution(run, execution, settle_steps);
  const Validation v = validate_execution(run);
  if (const auto why = failure(run, execution, end, v)) return finish(run, false, *why);
  return finish(run, true, "goal reached");
}

}  // namespace recede::pipeline
