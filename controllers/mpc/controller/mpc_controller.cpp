#include "mpc_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <climits>

#include <recede/error.hpp>
#include <recede/joint_limits.hpp>
#include <recede/mpc/admm_qp.hpp>
#include <recede/mpc/jerk_qp.hpp>
#include <recede/mpc/qp_io.hpp>
#include <recede/mpc/receding_horizon.hpp>
#include <recede/triple_integrator.hpp>

#include "scurve.hpp"

namespace recede::mpc {

double time_optimal_rest_to_rest_s(double distance, double v_max, double a_max, double j_max) {
  const double d = std::abs(distance);
  if (d < 1e-15) return 0.0;
  // The symmetric 7-phase profile over unit distance with the limits divided by d is the
  // time-optimal rest-to-rest motion of one triple integrator under box limits.
  return control::scurve_times(v_max / d, a_max / d, j_max / d).total();
}

namespace {

std::string fmt(double v, int prec = 6) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

bool finite_state(const JointState& x, int n) {
  return x.q.size() == n && x.qd.size() == n && x.qdd.size() == n && x.q.allFinite() &&
         x.qd.allFinite() && x.qdd.allFinite();
}

}  // namespace

struct JerkMpcController::Impl {
  MpcOptions opt;
  std::string name;

  // task
  JointLimits limits;
  int n = 0;
  int horizon = 0;
  double dt = 1e-3;
  JointVector goal;
  JointState start_state;
  bool started = false;
  Eigen::MatrixXd q_full, r_full;  // 3n x 3n, n x n (stage cost of the executed trajectory)

  // QP
  JerkQpSolver qp;
  JerkQpProblem prob;
  JerkQpSolution sol;
  AdmmQpSolver admm;
  JerkQpStandardForm form;
  AdmmSettings admm_settings;
  AdmmResult ares;
  Eigen::MatrixXd au, ax;
  bool admm_warm = false;

  // run
  long k_final = 0;
  SolveSchedule schedule;
  JerkPlan plan;
  bool has_plan = false;
  long m_track = 20;  // tracking: control steps per knot in the receding phase
  JointVector last_jerk;
  JointState scratch;
  // nominal state feedback: the state the controller's own jerk leads to at control step nom_k
  JointState nominal;
  long nom_k = 0;
  long n_resyncs = 0, n_resync_failed = 0;
  JointState nominal_backup;
  double max_dev = 0.0;
  long n_solves = 0, n_failed = 0;
  bool last_solved = false;
  JerkQpStatus last_status = JerkQpStatus::solved;
  AdmmStatus last_admm_status = AdmmStatus::solved;
  const char* last_detail = "";
  long last_fail_k = -1;
  MpcFailure failure = MpcFailure::kNotStarted;
  long failure_k = -1;
  bool live = false;
  long solve_index = 0;

  // tracking reference: state at every control step and the (constant) jerk of each step
  std::vector<JointState> ref_x;
  std::vector<JointVector> ref_j;
  long k_ref = 0;
  double used_time_scale = 1.0;
  double ref_lead_s = 0.0;  // moving start: the lead-in dropped from the reference's start [s]

  // results of start()
  double cost = 0.0;
  double t_lower_bound = 0.0;
  std::string info;

  // -------------------------------------------------------------------------------- run helpers
  void begin_run(long k_f) {
    k_final = k_f;
    schedule = SolveSchedule(k_f, horizon, dt, opt.final_solve_below_s, opt.recalc_period_s);
    has_plan = false;
    last_jerk.setZero(n);
    n_solves = n_failed = 0;
    last_solved = false;
    last_fail_k = -1;
    failure = MpcFailure::kNone;
    failure_k = -1;
    solve_index = 0;
    nominal = start_state;
    nom_k = 0;
    n_resyncs = n_resync_failed = 0;
    nominal_backup = start_state;
    max_dev = 0.0;
    qp.reset_warm_start();
    admm_warm = false;
  }

  void ref_at(double t, JointState& out) const {
    long k = static_cast<long>(std::floor(t / dt));
    if (k < 0) k = 0;
    if (k >= k_ref) {
      out = ref_x[static_cast<std::size_t>(k_ref)];
      return;
    }
    out = ref_x[static_cast<std::size_t>(k)];
    const double s = std::clamp(t - static_cast<double>(k) * dt, 0.0, dt);
    const JointVector& j = ref_j[static_cast<std::size_t>(k)];
    integrate_linear_jerk(out, j, j, s);
  }

