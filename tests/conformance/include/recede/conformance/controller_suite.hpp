#pragma once
// Controller cases, run in the reference `kinematic` simulator: point-to-point and path tracking
// (commands within the jerk limits, states within the q/qd/qdd limits, goal reached within
// tolerance, at rest), and infeasible requests refused with TaskError.
#include <recede/conformance/common_suite.hpp>

namespace recede::conformance {

struct Execution {
  ControlStatus status = ControlStatus::kRunning;
  std::string problem;  ///< first limit problem, empty when none
  double final_error_rad = 0.0, final_speed_rad_s = 0.0, duration_s = 0.0;
  std::vector<JointVector> jerks;  ///< every commanded jerk_begin (for determinism)
};

inline Execution execute(Harness& h, Controller& controller, const Path& path,
                         double period_s = 1e-3, double max_duration_s = 30.0) {
  auto sim = h.reference_simulator();
  const JointLimits& L = h.limits();
  ControlTask task{JointState::at_rest(path.front()), path, &L, period_s};
  controller.start(task);
  sim->reset(task.start, 0.0);
  const int n = h.dof();
  Command cmd = Command::hold(path.front());
  Execution ex;
  const long steps = static_cast<long>(std::ceil(max_duration_s / period_s));
  const double tol = 1e-6;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * period_s;
    ex.status = controller.step(t, sim->state(), cmd);
    if (ex.status != ControlStatus::kRunning) break;
    ex.jerks.push_back(cmd.jerk_begin);
    if (ex.problem.empty()) {
      if (cmd.jerk_begin.size() != n || cmd.jerk_end.size() != n || !cmd.jerk_begin.allFinite() ||
          !cmd.jerk_end.allFinite())
        ex.problem = "malformed command at t = " + std::to_string(t) + " s";
      else
        for (int i = 0; i < n; ++i)
          if (std::max(std::abs(cmd.jerk_begin[i]), std::abs(cmd.jerk_end[i])) >
              L.jerk()[i] * (1 + tol)) {
            ex.problem =
                "jerk of joint " + std::to_string(i + 1) + " = " +
                std::to_string(std::max(std::abs(cmd.jerk_begin[i]), std::abs(cmd.jerk_end[i]))) +
                " beyond its limit " + std::to_string(L.jerk()[i]) +
                " at t = " + std::to_string(t) + " s";
            break;
          }
    }
    sim->step(cmd, period_s);
    const JointState& x = sim->state();
    if (ex.problem.empty()) {
      for (int i = 0; i < n; ++i) {
        const double range = L.upper()[i] - L.lower()[i];
        std::string what;
        if (x.q[i] > L.upper()[i] + tol * range || x.q[i] < L.lower()[i] - tol * range)
          what = "position";
        else if (std::abs(x.qd[i]) > L.velocity()[i] * (1 + tol))
          what = "velocity";
        else if (std::abs(x.qdd[i]) > L.acceleration()[i] * (1 + tol))
          what = "acceleration";
        if (!what.empty()) {
          ex.problem = what + " limit of joint " + std::to_string(i + 1) +
                       " exceeded at t = " + std::to_string(sim->time_s()) + " s";
          break;
        }
      }
    }
  }
  const JointState& x = sim->state();
  ex.final_error_rad = (x.q - path.back()).cwiseAbs().maxCoeff();
  ex.final_speed_rad_s = x.qd.cwiseAbs().maxCoeff();
  ex.duration_s = sim->time_s();
  return ex;
}

inline CaseResult controller_task(Harness& h, const Path& path) {
  auto controller = h.make<Controller>(h.default_params(), Scene{}, h.options().seed);
  Execution ex;
  try {
    ex = execute(h, *controller, path);
  } catch (const std::exception& e) {
    return fail(std::string("threw on a feasible task: ") + e.what());
  }
  if (ex.status == ControlStatus::kFailed) return fail("failed: " + controller->message());
  if (ex.status == ControlStatus::kRunning) return fail("did not finish within 30 s");
  if (!ex.problem.empty()) return fail(ex.problem);
  if (ex.final_error_rad > 1e-3 || ex.final_speed_rad_s > 1e-3)
    return fail("finished " + std::to_string(ex.final_error_rad) + " rad from the goal at speed " +
                std::to_string(ex.final_speed_rad_s) + " rad/s (tolerance 1e-3)");
  char msg[128];
  std::snprintf(msg, sizeof msg, "reached in %.3f s, error %.2e rad, within limits", ex.duration_s,
                ex.final_error_rad);
  return pass(msg);
}

inline Path reference_path(bool tracking) {
  const JointVector a = jv({0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785});
  const JointVector d = jv({1.0, 0.3, 0.3, -1.8, 0.2, 2.0, 0.5});
  if (!tracking) return {a, d};
  return {a, jv({0.3, -0.4, 0.1, -2.0, 0.1, 1.7, 0.7}), jv({0.7, 0.0, 0.2, -1.9, 0.15, 1.9, 0.6}),
          d};
}

inline CaseResult case_controller_point_to_point(Harness& h) {
  return controller_task(h, reference_path(false));
}
inline CaseResult case_controller_path_tracking(Harness& h) {
  return controller_task(h, reference_path(true));
}

inline CaseResult refused(Harness& h, const ControlTask& task, const std::string& what) {
  auto controller = h.make<Controller>(h.default_params(), Scene{}, h.options().seed);
  try {
    controller->start(task);
  } catch (const TaskError& e) {
    return pass(std::string("TaskError: ") + e.what());
  } catch (const std::exception& e) {
    return fail(what + ": threw a non-TaskError exception: " + e.what());
  }
  return fail(what + ": start() accepted it");
}

inline CaseResult case_controller_goal_outside_limits(Harness& h) {
  Path path = reference_path(false);
  path.back()[3] = h.limits().upper()[3] + 0.3;
  return refused(h, ControlTask{JointState::at_rest(path.front()), path, &h.limits(), 1e-3},
                 "goal outside limits");
}

inline CaseResult case_controller_zero_period(Harness& h) {
  const Path path = reference_path(false);
  return refused(h, ControlTask{JointState::at_rest(path.front()), path, &h.limits(), 0.0},
                 "zero control period");
}

inline CaseResult case_controller_determinism(Harness& h) {
  std::vector<Execution> runs;
  for (int i = 0; i < 2; ++i) {
    auto controller = h.make<Controller>(h.default_params(), Scene{}, h.options().seed);
    runs.push_back(execute(h, *controller, reference_path(true)));
  }
  if (runs[0].jerks != runs[1].jerks) return fail("same task and seed, different commands");
  return pass(std::to_string(runs[0].jerks.size()) + " identical commands");
}

}  // namespace recede::conformance
