// controller: mpc.point_to_point and mpc.tracking — descriptors, parameter schema and checks.
#include <Eigen/Eigenvalues>

#include <recede/context.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "mpc_controller.hpp"

namespace {

using recede::Params;
using recede::ParamSchema;

void common(ParamSchema& s, const char* q_default) {
  s.integer("horizon", 20, 3, 200, "N: knots of the shrinking horizon h = (T_F - t)/N");
  s.real("recalc_period_s", 0.01, "s", 1e-4, 1.0,
         "re-solve period (rounded to whole control periods)");
  s.real("final_solve_below_s", 0.05, "s", 0.0, 10.0,
         "end game: the last re-solve is at most this long before T_F (at least N control "
         "periods); its solution is then played out exactly, and the goal held after T_F");
  s.reals(
      "q_weight", q_default, "", -1e12, 1e12,
      "state weight Q: 3 values (q [1/rad^2], qd [s^2/rad^2], qdd [s^4/rad^2], every joint), "
      "9 (one 3x3 block per joint, row-major) or (3n)^2 (full, derivative-major); symmetric PSD");
  s.reals("r_weight", "[1.0e-6]", "s^6/rad^2", -1e12, 1e12,
          "jerk weight R: 1 value (every joint), n (per joint) or n^2 (full); symmetric positive "
          "definite");
  s.choice("solver", "structured", {"structured", "admm"},
           "structured: exact per-joint Goldfarb-Idnani (allocation-free); admm: OSQP-style "
           "general solver");
  s.real("limit_margin_rel", 1e-2, "", 0.0, 0.5,
         "QP velocity and acceleration bounds are the limits times (1 - this) (margin for the "
         "motion between knots, which the knot constraints do not bound)");
  s.real("position_margin_rad", 1e-4, "rad", 0.0, 0.1,
         "QP position bounds tightened by this (the knots bound the motion between them only "
         "approximately); relaxed where the current or terminal state is closer to the limit");
  s.choice("state_feedback", "nominal", {"nominal", "measured"},
           "nominal: re-solve from the controller's own nominal state (the triple integrator "
           "integrated with the commanded jerk) and send it at t + dt as q_ref/qd_ref/qdd_ref, so "
           "a joint-level servo (simbody position modes) tracks the plan; measured: re-solve from "
           "the measured state (references = one-step prediction from it: kinematic simulator "
           "only)");
  s.real("resync_threshold_rad", 0.0, "rad", 0.0, 10.0,
         "state_feedback nominal: restart the nominal state from the measured one (and re-solve) "
         "at a re-solve time when max |q_measured - q_nominal| exceeds this and the QP from the "
         "measured state is feasible; 0 = never (default: on simbody a threshold below the "
         "servo's lag destabilised the run, docs/mpc.md)");
  s.real("feasibility_tol", 1e-9, "", 1e-14, 1e-3, "structured solver: bound tolerance (relative)");
  s.integer("max_iterations", 2000, 10, 1000000, "structured solver: active-set change cap");
  s.real("admm_eps", 1e-7, "", 1e-12, 1e-2, "ADMM: eps_abs = eps_rel");
  s.integer("admm_max_iter", 20000, 10, 10000000, "ADMM: iteration cap");
  s.boolean("admm_polish", true, "ADMM: solution polishing");
  s.real("terminal_tolerance", 1e-6, "", 1e-12, 1.0,
         "start() check: accepted |x(T_F) - x_goal| (rad, rad/s, rad/s^2) of the simulated closed "
         "loop");
  s.boolean(
      "check_final_time", true,
      "with final_time_s > 0: simulate the closed loop in start() and refuse a T_F that fails "
      "(off: no check, path_cost is NaN)");
  s.real("final_time_resolution_s", 0.005, "s", 1e-4, 10.0,
         "bisection resolution of the T_F search");
  s.real("final_time_max_s", 60.0, "s", 0.01, 3600.0, "give up the T_F search beyond this");
  s.integer("dump_qp_step", -1, -1, 1e9,
            "write the QP of this re-solve (0-based) as JSON (-1: off)");
  s.path("dump_qp_file", "", "JSON file for dump_qp_step (standard form, hat variables)");
}

ParamSchema p2p_schema() {
  ParamSchema s;
  s.real("final_time_s", 0.0, "s", 0.0, 3600.0,
         "T_F: motion duration; 0 = the smallest feasible one found by the search");
  common(s, "[1.0, 1.0, 1.0]");
  return s;
}

ParamSchema tracking_schema() {
  ParamSchema s;
  s.real("final_time_s", 0.0, "s", 0.0, 3600.0,
         "T_F; 0 = the path's reference timing; larger values hold the goal reference longer");
  s.real("time_scale", 0.8, "", 0.01, 1.0,
         "reference timing (S-curve per segment) uses this fraction of the velocity limit "
         "(acceleration: square, jerk: cube); lowered by 0.8x up to 5 times if tracking fails");
  s.real("tracking_knot_s", 0.02, "s", 1e-3, 1.0,
         "knot spacing while the horizon does not reach T_F (rounded to control periods); the "
         "window's last knot is constrained to the reference state");
  common(s, "[1000.0, 1.0, 0.001]");
  return s;
}

Eigen::MatrixXd q_weight_from(const Params& p, int n) {
  const std::vector<double>& v = p.get_reals("q_weight");
  const int n3 = 3 * n;
  Eigen::MatrixXd block(3, 3);
  if (v.size() == 3) {
    block.setZero();
    for (int c = 0; c < 3; ++c) block(c, c) = v[static_cast<std::size_t>(c)];
  } else if (v.size() == 9) {
    for (int i = 0; i < 9; ++i) block(i / 3, i % 3) = v[static_cast<std::size_t>(i)];
  } else if (static_cast<int>(v.size()) == n3 * n3) {
    Eigen::MatrixXd full(n3, n3);
    for (int i = 0; i < n3 * n3; ++i) full(i / n3, i % n3) = v[static_cast<std::size_t>(i)];
    if ((full - full.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1 + full.cwiseAbs().maxCoeff()))
      p.fail("q_weight", "must be symmetric");
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(full, Eigen::EigenvaluesOnly);
    if (es.eigenvalues()(0) < -1e-12 * (1 + full.cwiseAbs().maxCoeff()))
      p.fail("q_weight", "must be positive semidefinite (smallest eigenvalue " +
                             std::to_string(es.eigenvalues()(0)) + ")");
    return full;
  } else {
    p.fail("q_weight", "needs 3, 9 or (3n)^2 = " + std::to_string(n3 * n3) + " values, got " +
                           std::to_string(v.size()));
  }
  if ((block - block.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1 + block.cwiseAbs().maxCoeff()))
    p.fail("q_weight", "must be symmetric");
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(block, Eigen::EigenvaluesOnly);
  if (es.eigenvalues()(0) < -1e-12 * (1 + block.cwiseAbs().maxCoeff()))
    p.fail("q_weight", "must be positive semidefinite (smallest eigenvalue " +
                           std::to_string(es.eigenvalues()(0)) + ")");
  Eigen::MatrixXd out(3, n3);
  for (int j = 0; j < n; ++j) out.block(0, 3 * j, 3, 3) = block;
  return out;
}

Eigen::MatrixXd r_weight_from(const Params& p, int n) {
  const std::vector<double>& v = p.get_reals("r_weight");
  if (v.size() == 1 || static_cast<int>(v.size()) == n) {
    Eigen::MatrixXd out(n, 1);
    for (int j = 0; j < n; ++j) {
      out(j, 0) = v.size() == 1 ? v[0] : v[static_cast<std::size_t>(j)];
      if (!(out(j, 0) > 0))
        p.fail("r_weight", "must be positive definite (entry " + std::to_string(j + 1) + " is " +
                               std::to_string(out(j, 0)) + ")");
    }
    return out;
  }
  if (static_cast<int>(v.size()) != n * n)
    p.fail("r_weight",
           "needs 1, n = " + std::to_string(n) + " or n^2 values, got " + std::to_string(v.size()));
  Eigen::MatrixXd full(n, n);
  for (int i = 0; i < n * n; ++i) full(i / n, i % n) = v[static_cast<std::size_t>(i)];
  if ((full - full.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1 + full.cwiseAbs().maxCoeff()))
    p.fail("r_weight", "must be symmetric");
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(full, Eigen::EigenvaluesOnly);
  if (!(es.eigenvalues()(0) > 0))
    p.fail("r_weight", "must be positive definite (smallest eigenvalue " +
                           std::to_string(es.eigenvalues()(0)) + ")");
  return full;
}

recede::mpc::MpcOptions options_from(const Params& p, int n, recede::mpc::MpcMode mode) {
  recede::mpc::MpcOptions o;
  o.mode = mode;
  o.horizon = static_cast<int>(p.get_int("horizon"));
  o.final_time_s = p.get_real("final_time_s");
  o.recalc_period_s = p.get_real("recalc_period_s");
  o.final_solve_below_s = p.get_real("final_solve_below_s");
  o.q_weight = q_weight_from(p, n);
  o.r_weight = r_weight_from(p, n);
  o.solver = p.get_string("solver") == "admm" ? recede::mpc::MpcSolver::kAdmm
                                              : recede::mpc::MpcSolver::kStructured;
  o.feasibility_tol = p.get_real("feasibility_tol");
  o.position_margin_rad = p.get_real("position_margin_rad");
  o.limit_margin_rel = p.get_real("limit_margin_rel");
  o.max_iterations = static_cast<int>(p.get_int("max_iterations"));
  o.admm_eps = p.get_real("admm_eps");
  o.admm_max_iter = static_cast<int>(p.get_int("admm_max_iter"));
  o.admm_polish = p.get_bool("admm_polish");
  o.terminal_tolerance = p.get_real("terminal_tolerance");
  o.final_time_resolution_s = p.get_real("final_time_resolution_s");
  o.final_time_max_s = p.get_real("final_time_max_s");
  o.check_final_time = p.get_bool("check_final_time");
  o.state_feedback = p.get_string("state_feedback") == "measured"
                         ? recede::mpc::MpcStateFeedback::kMeasured
                         : recede::mpc::MpcStateFeedback::kNominal;
  o.resync_threshold_rad = p.get_real("resync_threshold_rad");
  if (mode == recede::mpc::MpcMode::kTracking) {
    o.time_scale = p.get_real("time_scale");
    o.tracking_knot_s = p.get_real("tracking_knot_s");
  }
  o.dump_qp_step = static_cast<int>(p.get_int("dump_qp_step"));
  o.dump_qp_file = p.get_path("dump_qp_file").string();
  if (o.dump_qp_step >= 0 && o.dump_qp_file.empty())
    p.fail("dump_qp_file", "is required when dump_qp_step >= 0");
  return o;
}

std::unique_ptr<recede::PluginObject> create_p2p(const Params& p, recede::Context& context) {
  return std::make_unique<recede::mpc::JerkMpcController>(
      options_from(p, context.robot().dof(), recede::mpc::MpcMode::kPointToPoint),
      "mpc.point_to_point");
}

std::unique_ptr<recede::PluginObject> create_tracking(const Params& p, recede::Context& context) {
  return std::make_unique<recede::mpc::JerkMpcController>(
      options_from(p, context.robot().dof(), recede::mpc::MpcMode::kTracking), "mpc.tracking");
}

}  // namespace

RECEDE_PLUGIN(
    mpc_point_to_point,
    (recede::PluginInfo{
        .kind = recede::Kind::kController,
        .name = "mpc.point_to_point",
        .version = "1.0.0",
        .description = "jerk-model shrinking-horizon MPC to the goal, exact terminal state",
        .properties = recede::Property::kDeterministic,
        .features = recede::features_of<recede::mpc::JerkMpcController>(),
        .schema = &p2p_schema,
        .create = &create_p2p}))
RECEDE_PLUGIN(
    mpc_tracking,
    (recede::PluginInfo{
        .kind = recede::Kind::kController,
        .name = "mpc.tracking",
        .version = "1.0.0",
        .description = "jerk-model MPC tracking a time-parametrised path, exact terminal state",
        .properties = recede::Property::kDeterministic | recede::Property::kPathTracking,
        .features = recede::features_of<recede::mpc::JerkMpcController>(),
        .schema = &tracking_schema,
        .create = &create_tracking}))