  bool solve_at(long k, const JointState& x) {
    // Tracking, receding phase: knots every m_track control steps, terminal equality on the
    // reference state at the end of the window. Otherwise the shrinking horizon to the goal.
    const bool receding = opt.mode == MpcMode::kTracking && k + horizon * m_track < k_final;
    const long span = receding ? horizon * m_track : k_final - k;
    const double h = static_cast<double>(span) * dt / horizon;
    prob.h_s = h;
    const double mg = opt.position_margin_rad;
    if (receding) {
      ref_at(static_cast<double>(k + span) * dt, scratch);
      for (int j = 0; j < n; ++j) {
        prob.x_goal(j) = std::clamp(scratch.q[j], limits.lower()[j] + mg, limits.upper()[j] - mg);
        prob.x_goal(n + j) = scratch.qd[j];
        prob.x_goal(2 * n + j) = scratch.qdd[j];
      }
    } else {
      for (int j = 0; j < n; ++j) {
        prob.x_goal(j) = goal[j];
        prob.x_goal(n + j) = 0.0;
        prob.x_goal(2 * n + j) = 0.0;
      }
    }
    for (int j = 0; j < n; ++j) {
      prob.x0(j) = x.q[j];
      prob.x0(n + j) = x.qd[j];
      prob.x0(2 * n + j) = x.qdd[j];
      prob.u0(j) = last_jerk[j];
    }
    // Position bounds tightened by the margin (knot constraints do not bound the motion between
    // knots), relaxed to include the current state and the terminal state when they are closer.
    for (int j = 0; j < n; ++j) {
      prob.q_min(j) = std::min({limits.lower()[j] + mg, x.q[j], prob.x_goal(j)});
      prob.q_max(j) = std::max({limits.upper()[j] - mg, x.q[j], prob.x_goal(j)});
    }
    if (opt.mode == MpcMode::kTracking) {
      const double t = static_cast<double>(k) * dt;
      for (int i = 1; i <= horizon; ++i) {
        ref_at(t + i * h, scratch);
        for (int j = 0; j < n; ++j) {
          prob.x_ref(j, i - 1) = scratch.q[j];
          prob.x_ref(n + j, i - 1) = scratch.qd[j];
          prob.x_ref(2 * n + j, i - 1) = scratch.qdd[j];
        }
      }
    }
    bool ok = false;
    if (opt.solver == MpcSolver::kStructured) {
      last_status = qp.solve(prob, sol);
      ok = last_status == JerkQpStatus::solved;
      last_detail = sol.detail;
      if (ok) plan.u = sol.u;
    } else {
      ok = solve_admm();
    }
    ++n_solves;
    last_solved = true;
    if (live && solve_index == opt.dump_qp_step) dump(ok);
    ++solve_index;
    if (!ok) {
      ++n_failed;
      last_fail_k = k;
      return false;
    }
    plan.k0 = k;
    plan.span = span;
    has_plan = true;
    return true;
  }

  // General solver on the identical QP (standard form in hat variables). Allocates.
  bool solve_admm() {
    if (!build_jerk_qp_standard_form(prob, form)) {
      last_admm_status = AdmmStatus::invalid_input;
      last_detail = "standard form: inconsistent sizes";
      return false;
    }
    last_admm_status = admm.setup(form.qp, admm_settings);
    if (last_admm_status != AdmmStatus::solved) {
      last_detail = "ADMM setup refused the problem";
      return false;
    }
    if (admm_warm && ares.x.size() == form.qp.q.size() && ares.y.size() == form.qp.l.size())
      admm.warm_start(ares.x, ares.y);
    last_admm_status = admm.solve(ares);
    last_detail = to_string(last_admm_status);
    if (last_admm_status != AdmmStatus::solved) {
      admm_warm = false;
      return false;
    }
    admm_warm = true;
    jerk_solution_from_standard_form(form, ares.x, prob.x0, au, ax);
    // ADMM meets the bounds to eps only: project onto the jerk box (a change of at most eps
    // relative) so the commanded jerk is within the limit; u_0 is the applied jerk exactly.
    for (int j = 0; j < n; ++j) {
      const double jm = prob.jerk_max(j);
      for (int i = 0; i <= horizon; ++i) au(j, i) = std::clamp(au(j, i), -jm, jm);
      au(j, 0) = prob.u0(j);
    }
    plan.u = au;
    return true;
  }

