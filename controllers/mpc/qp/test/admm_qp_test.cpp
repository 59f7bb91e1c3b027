// ADMM on random generic QPs against a brute-force active-set enumeration (exact for strictly
// convex QPs), plus infeasibility certificates, degenerate rows and invalid input.

#include "recede/mpc/admm_qp.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace recede::mpc {
namespace {

using Dense = Eigen::MatrixXd;

struct Reference {
  bool feasible = false;
  Eigen::VectorXd x;
  double objective = std::numeric_limits<double>::infinity();
};

// Enumerates every row state (inactive / at lower / at upper), solves
// the equality-constrained KKT system and keeps the best point that is primal and dual feasible.
Reference brute_force(const Dense& p, const Eigen::VectorXd& q, const Dense& a,
                      const Eigen::VectorXd& l, const Eigen::VectorXd& u) {
  const int n = static_cast<int>(q.size());
  const int m = static_cast<int>(l.size());
  Reference best;
  std::vector<int> state(m, 0);
  long total = 1;
  for (int i = 0; i < m; ++i) total *= 3;
  for (long code = 0; code < total; ++code) {
    long c = code;
    bool skip = false;
    for (int i = 0; i < m; ++i) {
      state[i] = static_cast<int>(c % 3);
      c /= 3;
      const bool eq = l(i) == u(i);
      if (eq && state[i] == 2) skip = true;  // eq rows: active (1) or implied by others (0)
      if (state[i] == 1 && l(i) <= -kAdmmInfinity) skip = true;
      if (state[i] == 2 && u(i) >= kAdmmInfinity) skip = true;
    }
    if (skip) continue;
    std::vector<int> rows;
    for (int i = 0; i < m; ++i)
      if (state[i]) rows.push_back(i);
    const int na = static_cast<int>(rows.size());
    Dense k = Dense::Zero(n + na, n + na);
    Eigen::VectorXd rhs(n + na);
    k.topLeftCorner(n, n) = p;
    rhs.head(n) = -q;
    for (int r = 0; r < na; ++r) {
      k.block(n + r, 0, 1, n) = a.row(rows[r]);
      k.block(0, n + r, n, 1) = a.row(rows[r]).transpose();
      rhs(n + r) = state[rows[r]] == 1 ? l(rows[r]) : u(rows[r]);
    }
    Eigen::FullPivLU<Dense> lu(k);
    if (lu.rank() < n + na) continue;  // dependent active rows: covered by a smaller set
    const Eigen::VectorXd s = lu.solve(rhs);
    const Eigen::VectorXd x = s.head(n);
    const Eigen::VectorXd ax = a * x;
    bool ok = true;
    for (int i = 0; i < m && ok; ++i) ok = ax(i) >= l(i) - 1e-9 && ax(i) <= u(i) + 1e-9;
    for (int r = 0; r < na && ok; ++r) {
      // KKT sign: P x + q + Aᵀ y = 0 with y ≥ 0 at upper, y ≤ 0 at lower; here y = s(n + r)
      const double y = s(n + r);
      if (l(rows[r]) == u(rows[r])) continue;
      ok = state[rows[r]] == 2 ? y >= -1e-9 : y <= 1e-9;
    }
    if (!ok) continue;
    const double obj = 0.5 * x.dot(p * x) + q.dot(x);
    if (obj < best.objective) {
      best.feasible = true;
      best.objective = obj;
      best.x = x;
    }
  }
  return best;
}

SparseQp to_sparse(const Dense& p, const Eigen::VectorXd& q, const Dense& a,
                   const Eigen::VectorXd& l, const Eigen::VectorXd& u) {
  SparseQp qp;
  qp.p = p.sparseView();
  qp.a = a.sparseView();
  qp.q = q;
  qp.l = l;
  qp.u = u;
  return qp;
}

AdmmSettings accurate() {
  AdmmSettings s;
  s.eps_abs = 1e-9;
  s.eps_rel = 1e-9;
  s.max_iter = 100000;
  s.polish = true;
  return s;
}

struct Generic {
  Dense p, a;
  Eigen::VectorXd q, l, u;
};

// Feasible by construction: bounds bracket A x* for a random x*, some rows one-sided, some
// equalities, some duplicated / redundant.
Generic random_feasible(std::mt19937_64& rng, int n, int m, bool degenerate) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> un(0.0, 1.0);
  Generic g;
  Dense b(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) b(i, j) = nd(rng);
  g.p = b * b.transpose() + 0.1 * Dense::Identity(n, n);
  g.q.resize(n);
  for (int i = 0; i < n; ++i) g.q(i) = 3.0 * nd(rng);
  g.a.resize(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) g.a(i, j) = nd(rng);
  Eigen::VectorXd xs(n);
  for (int i = 0; i < n; ++i) xs(i) = nd(rng);
  if (degenerate && m >= 4) {
    g.a.row(1) = g.a.row(0);                   // duplicate
    g.a.row(3) = g.a.row(0) + g.a.row(2);      // redundant combination
  }
  const Eigen::VectorXd axs = g.a * xs;
  g.l.resize(m);
  g.u.resize(m);
  for (int i = 0; i < m; ++i) {
    const double r = un(rng);
    g.l(i) = axs(i) - 0.5 * un(rng);
    g.u(i) = axs(i) + 0.5 * un(rng);
    if (r < 0.15) g.l(i) = -kAdmmInfinity;
    else if (r < 0.3) g.u(i) = kAdmmInfinity;
    else if (r < 0.4) g.l(i) = g.u(i) = axs(i);  // equality row
  }
  if (degenerate && m >= 4) {
    g.l(1) = g.l(0);
    g.u(1) = g.u(0);
  }
  return g;
}

