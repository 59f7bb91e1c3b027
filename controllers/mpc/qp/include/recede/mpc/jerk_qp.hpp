#pragma once
// Structure-exploiting exact QP solver for the jerk-model MPC (n joints, each a triple integrator
// with first-order-hold jerk, horizon N knots, step h [s]). Condenses the states away per joint
// and solves the dense strictly convex QP with the Goldfarb–Idnani dual active-set method.
// Thread model: a JerkQpSolver is a mutable workspace; use one per thread.
//
// Layouts (SI units everywhere):
//   state x (3n) is derivative-major: [q(0..n-1) rad; q̇(0..n-1) rad/s; q̈(0..n-1) rad/s²]
//   inputs u_0..u_N (jerk, rad/s³): u_k is the jerk at knot k, interpolated linearly in between.
// Decision variables: u_0..u_N (u_0 fixed to u0 when u0_fixed), states x_1..x_N eliminated.
// Cost: Σ_{k=1..N} (x_k − r_k)ᵀ Q (x_k − r_k) + Σ_{k=0..N} u_kᵀ R u_k  (u_N is penalised by
// the same R; a fixed u_0 contributes a constant); r_k = x_goal, or x_ref.col(k-1) when given.
// Hard constraints: FOH dynamics, x_N = x_goal,
// q_min ≤ q_k ≤ q_max, |q̇_k| ≤ qd_max, |q̈_k| ≤ qdd_max for k = 1..N, |u_k| ≤ jerk_max for all k.

#include <memory>

#include <Eigen/Core>

namespace recede::mpc {

enum class JerkQpStatus {
  solved,          ///< optimal to working precision (see residual fields)
  infeasible,      ///< proven infeasible; `detail` says why; u/x are NOT a solution
  max_iterations,  ///< active-set iteration cap hit; u/x are not a solution
  invalid_input,   ///< NaN/inf, non-PD weights, h ≤ 0, bad sizes, solver not set up
};

const char* to_string(JerkQpStatus s) noexcept;

/// One MPC instance. Weights: q_weight is either 3 x 3n (per-joint 3x3 blocks side by side, block j
/// ordered (q_j, q̇_j, q̈_j)) or 3n x 3n full (state layout above); r_weight is either n x 1 / 1 x n
/// (per-joint scalar) or n x n full. Q must be symmetric PSD, R symmetric PD.
struct JerkQpProblem {
  int n_joints = 0;
  int horizon = 0;           ///< N ≥ 3 knots (≤ max_horizon of setup)
  double h_s = 0.0;          ///< knot spacing [s], > 0
  Eigen::VectorXd x0;        ///< current state (3n)
  Eigen::VectorXd x_goal;    ///< terminal state (3n), must satisfy the limits
  Eigen::VectorXd q_min;     ///< [rad] (n)
  Eigen::VectorXd q_max;     ///< [rad] (n)
  Eigen::VectorXd qd_max;    ///< [rad/s] (n), symmetric
  Eigen::VectorXd qdd_max;   ///< [rad/s²] (n), symmetric
  Eigen::VectorXd jerk_max;  ///< [rad/s³] (n), symmetric
  Eigen::MatrixXd q_weight;  ///< 3 x 3n or 3n x 3n
  Eigen::MatrixXd r_weight;  ///< n x 1, 1 x n or n x n
  bool u0_fixed = false;     ///< fix u_0 = u0 (jerk continuity across re-solves)
  Eigen::VectorXd u0;        ///< [rad/s³] (n), used when u0_fixed
  /// Optional time-varying cost reference: 3n x N, column k-1 is the reference of knot k
  /// (k = 1..N), same layout as x. Empty (0 x 0): the cost tracks x_goal at every knot. The
  /// terminal equality is always x_N = x_goal.
  Eigen::MatrixXd x_ref;
};

struct JerkQpOptions {
  int max_iterations = 2000;      ///< cap on active-set changes per solve
  double feasibility_tol = 1e-9;  ///< relative to each bound's half-width (scaled units)
  bool warm_start = true;         ///< start from the previous active set (re-validated)
};

/// Result. Call resize(n, N) once before solve() to keep solve() allocation-free.
struct JerkQpSolution {
  JerkQpStatus status = JerkQpStatus::invalid_input;
  const char* detail = "";    ///< static string: reason for infeasible / invalid_input
  int failed_joint = -1;      ///< joint whose sub-QP failed (-1: none or coupled)
  Eigen::MatrixXd u;          ///< n x (N+1) jerk at knots [rad/s³]
  Eigen::MatrixXd x;          ///< 3n x (N+1) states at knots, column 0 = x0
  double cost = 0.0;          ///< optimal cost (definition in file header)
  double primal_residual = 0;   ///< max bound violation over all knots/inputs and |x_N − x_goal|∞
  double terminal_residual = 0;  ///< |x_N − x_goal|∞ (mixed units)
  double kkt_residual = 0.0;  ///< |∇ₓᵤL|∞ of the uncondensed problem, relative to its term scale
  int iterations = 0;         ///< active-set changes, summed over joints
  int active_constraints = 0;  ///< active inequalities at the solution (all joints)
  void resize(int n_joints, int horizon);
};

class JerkQpSolver final {
 public:
  JerkQpSolver();
  ~JerkQpSolver();
  JerkQpSolver(JerkQpSolver&&) noexcept;
  JerkQpSolver& operator=(JerkQpSolver&&) noexcept;
  JerkQpSolver(const JerkQpSolver&) = delete;
  JerkQpSolver& operator=(const JerkQpSolver&) = delete;

  /// Allocates every workspace. allow_coupled_weights reserves (n(N+1))² storage for full
  /// (non-block-diagonal) Q/R; without it such problems return invalid_input.
  void setup(int n_joints, int max_horizon, bool allow_coupled_weights = false);

  /// Solves; no heap allocation if `out` was resized to (n, N). Never throws.
  JerkQpStatus solve(const JerkQpProblem& problem, JerkQpSolution& out) noexcept;

  JerkQpOptions& options() noexcept;
  /// Forgets the stored active sets (next solve is cold).
  void reset_warm_start() noexcept;
  /// Drops cached factorisations (next solve recomputes them).
  void clear_cache() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace recede::mpc