  void dump(bool ok) {
    try {
      JerkQpStandardForm f;
      if (!build_jerk_qp_standard_form(prob, f)) return;
      Eigen::VectorXd v = Eigen::VectorXd::Zero(f.qp.q.size());
      if (ok) {
        const double h = prob.h_s, h3 = h * h * h;
        // re-propagated plan in hat units
        for (int k = 1; k <= horizon; ++k)
          for (int r = 0; r < 3 * n; ++r) {
            const int c = r / n;
            const double xv = opt.solver == MpcSolver::kStructured ? sol.x(r, k) : ax(r, k);
            v(f.state_index(k, r)) = std::pow(h, c) * xv;
          }
        for (int k = 0; k <= horizon; ++k)
          for (int j = 0; j < n; ++j) v(f.input_index(k, j)) = h3 * plan.u(j, k);
      }
      const char* st = opt.solver == MpcSolver::kStructured ? to_string(last_status)
                                                            : to_string(last_admm_status);
      write_qp_json(opt.dump_qp_file, f.qp, v, Eigen::VectorXd(), st);
    } catch (...) {
      // best effort: a debugging aid must not break the control loop
    }
  }

  void hold(Command& out) const {
    out.jerk_begin.setZero(n);
    out.jerk_end.setZero(n);
    out.q_ref = goal;
    out.qd_ref.setZero(n);
    out.qdd_ref.setZero(n);
  }

  ControlStatus step_impl(long k, const JointState& x, Command& out) noexcept {
    last_solved = false;
    if (failure != MpcFailure::kNone) {
      hold_zero(out, x);
      return ControlStatus::kFailed;
    }
    if (!finite_state(x, n)) {
      failure = MpcFailure::kNonFiniteState;
      failure_k = k;
      hold_zero(out, x);
      return ControlStatus::kFailed;
    }
    if (k >= k_final) {
      hold(out);
      return ControlStatus::kFinished;
    }
    const bool use_nominal = opt.state_feedback == MpcStateFeedback::kNominal;
    double dev = 0.0;
    if (use_nominal) {
      // the nominal state belongs to step nom_k; a step out of sequence restarts it from x
      for (int j = 0; j < n; ++j) dev = std::max(dev, std::abs(x.q[j] - nominal.q[j]));
      if (k == nom_k) {
        max_dev = std::max(max_dev, dev);
      } else {
        nominal = x;
        nom_k = k;
        dev = 0.0;
        schedule.request(k);  // re-plan from the new nominal state now
        ++n_resyncs;
      }
    }
    if (schedule.due(k)) {
      bool solved = false;
      if (use_nominal && opt.resync_threshold_rad > 0 && dev > opt.resync_threshold_rad) {
        // re-sync at a re-solve time: keep it only if the QP from the measured state is feasible,
        // else go on with the nominal plan (a failed attempt is not counted as a failed re-solve)
        nominal_backup = nominal;
        nominal = x;
        const long failed_before = n_failed, fail_k_before = last_fail_k;
        if (solve_at(k, nominal)) {
          solved = true;
          ++n_resyncs;
        } else {
          nominal = nominal_backup;
          n_failed = failed_before;
          last_fail_k = fail_k_before;
          qp.reset_warm_start();  // the failed attempt must not steer the next solve
          admm_warm = false;
          ++n_resync_failed;
        }
      }
      if (!solved) solve_at(k, use_nominal ? nominal : x);
      schedule.solved_at(k);
    }
    const JointState& xf = use_nominal ? nominal : x;
    if (!has_plan) {
      failure = MpcFailure::kSolveFailed;
      failure_k = k;
      hold_zero(out, x);
      return ControlStatus::kFailed;
    }
    plan.jerk_at(k, out.jerk_begin);
    plan.jerk_at(k + 1, out.jerk_end);
    scratch = xf;
    integrate_linear_jerk(scratch, out.jerk_begin, out.jerk_end, dt);
    out.q_ref = scratch.q;
    out.qd_ref = scratch.qd;
    out.qdd_ref = scratch.qdd;
    last_jerk = out.jerk_end;
    if (use_nominal) {
      nominal = scratch;
      nom_k = k + 1;
    }
    return ControlStatus::kRunning;
  }