class AdmmRandomTest : public ::testing::TestWithParam<bool> {};

TEST_P(AdmmRandomTest, MatchesBruteForce) {
  const bool degenerate = GetParam();
  std::mt19937_64 rng(degenerate ? 17 : 7);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 4;
    const int m = 4 + trial % 4;
    const Generic g = random_feasible(rng, n, m, degenerate);
    const Reference ref = brute_force(g.p, g.q, g.a, g.l, g.u);
    ASSERT_TRUE(ref.feasible) << trial;
    AdmmQpSolver dut;
    ASSERT_EQ(dut.setup(to_sparse(g.p, g.q, g.a, g.l, g.u), accurate()), AdmmStatus::solved);
    AdmmResult r;
    ASSERT_EQ(dut.solve(r), AdmmStatus::solved) << trial;
    EXPECT_NEAR(r.objective, ref.objective, 1e-6 * (1.0 + std::abs(ref.objective))) << trial;
    EXPECT_LT((r.x - ref.x).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + ref.x.norm())) << trial;
    // KKT of the returned pair
    const Eigen::VectorXd stat = g.p * r.x + g.q + g.a.transpose() * r.y;
    EXPECT_LT(stat.cwiseAbs().maxCoeff(), 1e-6) << trial;
    const Eigen::VectorXd ax = g.a * r.x;
    for (int i = 0; i < m; ++i) {
      EXPECT_GE(ax(i), g.l(i) - 1e-6);
      EXPECT_LE(ax(i), g.u(i) + 1e-6);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Plain, AdmmRandomTest, ::testing::Values(false));
INSTANTIATE_TEST_SUITE_P(Degenerate, AdmmRandomTest, ::testing::Values(true));

TEST(AdmmQpTest, DefaultTolerancesWithoutPolish) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    const Generic g = random_feasible(rng, 4, 6, false);
    const Reference ref = brute_force(g.p, g.q, g.a, g.l, g.u);
    AdmmQpSolver dut;
    ASSERT_EQ(dut.setup(to_sparse(g.p, g.q, g.a, g.l, g.u)), AdmmStatus::solved);
    AdmmResult r;
    ASSERT_EQ(dut.solve(r), AdmmStatus::solved);
    EXPECT_NEAR(r.objective, ref.objective, 1e-2 * (1.0 + std::abs(ref.objective)));
    EXPECT_FALSE(r.polished);
  }
}

