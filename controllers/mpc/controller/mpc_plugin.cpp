// controller: mpc.point_to_point and mpc.tracking — descriptors, parameter schema and checks.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include <recede/context.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "mpc_controller.hpp"

namespace {

using recede::ParamBinding;
using recede::Params;
using recede::ParamSchema;

/// MpcOptions plus the YAML form of what it stores differently: the weights (1, n or more values,
/// made dof-sized matrices by options_from()) and the dump file (a path, resolved against the
/// config). These hide the base's fields of the same names.
struct MpcParams : recede::mpc::MpcOptions {
  std::vector<double> q_weight = {1.0, 1.0, 1.0};
  std::vector<double> r_weight = {1.0e-6};
  std::filesystem::path dump_qp_file;
};

/// The parameters both controllers share (after their own leading ones).
ParamBinding<MpcParams>& common(ParamBinding<MpcParams>& b) {
  using O = MpcParams;
  return b
      .integer("horizon", &O::horizon, 3, 200, "N: knots of the shrinking horizon h = (T_F - t)/N")
      .real("recalc_period_s", &O::recalc_period_s, "s", 1e-4, 1.0,
            "re-solve period (rounded to whole control periods)")
      .real("final_solve_below_s", &O::final_solve_below_s, "s", 0.0, 10.0,
            "end game: the last re-solve is at most this long before T_F (at least N control "
            "periods); its solution is then played out exactly, and the goal held after T_F")
      .reals("q_weight", &O::q_weight, "", -1e12, 1e12,
             "state weight Q: 3 values (q [1/rad^2], qd [s^2/rad^2], qdd [s^4/rad^2], every "
             "joint), 9 (one 3x3 block per joint, row-major) or (3n)^2 (full, derivative-major); "
             "symmetric PSD")
      .reals("r_weight", &O::r_weight, "s^6/rad^2", -1e12, 1e12,
             "jerk weight R: 1 value (every joint), n (per joint) or n^2 (full); symmetric "
             "positive definite")
      .choice("solver", &O::solver,
              {{"structured", recede::mpc::MpcSolver::kStructured},
               {"admm", recede::mpc::MpcSolver::kAdmm}},
              "structured: exact per-joint Goldfarb-Idnani (allocation-free); admm: OSQP-style "
              "general solver")
      .real("limit_margin_rel", &O::limit_margin_rel, "", 0.0, 0.5,
            "QP velocity and acceleration bounds are the limits times (1 - this) (margin for the "
            "motion between knots, which the knot constraints do not bound)")
      .real("position_margin_rad", &O::position_margin_rad, "rad", 0.0, 0.1,
            "QP position bounds tightened by this (the knots bound the motion between them only "
            "approximately); relaxed where the current or terminal state is closer to the limit")
      .choice("state_feedback", &O::state_feedback,
              {{"nominal", recede::mpc::MpcStateFeedback::kNominal},
               {"measured", recede::mpc::MpcStateFeedback::kMeasured}},
              "nominal: re-solve from the controller's own nominal state (the triple integrator "
              "integrated with the commanded jerk) and send it at t + dt as "
              "q_ref/qd_ref/qdd_ref, so a joint-level servo (simbody position modes) tracks the "
              "plan; measured: re-solve from the measured state (references = one-step "
              "prediction from it: kinematic simulator only)")
      .real("resync_threshold_rad", &O::resync_threshold_rad, "rad", 0.0, 10.0,
            "state_feedback nominal: restart the nominal state from the measured one (and "
            "re-solve) at a re-solve time when max |q_measured - q_nominal| exceeds this and the "
            "QP from the measured state is feasible; 0 = never (default: on simbody a threshold "
            "below the servo's lag destabilised the run, docs/mpc.md)")
      .real("feasibility_tol", &O::feasibility_tol, "", 1e-14, 1e-3,
            "structured solver: bound tolerance (relative)")
      .integer("max_iterations", &O::max_iterations, 10, 1000000,
               "structured solver: active-set change cap")
      .real("admm_eps", &O::admm_eps, "", 1e-12, 1e-2, "ADMM: eps_abs = eps_rel")
      .integer("admm_max_iter", &O::admm_max_iter, 10, 10000000, "ADMM: iteration cap")
      .boolean("admm_polish", &O::admm_polish, "ADMM: solution polishing")
      .real("terminal_tolerance", &O::terminal_tolerance, "", 1e-12, 1.0,
            "start() check: accepted |x(T_F) - x_goal| (rad, rad/s, rad/s^2) of the simulated "
            "closed loop")
      .boolean("check_final_time", &O::check_final_time,
               "with final_time_s > 0: simulate the closed loop in start() and refuse a T_F that "
               "fails (off: no check, path_cost is NaN)")
      .real("final_time_resolution_s", &O::final_time_resolution_s, "s", 1e-4, 10.0,
            "bisection resolution of the T_F search")
      .real("final_time_max_s", &O::final_time_max_s, "s", 0.01, 3600.0,
            "give up the T_F search beyond this")
      .integer("dump_qp_step", &O::dump_qp_step, -1, 1e9,
               "write the QP of this re-solve (0-based) as JSON (-1: off)")
      .path("dump_qp_file", &O::dump_qp_file,
            "JSON file for dump_qp_step (standard form, hat variables)");
}

ParamBinding<MpcParams> p2p_binding() {
  ParamBinding<MpcParams> b;
  b.real("final_time_s", &MpcParams::final_time_s, "s", 0.0, 3600.0,
         "T_F: motion duration; 0 = the smallest feasible one found by the search");
  return common(b);
}

ParamBinding<MpcParams> tracking_binding() {
  MpcParams defaults;
  defaults.q_weight = {1000.0, 1.0, 0.001};
  ParamBinding<MpcParams> b(defaults);
  b.real("final_time_s", &MpcParams::final_time_s, "s", 0.0, 3600.0,
         "T_F; 0 = the path's reference timing; larger values hold the goal reference longer")
      .real("time_scale", &MpcParams::time_scale, "", 0.01, 1.0,
            "reference timing (S-curve per segment) uses this fraction of the velocity limit "
            "(acceleration: square, jerk: cube); lowered by 0.8x up to 5 times if tracking "
            "fails")
      .real("tracking_knot_s", &MpcParams::tracking_knot_s, "s", 1e-3, 1.0,
            "knot spacing while the horizon does not reach T_F (rounded to control periods); the "
            "window's last knot is constrained to the reference state");
  return common(b);
}

ParamSchema p2p_schema() { return p2p_binding().schema(); }
ParamSchema tracking_schema() { return tracking_binding().schema(); }

Eigen::MatrixXd q_weight_from(const std::vector<double>& v, const Params& p, int n) {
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

Eigen::MatrixXd r_weight_from(const std::vector<double>& v, const Params& p, int n) {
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

recede::mpc::MpcOptions options_from(const MpcParams& m, const Params& p, int n,
                                     recede::mpc::MpcMode mode) {
  recede::mpc::MpcOptions o = m;  // the fields a parameter sets as is
  o.mode = mode;
  o.q_weight = q_weight_from(m.q_weight, p, n);
  o.r_weight = r_weight_from(m.r_weight, p, n);
  o.dump_qp_file = m.dump_qp_file.string();
  if (o.dump_qp_step >= 0 && o.dump_qp_file.empty())
    p.fail("dump_qp_file", "is required when dump_qp_step >= 0");
  return o;
}

std::unique_ptr<recede::PluginObject> create_p2p(const Params& p, recede::Context& context) {
  const MpcParams m = p2p_binding().bind(p);
  return std::make_unique<recede::mpc::JerkMpcController>(
      options_from(m, p, context.robot().dof(), recede::mpc::MpcMode::kPointToPoint),
      "mpc.point_to_point");
}

std::unique_ptr<recede::PluginObject> create_tracking(const Params& p, recede::Context& context) {
  const MpcParams m = tracking_binding().bind(p);
  return std::make_unique<recede::mpc::JerkMpcController>(
      options_from(m, p, context.robot().dof(), recede::mpc::MpcMode::kTracking), "mpc.tracking");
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