  // Failure output: zero jerk, references = the state if finite (else the goal); never NaN.
  void hold_zero(Command& out, const JointState& x) const {
    out.jerk_begin.setZero(n);
    out.jerk_end.setZero(n);
    if (finite_state(x, n)) {
      out.q_ref = x.q;
      out.qd_ref = x.qd;
      out.qdd_ref = x.qdd;
    } else {
      hold(out);
    }
  }

  double stage_cost(const JointState& x, const JointVector& u) const {
    Eigen::VectorXd e(3 * n);
    for (int j = 0; j < n; ++j) {
      e(j) = x.q[j] - goal[j];
      e(n + j) = x.qd[j];
      e(2 * n + j) = x.qdd[j];
    }
    Eigen::VectorXd uu = u.head(n);
    return e.dot(q_full * e) + uu.dot(r_full * uu);
  }

  std::string violation_text(const JointState& x) const {
    for (int j = 0; j < n; ++j) {
      const std::string jn = "joint " + std::to_string(j + 1);
      const double range = limits.upper()[j] - limits.lower()[j];
      if (x.q[j] > limits.upper()[j] + 1e-9 * range || x.q[j] < limits.lower()[j] - 1e-9 * range)
        return jn + " position " + fmt(x.q[j], 9);
      if (std::abs(x.qd[j]) > limits.velocity()[j] * (1 + 1e-9))
        return jn + " velocity " + fmt(x.qd[j], 9);
      if (std::abs(x.qdd[j]) > limits.acceleration()[j] * (1 + 1e-9))
        return jn + " acceleration " + fmt(x.qdd[j], 9);
    }
    return "?";
  }

  // ------------------------------------------------------------------------ closed-loop check
  struct Check {
    bool ok = false;
    std::string why;
    double cost = 0.0;
  };

  /// Simulates the closed loop to T_F = k_f dt on the exact kinematic model.
  Check check(long k_f) {
    Check c;
    live = false;
    begin_run(k_f);
    JointState x = start_state;
    Command cmd = Command::zeros(n);
    for (long k = 0; k < k_f; ++k) {
      const ControlStatus st = step_impl(k, x, cmd);
      if (st == ControlStatus::kFailed || n_failed > 0) {
        c.why = "the QP at t = " + fmt(static_cast<double>(last_fail_k) * dt) + " s is " +
                (opt.solver == MpcSolver::kStructured ? to_string(last_status)
                                                      : to_string(last_admm_status)) +
                " (" + last_detail + ")";
        return c;
      }
      for (int j = 0; j < n; ++j)
        if (std::max(std::abs(cmd.jerk_begin[j]), std::abs(cmd.jerk_end[j])) >
            limits.jerk()[j] * (1 + 1e-9)) {
          c.why = "the jerk of joint " + std::to_string(j + 1) +
                  " exceeds its limit at t = " + fmt(static_cast<double>(k) * dt) + " s";
          return c;
        }
      c.cost += (stage_cost(x, cmd.jerk_begin) + stage_cost(x, cmd.jerk_end)) * 0.5 * dt;
      integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, dt);
      const double v = limits.worst_violation(x);
      if (!(v <= 1e-9)) {
        c.why = "the closed loop exceeds a limit (relative " + fmt(v, 3) + ", " +
                violation_text(x) + ") at t = " + fmt(static_cast<double>(k + 1) * dt) + " s";
        return c;
      }
    }
    double term = 0.0;
    for (int j = 0; j < n; ++j)
      term = std::max({term, std::abs(x.q[j] - goal[j]), std::abs(x.qd[j]), std::abs(x.qdd[j])});
    if (!(term <= opt.terminal_tolerance)) {
      c.why = "the closed loop misses the goal by " + fmt(term, 3) + " at T_F";
      return c;
    }
    c.ok = true;
    return c;
  }

