#include "recede/mpc/foh.hpp"

#include <random>

#include <gtest/gtest.h>

namespace recede::mpc {
namespace {

// Exact state after time t of constant-slope jerk j(τ) = a + b τ by repeated integration,
// evaluated independently by composite Simpson quadrature of the jerk (exact for the cubic
// integrands involved).
Eigen::Vector3d integrate_numerically(const Eigen::Vector3d& x, double a, double b, double t) {
  // qdd(τ) = qdd0 + ∫0^τ j ; qd(τ) = qd0 + ∫0^τ qdd ; q(τ) = q0 + ∫0^τ qd.
  auto jerk = [&](double s) { return a + b * s; };
  auto simpson = [](auto f, double lo, double hi) {
    const int m = 64;
    const double hh = (hi - lo) / m;
    double s = f(lo) + f(hi);
    for (int i = 1; i < m; ++i) s += (i % 2 ? 4.0 : 2.0) * f(lo + i * hh);
    return s * hh / 3.0;
  };
  auto qdd = [&](double s) { return x(2) + simpson(jerk, 0.0, s); };
  auto qd = [&](double s) { return x(1) + simpson(qdd, 0.0, s); };
  auto q = [&](double s) { return x(0) + simpson(qd, 0.0, s); };
  return Eigen::Vector3d(q(t), qd(t), qdd(t));
}

TEST(FohTest, MatricesMatchClosedForm) {
  const double h = 0.07;
  const FohMatrices m = foh_matrices(h);
  EXPECT_DOUBLE_EQ(m.phi(0, 1), h);
  EXPECT_DOUBLE_EQ(m.phi(0, 2), h * h / 2);
  EXPECT_DOUBLE_EQ(m.phi(1, 2), h);
  EXPECT_NEAR(m.b0(0), h * h * h / 8, 1e-18);
  EXPECT_NEAR(m.b0(1), h * h / 3, 1e-16);
  EXPECT_NEAR(m.b0(2), h / 2, 1e-16);
  EXPECT_NEAR(m.b1(0), h * h * h / 24, 1e-18);
  EXPECT_NEAR(m.b1(1), h * h / 6, 1e-16);
  EXPECT_NEAR(m.b1(2), h / 2, 1e-16);
  EXPECT_NEAR((m.b0 + m.b1 - m.gamma).norm(), 0.0, 1e-16);
}

TEST(FohTest, StepMatchesExactIntegralOfInterpolatedJerk) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double h = 0.005 + 0.3 * (d(rng) + 1.0);
    const Eigen::Vector3d x(d(rng), 2 * d(rng), 10 * d(rng));
    const double uk = 5000 * d(rng), uk1 = 5000 * d(rng);
    const FohMatrices m = foh_matrices(h);
    const Eigen::Vector3d y = foh_step(m, x, uk, uk1);
    const Eigen::Vector3d ref = integrate_numerically(x, uk, (uk1 - uk) / h, h);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(y(c), ref(c), 1e-9 * (1.0 + std::abs(ref(c))));
    const Eigen::Vector3d ya = foh_advance(x, uk, uk1, h, h);
    EXPECT_NEAR((ya - y).norm(), 0.0, 1e-9 * (1.0 + y.norm()));
    const double dt = 0.37 * h;
    const Eigen::Vector3d yp = foh_advance(x, uk, uk1, h, dt);
    const Eigen::Vector3d rp = integrate_numerically(x, uk, (uk1 - uk) / h, dt);
    EXPECT_NEAR((yp - rp).norm(), 0.0, 1e-9 * (1.0 + rp.norm()));
  }
}

TEST(FohTest, PropagateChainsSteps) {
  const FohMatrices m = foh_matrices(0.1);
  Eigen::VectorXd u(4);
  u << 1.0, -2.0, 3.0, 0.5;
  Eigen::MatrixXd x(3, 4);
  foh_propagate(m, Eigen::Vector3d(0.1, 0.2, 0.3), u, x);
  Eigen::Vector3d s(0.1, 0.2, 0.3);
  for (int k = 0; k < 3; ++k) s = foh_step(m, s, u(k), u(k + 1));
  EXPECT_NEAR((x.col(3) - s).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace recede::mpc