TEST(AdmmQpTest, PrimalInfeasibleCertificate) {
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    Generic g = random_feasible(rng, 3, 5, false);
    // rows 0 and 1 demand a·x ≥ 1 and a·x ≤ −1
    g.a.row(1) = g.a.row(0);
    g.l(0) = 1.0;
    g.u(0) = kAdmmInfinity;
    g.l(1) = -kAdmmInfinity;
    g.u(1) = -1.0;
    ASSERT_FALSE(brute_force(g.p, g.q, g.a, g.l, g.u).feasible);
    AdmmQpSolver dut;
    ASSERT_EQ(dut.setup(to_sparse(g.p, g.q, g.a, g.l, g.u)), AdmmStatus::solved);
    AdmmResult r;
    ASSERT_EQ(dut.solve(r), AdmmStatus::primal_infeasible) << trial;
    // certificate: Aᵀy ≈ 0 and uᵀy₊ + lᵀy₋ < 0
    const Eigen::VectorXd aty = g.a.transpose() * r.y;
    double support = 0.0;
    for (int i = 0; i < 5; ++i)
      support += r.y(i) > 0 ? g.u(i) * r.y(i) : (r.y(i) < 0 ? g.l(i) * r.y(i) : 0.0);
    EXPECT_LT(aty.cwiseAbs().maxCoeff(), 1e-4 * r.y.cwiseAbs().maxCoeff());
    EXPECT_LT(support, 0.0);
  }
}

TEST(AdmmQpTest, DualInfeasibleCertificate) {
  // min −x0 − x1 + ½ x2²  s.t.  x0 − x1 ∈ [−1, 1], x2 ∈ [−1, 1], x0 ≥ 0: unbounded along (1, 1, 0)
  Dense p = Dense::Zero(3, 3);
  p(2, 2) = 1.0;
  Eigen::VectorXd q(3);
  q << -1.0, -1.0, 0.0;
  Dense a(3, 3);
  a << 1, -1, 0, 0, 0, 1, 1, 0, 0;
  Eigen::VectorXd l(3), u(3);
  l << -1, -1, 0;
  u << 1, 1, kAdmmInfinity;
  AdmmQpSolver dut;
  ASSERT_EQ(dut.setup(to_sparse(p, q, a, l, u)), AdmmStatus::solved);
  AdmmResult r;
  ASSERT_EQ(dut.solve(r), AdmmStatus::dual_infeasible);
  EXPECT_LT(q.dot(r.x), 0.0);
  EXPECT_LT((p * r.x).norm(), 1e-4 * r.x.norm());
  // an LP that is unbounded: min −x s.t. x ≥ 0
  Dense p1 = Dense::Zero(1, 1), a1 = Dense::Ones(1, 1);
  Eigen::VectorXd q1 = -Eigen::VectorXd::Ones(1), l1 = Eigen::VectorXd::Zero(1);
  Eigen::VectorXd u1 = Eigen::VectorXd::Constant(1, kAdmmInfinity);
  ASSERT_EQ(dut.setup(to_sparse(p1, q1, a1, l1, u1)), AdmmStatus::solved);
  EXPECT_EQ(dut.solve(r), AdmmStatus::dual_infeasible);
}