  // Smallest k_f >= k_lo (up to the bisection resolution) whose closed loop passes; throws.
  long search(long k_lo, Check& last_fail, Check& pass) {
    Check c = check(k_lo);
    if (c.ok) {
      pass = c;
      return k_lo;
    }
    last_fail = c;
    long lo = k_lo;
    long hi = static_cast<long>(std::ceil(static_cast<double>(lo) * 1.25)) + 1;
    const long k_max = static_cast<long>(std::ceil(opt.final_time_max_s / dt));
    while (true) {
      if (hi > k_max)
        throw TaskError(name + ": no feasible final time up to final_time_max_s = " +
                        fmt(opt.final_time_max_s) + " s (" + last_fail.why + ")");
      c = check(hi);
      if (c.ok) break;
      last_fail = c;
      lo = hi;
      hi = static_cast<long>(std::ceil(static_cast<double>(hi) * 1.25)) + 1;
    }
    pass = c;
    const long res = std::max<long>(1, std::lround(opt.final_time_resolution_s / dt));
    while (hi - lo > res) {
      const long mid = (lo + hi) / 2;
      c = check(mid);
      if (c.ok) {
        hi = mid;
        pass = c;
      } else {
        lo = mid;
      }
    }
    return hi;
  }

  void validate_task(const ControlTask& task) {
    if (task.limits == nullptr) throw TaskError(name + ": the task has no joint limits");
    if (!(task.control_period_s > 0) || !std::isfinite(task.control_period_s))
      throw TaskError(name + ": the control period must be > 0");
    const JointLimits& L = *task.limits;
    n = L.dof();
    if (opt.q_weight.cols() != 3 * n || opt.r_weight.rows() != n)
      throw TaskError(name + ": the weights are sized for " +
                      std::to_string(opt.q_weight.cols() / 3) + " joints but the task has " +
                      std::to_string(n));
    if (!finite_state(task.start, n))
      throw TaskError(name + ": the start state is not finite or has the wrong number of joints");
    for (int j = 0; j < n; ++j) {
      const double x = task.start.q[j];
      if (x < L.lower()[j] - 1e-9 || x > L.upper()[j] + 1e-9 ||
          std::abs(task.start.qd[j]) > L.velocity()[j] * (1 + 1e-9) ||
          std::abs(task.start.qdd[j]) > L.acceleration()[j] * (1 + 1e-9))
        throw TaskError(name + ": the start state of joint " + std::to_string(j + 1) +
                        " is outside the limits");
    }
    if (task.path.empty()) throw TaskError(name + ": empty path");
    for (std::size_t i = 0; i < task.path.size(); ++i) {
      const JointVector& w = task.path[i];
      const std::string what =
          i + 1 == task.path.size() ? "the goal" : "waypoint " + std::to_string(i);
      if (w.size() != n || !w.allFinite())
        throw TaskError(name + ": " + what + " is not finite or has the wrong number of joints");
      for (int j = 0; j < n; ++j)
        if (w[j] < L.lower()[j] || w[j] > L.upper()[j])
          throw TaskError(name + ": " + what + " is outside the joint limits: joint " +
                          std::to_string(j + 1) + " = " + fmt(w[j]) + " not in [" +
                          fmt(L.lower()[j]) + ", " + fmt(L.upper()[j]) + "]");
    }
  }

