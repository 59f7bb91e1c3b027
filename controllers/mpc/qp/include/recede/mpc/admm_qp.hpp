#pragma once
// General sparse convex QP solver, OSQP's algorithm (Stellato et al. 2020):
//   minimise ½ xᵀ P x + qᵀ x  subject to  l ≤ A x ≤ u
// ADMM with step sizes rho (per row; equality rows get rho·1e3) and sigma, over-relaxation alpha,
// Ruiz equilibration, adaptive rho (refactorisation only when rho changes), termination on
// eps_abs/eps_rel, primal/dual infeasibility certificates and optional solution polishing.
// The quasi-definite KKT matrix [P+σI Aᵀ; A −diag(1/ρ)] is factorised with SimplicialLDLT.
// Bounds with |value| ≥ kAdmmInfinity are treated as infinite. Thread model: one solver per thread.

#include <memory>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace recede::mpc {

inline constexpr double kAdmmInfinity = 1e20;

/// Standard form. P: n x n symmetric PSD (full or upper triangle stored; only the upper triangle
/// is read). A: m x n. q: n. l, u: m with l ≤ u (l = u: equality row).
struct SparseQp {
  Eigen::SparseMatrix<double> p;
  Eigen::VectorXd q;
  Eigen::SparseMatrix<double> a;
  Eigen::VectorXd l;
  Eigen::VectorXd u;
};

struct AdmmSettings {
  double rho = 0.1;
  double sigma = 1e-6;
  double alpha = 1.6;
  double eps_abs = 1e-5;
  double eps_rel = 1e-5;
  double eps_prim_inf = 1e-5;
  double eps_dual_inf = 1e-5;
  int max_iter = 10000;
  int scaling_iters = 10;         ///< Ruiz iterations (0: off)
  bool adaptive_rho = true;
  int adaptive_rho_interval = 25; ///< iterations between rho updates
  double adaptive_rho_tolerance = 5.0;
  int check_termination = 5;      ///< check every k iterations
  bool polish = false;
  double polish_delta = 1e-6;
  int polish_refine_iter = 5;
};

enum class AdmmStatus { solved, primal_infeasible, dual_infeasible, max_iterations, invalid_input };

const char* to_string(AdmmStatus s) noexcept;

struct AdmmResult {
  AdmmStatus status = AdmmStatus::invalid_input;
  Eigen::VectorXd x;  ///< primal solution (or dual-infeasibility certificate direction)
  Eigen::VectorXd y;  ///< multipliers of l ≤ Ax ≤ u (or primal-infeasibility certificate)
  double objective = 0.0;
  double prim_res = 0.0;  ///< |Ax − z|∞ unscaled
  double dual_res = 0.0;  ///< |Px + q + Aᵀy|∞ unscaled
  int iterations = 0;
  int rho_updates = 0;
  bool polished = false;
};

class AdmmQpSolver final {
 public:
  AdmmQpSolver();
  ~AdmmQpSolver();
  AdmmQpSolver(AdmmQpSolver&&) noexcept;
  AdmmQpSolver& operator=(AdmmQpSolver&&) noexcept;
  AdmmQpSolver(const AdmmQpSolver&) = delete;
  AdmmQpSolver& operator=(const AdmmQpSolver&) = delete;

  /// Copies, checks and scales the problem and factorises the KKT matrix. Returns
  /// invalid_input (sizes, NaN, l > u, non-square P) or solved (= ready).
  AdmmStatus setup(const SparseQp& qp, const AdmmSettings& settings = {});
  /// Runs ADMM from the current iterate (zero after setup, or the warm start).
  AdmmStatus solve(AdmmResult& out);
  /// Warm start in unscaled units (x: n, y: m).
  void warm_start(const Eigen::VectorXd& x, const Eigen::VectorXd& y);
  /// Replaces q / bounds (same sizes), keeps the factorisation.
  AdmmStatus update_q(const Eigen::VectorXd& q);
  AdmmStatus update_bounds(const Eigen::VectorXd& l, const Eigen::VectorXd& u);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace recede::mpc
