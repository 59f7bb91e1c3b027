#include "recede/mpc/foh.hpp"

namespace recede::mpc {

FohMatrices foh_matrices(double h_s) {
  const double h = h_s;
  const double h2 = h * h;
  const double h3 = h2 * h;
  FohMatrices m;
  m.phi << 1.0, h, 0.5 * h2, 0.0, 1.0, h, 0.0, 0.0, 1.0;
  m.gamma << h3 / 6.0, h2 / 2.0, h;
  m.gamma1 << h3 * h / 24.0, h3 / 6.0, h2 / 2.0;
  m.b1 = m.gamma1 / h;
  m.b0 = m.gamma - m.b1;
  return m;
}

Eigen::Vector3d foh_step(const FohMatrices& m, const Eigen::Vector3d& x, double u_k, double u_k1) {
  return m.phi * x + m.b0 * u_k + m.b1 * u_k1;
}

Eigen::Vector3d foh_advance(const Eigen::Vector3d& x, double u_k, double u_k1, double h_s,
                            double dt_s) {
  const double a = u_k;
  const double b = (u_k1 - u_k) / h_s;  // jerk slope [rad/s^4]
  const double t = dt_s;
  const double t2 = t * t;
  const double t3 = t2 * t;
  Eigen::Vector3d y;
  y(2) = x(2) + a * t + b * t2 / 2.0;
  y(1) = x(1) + x(2) * t + a * t2 / 2.0 + b * t3 / 6.0;
  y(0) = x(0) + x(1) * t + x(2) * t2 / 2.0 + a * t3 / 6.0 + b * t3 * t / 24.0;
  return y;
}

void foh_propagate(const FohMatrices& m, const Eigen::Vector3d& x0,
                   const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::MatrixXd> x_out) {
  x_out.col(0) = x0;
  for (Eigen::Index k = 0; k + 1 < u.size(); ++k) {
    x_out.col(k + 1) = m.phi * x_out.col(k) + m.b0 * u(k) + m.b1 * u(k + 1);
  }
}

}  // namespace recede::mpc