  void prepare_problem() {
    prob.n_joints = n;
    prob.horizon = horizon;
    prob.x0 = Eigen::VectorXd::Zero(3 * n);
    prob.x_goal = Eigen::VectorXd::Zero(3 * n);
    prob.x_goal.head(n) = goal.head(n);
    prob.q_min = limits.lower().head(n);
    prob.q_max = limits.upper().head(n);
    // velocity / acceleration bounds tightened by limit_margin_rel: the knots do not bound the
    // motion between them, and the optimum rides the bounds (measured overshoot ~1e-5 relative)
    prob.qd_max = (1.0 - opt.limit_margin_rel) * limits.velocity().head(n);
    prob.qdd_max = (1.0 - opt.limit_margin_rel) * limits.acceleration().head(n);
    prob.jerk_max = limits.jerk().head(n);
    prob.q_weight = opt.q_weight;
    prob.r_weight = opt.r_weight;
    prob.u0_fixed = true;
    prob.u0 = Eigen::VectorXd::Zero(n);
    if (opt.mode == MpcMode::kTracking)
      prob.x_ref = Eigen::MatrixXd::Zero(3 * n, horizon);
    else
      prob.x_ref.resize(0, 0);
    const bool coupled = opt.q_weight.rows() != 3 || opt.r_weight.cols() != 1;
    qp.setup(n, horizon, coupled);
    qp.options().feasibility_tol = opt.feasibility_tol;
    qp.options().max_iterations = opt.max_iterations;
    sol.resize(n, horizon);
    m_track = std::max<long>(1, std::lround(opt.tracking_knot_s / dt));
    plan.u = Eigen::MatrixXd::Zero(n, horizon + 1);
    admm_settings = AdmmSettings{};
    admm_settings.eps_abs = admm_settings.eps_rel = opt.admm_eps;
    admm_settings.max_iter = opt.admm_max_iter;
    admm_settings.polish = opt.admm_polish;
    // stage cost matrices of the executed trajectory (derivative-major)
    q_full = Eigen::MatrixXd::Zero(3 * n, 3 * n);
    if (opt.q_weight.rows() == 3) {
      for (int j = 0; j < n; ++j)
        for (int c = 0; c < 3; ++c)
          for (int c2 = 0; c2 < 3; ++c2)
            q_full(c * n + j, c2 * n + j) = opt.q_weight(c, 3 * j + c2);
    } else {
      q_full = opt.q_weight;
    }
    r_full = Eigen::MatrixXd::Zero(n, n);
    if (opt.r_weight.cols() == 1)
      r_full.diagonal() = opt.r_weight.col(0);
    else
      r_full = opt.r_weight;
    last_jerk = JointVector::Zero(n);
    scratch = JointState::at_rest(JointVector::Zero(n));
  }

  // Moving start: the speed of the start velocity along the first segment (rad/s along the unit
  // direction u in joint space) is matched by a lead-in: the first segment is extended backwards
  // by the distance a rest-to-rest S-curve needs to reach that speed (same scaled limits as the
  // S-curve), and the reference starts where it passes the path's first waypoint again. The
  // reference is still a rest-to-rest S-curve (within the scaled limits); the off-tangent part of
  // the start velocity and any acceleration mismatch are left to the MPC, which starts from the
  // true full state (u_0 = 0: the acceleration is continuous at t = 0). Returns the lead-in
  // distance [rad] (0: from rest) and sets virtual_start / dir.
  double lead_in(const ControlTask& task, double time_scale, JointVector& virtual_start,
                 JointVector& dir, std::size_t& next) const {
    const JointVector& p0 = task.path.front();
    next = 1;
    while (next < task.path.size() && (task.path[next] - p0).norm() <= 1e-12) ++next;
    if (next >= task.path.size() || task.start.qd.norm() <= 1e-9) return 0.0;
    dir = (task.path[next] - p0) / (task.path[next] - p0).norm();
    double vt = task.start.qd.dot(dir);
    if (!(vt > 1e-9)) return 0.0;
    double v = std::numeric_limits<double>::infinity(), a = v, jm = v, room = v;
    for (int i = 0; i < n; ++i) {
      const double di = std::abs(dir[i]);
      if (di < 1e-15) continue;
      v = std::min(v, time_scale * limits.velocity()[i] / di);
      a = std::min(a, time_scale * time_scale * limits.acceleration()[i] / di);
      jm = std::min(jm, time_scale * time_scale * time_scale * limits.jerk()[i] / di);
      // how far back along -dir the extension may go inside the position limits
      room = std::min(
          room, dir[i] > 0 ? (p0[i] - limits.lower()[i]) / di : (limits.upper()[i] - p0[i]) / di);
    }
    vt = std::min(vt, v);
    const double t_up = vt * jm >= a * a ? vt / a + a / jm : 2.0 * std::sqrt(vt / jm);
    const double lead = std::min(0.5 * vt * t_up, std::max(0.0, room * (1.0 - 1e-9)));
    if (!(lead > 1e-12)) return 0.0;
    virtual_start = p0 - lead * dir;
    return lead;
  }

