#pragma once
// First-order-hold (FOH) discretisation of one joint modelled as a triple integrator.
// State x = (q [rad], q̇ [rad/s], q̈ [rad/s²]); input = jerk u [rad/s³], linearly interpolated
// between knots spaced h [s]:  x_{k+1} = Φ x_k + b0 u_k + b1 u_{k+1},  b0 = Γ − Γ₁/h, b1 = Γ₁/h.
// Thread model: free functions, no state.

#include <Eigen/Core>

namespace recede::mpc {

/// Discretisation matrices for step h_s [s]. Precondition: h_s > 0.
struct FohMatrices {
  Eigen::Matrix3d phi;     ///< [[1,h,h²/2],[0,1,h],[0,0,1]]
  Eigen::Vector3d gamma;   ///< Γ  = [h³/6, h²/2, h]ᵀ  (response to constant unit jerk)
  Eigen::Vector3d gamma1;  ///< Γ₁ = [h⁴/24, h³/6, h²/2]ᵀ (response to unit-slope jerk ramp × h)
  Eigen::Vector3d b0;      ///< Γ − Γ₁/h = [h³/8, h²/3, h/2]ᵀ, multiplies u_k
  Eigen::Vector3d b1;      ///< Γ₁/h    = [h³/24, h²/6, h/2]ᵀ, multiplies u_{k+1}
};

/// Returns Φ, Γ, Γ₁, b0, b1 for step h_s [s] (h_s > 0).
FohMatrices foh_matrices(double h_s);

/// One FOH step: Φ x + b0 u_k + b1 u_k1.
Eigen::Vector3d foh_step(const FohMatrices& m, const Eigen::Vector3d& x, double u_k, double u_k1);

/// Exact state after dt_s ∈ [0, h_s] of the jerk ramp u_k → u_k1 (which reaches u_k1 at h_s).
/// Use it to advance the plant by less than one MPC interval. The jerk at dt_s is
/// u_k + (u_k1 − u_k) dt_s / h_s.
Eigen::Vector3d foh_advance(const Eigen::Vector3d& x, double u_k, double u_k1, double h_s,
                            double dt_s);

/// Propagates knots: x_out.col(0) = x0, x_out.col(k+1) = step(x_out.col(k), u(k), u(k+1)).
/// Preconditions: u.size() = N+1, x_out is 3 x (N+1). No allocation.
void foh_propagate(const FohMatrices& m, const Eigen::Vector3d& x0,
                   const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::MatrixXd> x_out);

}  // namespace recede::mpc
