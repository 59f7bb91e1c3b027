#pragma once
// Standard-form (½ vᵀPv + qᵀv, l ≤ Av ≤ u) export of the jerk-MPC QP and a JSON writer, so the
// structure-exploiting JerkQpSolver and the general AdmmQpSolver can be run on the identical QP.
// Includes <Eigen/SparseCore> through admm_qp.hpp.

#include <string>

#include <Eigen/Core>

#include "recede/mpc/admm_qp.hpp"
#include "recede/mpc/jerk_qp.hpp"

namespace recede::mpc {

/// Uncondensed sparse form of a JerkQpProblem in non-dimensional variables (an exact change of
/// variables with the same optimum): v = [x̂_1 … x̂_N, û_0 … û_N] with x̂_k = S x_k,
/// S = diag(1 [q], h [q̇], h² [q̈]) applied per joint in the derivative-major layout, û_k = h³ u_k.
/// Rows of A: 3nN FOH dynamics equalities, 3n terminal equalities x̂_N = ĝ, 3n(N−1) state boxes
/// (knots 1..N−1; knot N is fixed by the terminal rows), n(N+1) jerk boxes (u_0: l = u = h³u0 when
/// fixed). Cost = ½ vᵀPv + qᵀv + cost_offset equals the JerkQpSolution::cost definition.
struct JerkQpStandardForm {
  SparseQp qp;
  double cost_offset = 0.0;
  double h_s = 0.0;
  int n_joints = 0;
  int horizon = 0;
  /// index in v of component r (0..3n−1, derivative-major) of x̂_k, k = 1..N
  int state_index(int k, int r) const { return 3 * n_joints * (k - 1) + r; }
  /// index in v of û_k for joint j, k = 0..N
  int input_index(int k, int j) const { return 3 * n_joints * horizon + n_joints * k + j; }
};

/// Builds the standard form. Returns false if sizes are inconsistent or h_s ≤ 0 (no other checks).
bool build_jerk_qp_standard_form(const JerkQpProblem& problem, JerkQpStandardForm& out);

/// Converts a standard-form solution v back to physical u (n x (N+1)) and x (3n x (N+1), col 0 = x0).
void jerk_solution_from_standard_form(const JerkQpStandardForm& form, const Eigen::VectorXd& v,
                                      const Eigen::VectorXd& x0, Eigen::MatrixXd& u,
                                      Eigen::MatrixXd& x);

/// Writes {"P","A": {rows, cols, i, j, v} (0-based triplets; P upper triangle only),
/// "q","l","u","x","y": arrays, "status": string} with %.17g; infinite bounds are written as
/// ±1e20 (kAdmmInfinity). x / y may be empty. Returns false if the file cannot be written.
bool write_qp_json(const std::string& path, const SparseQp& qp, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& y, const char* status);

}  // namespace recede::mpc