  void build_reference(const ControlTask& task, double time_scale) {
    control::SCurveController sc(time_scale);
    ControlTask rt = task;
    JointVector virtual_start, dir;
    std::size_t next = 1;
    const double lead = lead_in(task, time_scale, virtual_start, dir, next);
    if (lead > 0) {
      rt.path.assign(1, virtual_start);
      rt.path.insert(rt.path.end(), task.path.begin() + static_cast<std::ptrdiff_t>(next),
                     task.path.end());
    }
    rt.start = JointState::at_rest(rt.path.front());
    sc.start(rt);
    ref_x.clear();
    ref_j.clear();
    JointState x = rt.start;
    Command cmd;
    for (long k = 0;; ++k) {
      const ControlStatus st = sc.step(static_cast<double>(k) * dt, x, cmd);
      ref_x.push_back(x);
      if (st != ControlStatus::kRunning) break;
      ref_j.push_back(cmd.jerk_begin);
      integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, dt);
    }
    // the exact end point (the scurve plan lands on the goal up to rounding)
    ref_x.back() = JointState::at_rest(goal);
    if (lead > 0) {
      // drop the lead-in: start at the first sample at or past the path's first waypoint
      std::size_t skip = 0;
      while (skip + 1 < ref_j.size() && (ref_x[skip].q - virtual_start).dot(dir) < lead - 1e-12)
        ++skip;
      ref_x.erase(ref_x.begin(), ref_x.begin() + static_cast<std::ptrdiff_t>(skip));
      ref_j.erase(ref_j.begin(), ref_j.begin() + static_cast<std::ptrdiff_t>(skip));
      ref_lead_s = static_cast<double>(skip) * dt;
    } else {
      ref_lead_s = 0.0;
    }
    k_ref = static_cast<long>(ref_j.size());
    ref_j.push_back(JointVector::Zero(n));
  }

  void start(const ControlTask& task) {
    started = false;
    validate_task(task);
    limits = *task.limits;
    dt = task.control_period_s;
    horizon = opt.horizon;
    goal = task.path.back();
    start_state = task.start;
    prepare_problem();
    const long k_min = horizon;  // h >= dt
    Check fail, pass;
    long k_f = 0;
    std::ostringstream os;
    os.precision(6);
    if (opt.mode == MpcMode::kPointToPoint) {
      t_lower_bound = 0.0;
      for (int j = 0; j < n; ++j)
        t_lower_bound =
            std::max(t_lower_bound,
                     time_optimal_rest_to_rest_s(goal[j] - start_state.q[j], limits.velocity()[j],
                                                 limits.acceleration()[j], limits.jerk()[j]));
      const long k_lb = std::max(k_min, static_cast<long>(std::ceil(t_lower_bound / dt - 1e-9)));
      if (opt.final_time_s > 0) {
        k_f = std::lround(opt.final_time_s / dt);
        Check c = k_f < k_min ? Check{false, "shorter than horizon x control period", 0.0}
                  : opt.check_final_time
                      ? check(k_f)
                      : Check{true, "", std::numeric_limits<double>::quiet_NaN()};
        if (!c.ok) {
          std::string best;
          try {
            const long k_best = search(k_lb, fail, pass);
            best = "the smallest feasible final time found is " + fmt(k_best * dt) + " s";
          } catch (const TaskError& e) {
            best = std::string("no feasible final time found either: ") + e.what();
          }
          throw TaskError(name + ": infeasible: final_time_s = " + fmt(opt.final_time_s) +
                          " s is too short (" + c.why + "); " + best +
                          " (lower bound from per-joint time-optimal profiles " +
                          fmt(t_lower_bound) + " s)");
        }
        pass = c;
        os << "T_F = " << k_f * dt << " s (configured)";
      } else {
        k_f = search(k_lb, fail, pass);
        os << "T_F = " << k_f * dt << " s (auto; per-joint time-optimal lower bound "
           << t_lower_bound << " s)";
      }
    } else {
      double ts = opt.time_scale;
      bool ok = false;
      for (int attempt = 0; attempt < 6 && !ok; ++attempt, ts *= 0.8) {
        build_reference(task, ts);
        k_f = std::max(k_min, k_ref);
        if (opt.final_time_s > 0) {
          const long k_cfg = std::lround(opt.final_time_s / dt);
          if (k_cfg < k_ref)
            throw TaskError(name + ": infeasible: final_time_s = " + fmt(opt.final_time_s) +
                            " s is shorter than the path's reference timing " + fmt(k_ref * dt) +
                            " s (time_scale " + fmt(ts) + ")");
          k_f = std::max(k_f, k_cfg);
        }
        pass = check(k_f);
        ok = pass.ok;
        if (!ok) fail = pass;
        used_time_scale = ts;
      }
      if (!ok)
        throw TaskError(name +
                        ": cannot track the path within the limits (last attempt, time_scale " +
                        fmt(used_time_scale) + ": " + fail.why + ")");
      os << "T_F = " << k_f * dt << " s (reference timing at time_scale " << used_time_scale << ", "
         << task.path.size() << " waypoints";
      if (ref_lead_s > 0)
        os << "; moving start at " << task.start.qd.norm() << " rad/s: reference from "
           << ref_lead_s << " s into the lead-in profile";
      os << ")";
    }
    cost = pass.cost;
    os << ", N = " << horizon << ", closed-loop cost " << cost;
    info = os.str();
    live = true;
    begin_run(k_f);
    started = true;
  }
};