TEST(AdmmQpTest, EqualityOnlyMatchesDenseKkt) {
  std::mt19937_64 rng(10);
  std::normal_distribution<double> nd(0.0, 1.0);
  const int n = 6, m = 3;
  Dense b(n, n), a(m, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) b(i, j) = nd(rng);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = nd(rng);
  const Dense p = b * b.transpose() + Dense::Identity(n, n);
  Eigen::VectorXd q(n), bb(m);
  for (int i = 0; i < n; ++i) q(i) = nd(rng);
  for (int i = 0; i < m; ++i) bb(i) = nd(rng);
  Dense k = Dense::Zero(n + m, n + m);
  k << p, a.transpose(), a, Dense::Zero(m, m);
  Eigen::VectorXd rhs(n + m);
  rhs << -q, bb;
  const Eigen::VectorXd s = k.fullPivLu().solve(rhs);
  AdmmQpSolver dut;
  ASSERT_EQ(dut.setup(to_sparse(p, q, a, bb, bb), accurate()), AdmmStatus::solved);
  AdmmResult r;
  ASSERT_EQ(dut.solve(r), AdmmStatus::solved);
  EXPECT_LT((r.x - s.head(n)).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((r.y - s.tail(m)).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(AdmmQpTest, WarmStartAndBoundUpdates) {
  std::mt19937_64 rng(12);
  const Generic g = random_feasible(rng, 5, 7, false);
  AdmmQpSolver dut;
  ASSERT_EQ(dut.setup(to_sparse(g.p, g.q, g.a, g.l, g.u), accurate()), AdmmStatus::solved);
  AdmmResult r1;
  ASSERT_EQ(dut.solve(r1), AdmmStatus::solved);
  // re-solving from the solution converges at the first check
  dut.warm_start(r1.x, r1.y);
  AdmmResult r2;
  ASSERT_EQ(dut.solve(r2), AdmmStatus::solved);
  EXPECT_LE(r2.iterations, r1.iterations);
  // tighten the bounds, compare with brute force
  Eigen::VectorXd l = g.l, u = g.u;
  for (int i = 0; i < 7; ++i)
    if (u(i) < kAdmmInfinity && l(i) > -kAdmmInfinity && u(i) > l(i)) u(i) = 0.5 * (l(i) + u(i));
  ASSERT_EQ(dut.update_bounds(l, u), AdmmStatus::solved);
  AdmmResult r3;
  ASSERT_EQ(dut.solve(r3), AdmmStatus::solved);
  const Reference ref = brute_force(g.p, g.q, g.a, l, u);
  ASSERT_TRUE(ref.feasible);
  EXPECT_NEAR(r3.objective, ref.objective, 1e-6 * (1 + std::abs(ref.objective)));
  Eigen::VectorXd q2 = g.q * -1.0;
  ASSERT_EQ(dut.update_q(q2), AdmmStatus::solved);
  AdmmResult r4;
  ASSERT_EQ(dut.solve(r4), AdmmStatus::solved);
  const Reference ref4 = brute_force(g.p, q2, g.a, l, u);
  EXPECT_NEAR(r4.objective, ref4.objective, 1e-6 * (1 + std::abs(ref4.objective)));
}

TEST(AdmmQpTest, RejectsInvalidInput) {
  std::mt19937_64 rng(13);
  const Generic g = random_feasible(rng, 3, 4, false);
  AdmmQpSolver dut;
  SparseQp qp = to_sparse(g.p, g.q, g.a, g.l, g.u);
  SparseQp bad = qp;
  bad.q(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(dut.setup(bad), AdmmStatus::invalid_input);
  AdmmResult r;
  EXPECT_EQ(dut.solve(r), AdmmStatus::invalid_input);
  bad = qp;
  bad.l(0) = bad.u(0) + 1.0;
  EXPECT_EQ(dut.setup(bad), AdmmStatus::invalid_input);
  bad = qp;
  bad.u.resize(2);
  EXPECT_EQ(dut.setup(bad), AdmmStatus::invalid_input);
  bad = qp;
  bad.a.coeffRef(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(dut.setup(bad), AdmmStatus::invalid_input);
  AdmmSettings s;
  s.alpha = 2.5;
  EXPECT_EQ(dut.setup(qp, s), AdmmStatus::invalid_input);
  EXPECT_EQ(dut.setup(qp), AdmmStatus::solved);
  EXPECT_EQ(dut.update_q(Eigen::VectorXd::Zero(2)), AdmmStatus::invalid_input);
  EXPECT_STREQ(to_string(AdmmStatus::primal_infeasible), "primal_infeasible");
}

}  // namespace
}  // namespace recede::mpc
