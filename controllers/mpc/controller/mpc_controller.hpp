#pragma once
// controller: mpc.point_to_point and mpc.tracking — the paper's jerk-model MPC.
//
// Model: per joint x = (q [rad], q̇ [rad/s], q̈ [rad/s²]), input jerk [rad/s³], first-order hold
// (jerk linear between knots). Each re-solve (every recalc_period_s, on the control grid) solves
//   min Σ_{k=1..N} (x_k − r_k)ᵀ Q (x_k − r_k) + Σ_{k=0..N} u_kᵀ R u_k
//   s.t. FOH dynamics from the nominal or measured state (state_feedback), u_0 = the jerk now,
//        x_N = x_goal (hard, linked through the dynamics), box limits on q, q̇, q̈ at every knot
//        and on the jerk at every input (the robot's limits),
// with a shrinking horizon h = (T_F − t_k)/N, N fixed; r_k = x_goal (point_to_point) or the
// time-parametrised path reference x_ref(t_k + k h) (tracking). Tracking first runs a receding
// phase while t_k + N·tracking_knot_s < T_F: h = tracking_knot_s and the terminal equality is on
// the reference state x_ref(t_k + N h) (a feasible state on the path); then it shrinks to the goal.
// Between re-solves the command is the linear interpolation of the current solution's knot inputs,
// sampled at t and t + dt. End game: the last re-solve happens at t_last = T_F − N·m·dt (m ≥ 1
// whole control periods per knot, the largest m with T_F − t_last ≤ max(final_solve_below_s,
// N·dt)); its knots lie on the control grid, so playing it out to T_F is exact in a kinematic
// simulator. At t ≥ T_F the controller holds the goal (zero jerk) and reports kFinished. start()
// simulates the closed loop on the exact kinematic model to check the chosen T_F (every 1 kHz
// sample within the limits, every QP solved, goal reached); with final_time_s = 0 it also searches
// the smallest such T_F (see docs/mpc.md). step() is noexcept and allocation-free with the
// structured solver (the ADMM solver allocates, and so does the optional QP dump). Thread model:
// one controller per thread.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <recede/controller.hpp>

namespace recede::mpc {

enum class MpcMode { kPointToPoint, kTracking };
enum class MpcSolver { kStructured, kAdmm };
/// What the re-solves start from and what the Command's q_ref/qd_ref/qdd_ref are.
///   kMeasured: each re-solve starts from the measured state; the references are the measured
///              state advanced one period with the commanded jerk (carry no tracking information:
///              only for simulators that integrate the jerk themselves, e.g. kinematic).
///   kNominal:  the controller keeps its own nominal state (the triple integrator integrated
///              exactly with the jerk it commands), re-solves from it and sends the nominal state
///              at t + dt as the references, so a joint-level servo tracks the MPC's plan. It is
///              re-synchronised to the measured state when |q_measured − q_nominal|∞ exceeds
///              resync_threshold_rad (0: never) at a re-solve time, if the QP from the measured
///              state is feasible (else the nominal plan goes on); a step out of sequence always
///              restarts the nominal state from the measured one.
enum class MpcStateFeedback { kMeasured, kNominal };

/// Checked options (see mpc_plugin.cpp for the parameter schema, units and ranges).
struct MpcOptions {
  MpcMode mode = MpcMode::kPointToPoint;
  int horizon = 20;                   ///< N knots
  double final_time_s = 0.0;          ///< T_F [s]; 0 = automatic (smallest feasible found)
  double recalc_period_s = 0.01;      ///< re-solve period [s] (rounded to control periods)
  double final_solve_below_s = 0.05;  ///< the last re-solve is at most this long before T_F [s]
  Eigen::MatrixXd q_weight;           ///< 3 x 3n (per-joint blocks) or 3n x 3n (derivative-major)
  Eigen::MatrixXd r_weight;           ///< n x 1 or n x n
  MpcSolver solver = MpcSolver::kStructured;
  double feasibility_tol = 1e-9;  ///< structured solver, relative
  int max_iterations = 2000;      ///< structured solver, active-set changes
  double admm_eps = 1e-7;         ///< ADMM eps_abs = eps_rel
  int admm_max_iter = 20000;
  bool admm_polish = true;
  double terminal_tolerance =
      1e-6;  ///< accepted |x(T_F) − x_goal|∞ in the check [rad, rad/s, rad/s²]
  double final_time_resolution_s = 0.005;  ///< bisection stops at this bracket width [s]
  double final_time_max_s = 60.0;          ///< search cap [s]
  double time_scale = 0.8;         ///< tracking: reference timing uses this fraction of the limits
  double limit_margin_rel = 1e-2;  ///< QP velocity/acceleration bounds scaled by (1 − this)
  double position_margin_rad = 1e-4;  ///< QP position bounds tightened by this (see solve_at)
  double tracking_knot_s = 0.02;      ///< tracking: knot spacing of the receding phase [s]
  MpcStateFeedback state_feedback = MpcStateFeedback::kNominal;
  double resync_threshold_rad = 0.0;  ///< kNominal: re-sync above this deviation [rad]; 0 = never
  bool check_final_time = true;       ///< p2p with final_time_s > 0: run the closed-loop check
  int dump_qp_step = -1;              ///< index of the re-solve to write as JSON (-1: off)
  std::string dump_qp_file;
};

/// Why a start() check or a step failed.
enum class MpcFailure {
  kNone,
  kNonFiniteState,  ///< step() got NaN/inf or a wrongly sized state
  kSolveFailed,     ///< a re-solve failed and there was no earlier solution to play out
  kNotStarted,
};

class JerkMpcController final : public Controller, public PathCost {
 public:
  JerkMpcController(MpcOptions options, std::string name);
  ~JerkMpcController() override;

  void start(const ControlTask& task) override;
  ControlStatus step(double t_s, const JointState& state, Command& out) noexcept override;
  std::string message() const override;
  /// ∫_0^{T_F} (x − x_goal)ᵀ Q (x − x_goal) + uᵀ R u dt over the closed loop simulated on the exact
  /// kinematic model (the trajectory that is executed, not a QP's prediction); +inf when the task
  /// cannot be executed. Resets the controller: call start() again before step().
  double path_cost(const ControlTask& task) override;
  std::optional<double> planned_duration_s() const override;

  /// Re-solves done by step() since start() (live run only).
  long solves() const noexcept;
  /// Re-solves that failed (the previous solution was played on).
  long failed_solves() const noexcept;
  /// The closed-loop cost computed in start() (see path_cost).
  double predicted_cost() const noexcept;
  /// The lower bound of T_F from per-joint time-optimal rest-to-rest profiles [s] (p2p).
  double final_time_lower_bound_s() const noexcept;
  /// True when the last step() re-solved the QP.
  bool last_step_solved() const noexcept;
  /// kNominal: re-synchronisations of the nominal state to the measured one since start().
  long resyncs() const noexcept;
  /// kNominal: the largest |q_measured − q_nominal|∞ seen by step() since start() [rad].
  double max_deviation_rad() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Per joint time-optimal rest-to-rest duration [s] over |distance| with symmetric limits.
double time_optimal_rest_to_rest_s(double distance, double v_max, double a_max, double j_max);

}  // namespace recede::mpc