JerkMpcController::JerkMpcController(MpcOptions options, std::string name)
    : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
  impl_->name = std::move(name);
}

JerkMpcController::~JerkMpcController() = default;

void JerkMpcController::start(const ControlTask& task) { impl_->start(task); }

ControlStatus JerkMpcController::step(double t_s, const JointState& state, Command& out) noexcept {
  Impl& m = *impl_;
  if (!m.started) {
    m.failure = MpcFailure::kNotStarted;
    return ControlStatus::kFailed;
  }
  m.live = true;
  const double kd = t_s / m.dt;
  if (!std::isfinite(kd)) {
    m.failure = MpcFailure::kNonFiniteState;
    m.hold_zero(out, state);
    return ControlStatus::kFailed;
  }
  return m.step_impl(std::lround(kd), state, out);
}

std::string JerkMpcController::message() const {
  const Impl& m = *impl_;
  std::string s = m.name + ": " + m.info;
  if (m.started)
    s +=
        "; " + std::to_string(m.n_solves) + " re-solves, " + std::to_string(m.n_failed) + " failed";
  if (m.started && m.opt.state_feedback == MpcStateFeedback::kNominal)
    s += "; nominal state feedback: max |q - q_nominal| " + fmt(m.max_dev, 3) + " rad, " +
         std::to_string(m.n_resyncs) + " re-syncs, " + std::to_string(m.n_resync_failed) +
         " refused (infeasible QP) (threshold " + fmt(m.opt.resync_threshold_rad) + " rad)";
  switch (m.failure) {
    case MpcFailure::kNone:
      break;
    case MpcFailure::kNonFiniteState:
      s += "; refused: the measured state at t = " + fmt(m.failure_k * m.dt) +
           " s is not finite (or has the wrong number of joints)";
      break;
    case MpcFailure::kSolveFailed:
      s += "; failed: no QP solution to play at t = " + fmt(m.failure_k * m.dt) + " s (" +
           m.last_detail + ")";
      break;
    case MpcFailure::kNotStarted:
      s += "; not started";
      break;
  }
  if (m.n_failed > 0 && m.failure == MpcFailure::kNone)
    s += std::string("; last failed re-solve at t = ") + fmt(m.last_fail_k * m.dt) + " s (" +
         m.last_detail + "), the previous solution was played on";
  return s;
}

double JerkMpcController::path_cost(const ControlTask& task) {
  try {
    impl_->start(task);
  } catch (const TaskError&) {
    impl_->started = false;
    return std::numeric_limits<double>::infinity();
  }
  impl_->started = false;  // start() again before step()
  impl_->failure = MpcFailure::kNotStarted;
  return impl_->cost;
}

std::optional<double> JerkMpcController::planned_duration_s() const {
  if (!impl_->started) return std::nullopt;
  return static_cast<double>(impl_->k_final) * impl_->dt;
}

long JerkMpcController::solves() const noexcept { return impl_->n_solves; }
long JerkMpcController::failed_solves() const noexcept { return impl_->n_failed; }
double JerkMpcController::predicted_cost() const noexcept { return impl_->cost; }
double JerkMpcController::final_time_lower_bound_s() const noexcept { return impl_->t_lower_bound; }
bool JerkMpcController::last_step_solved() const noexcept { return impl_->last_solved; }
long JerkMpcController::resyncs() const noexcept { return impl_->n_resyncs; }
double JerkMpcController::max_deviation_rad() const noexcept { return impl_->max_dev; }

}  // namespace recede::mpc
