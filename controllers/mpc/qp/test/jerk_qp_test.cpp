#include "recede/mpc/jerk_qp.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "recede/mpc/admm_qp.hpp"
#include "recede/mpc/foh.hpp"
#include "recede/mpc/qp_io.hpp"
#include "test_support.hpp"

namespace recede::mpc {
namespace {

using testing::kPandaDof;

class JerkQpTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dut_.setup(kPandaDof, 20, true);
    sol_.resize(kPandaDof, 20);
  }
  JerkQpProblem base() {
    std::mt19937_64 rng(5);
    return testing::random_panda_problem(rng, 2.0, 20);
  }
  JerkQpSolver dut_;
  JerkQpSolution sol_;
};

AdmmResult admm_solve(const JerkQpProblem& p, JerkQpStandardForm& form, AdmmStatus& st) {
  EXPECT_TRUE(build_jerk_qp_standard_form(p, form));
  AdmmSettings s;
  s.eps_abs = 1e-9;
  s.eps_rel = 1e-9;
  s.max_iter = 200000;
  s.polish = true;
  AdmmQpSolver admm;
  EXPECT_EQ(admm.setup(form.qp, s), AdmmStatus::solved);
  AdmmResult r;
  st = admm.solve(r);
  return r;
}

TEST_F(JerkQpTest, RejectsInvalidInput) {
  const JerkQpProblem good = base();
  ASSERT_EQ(dut_.solve(good, sol_), JerkQpStatus::solved);
  auto expect_invalid = [&](JerkQpProblem p, const char* what) {
    EXPECT_EQ(dut_.solve(p, sol_), JerkQpStatus::invalid_input) << what;
    EXPECT_EQ(sol_.status, JerkQpStatus::invalid_input) << what;
    EXPECT_STRNE(sol_.detail, "") << what;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  JerkQpProblem p = good;
  p.x0(3) = nan;
  expect_invalid(p, "NaN x0");
  p = good;
  p.x_goal(10) = std::numeric_limits<double>::infinity();
  expect_invalid(p, "inf goal");
  p = good;
  p.q_weight(1, 4) = nan;
  expect_invalid(p, "NaN Q");
  p = good;
  p.h_s = 0.0;
  expect_invalid(p, "h = 0");
  p = good;
  p.h_s = -0.1;
  expect_invalid(p, "h < 0");
  p = good;
  p.h_s = nan;
  expect_invalid(p, "h NaN");
  p = good;
  p.q_weight(0, 0) = -1.0;
  expect_invalid(p, "Q not PSD");
  p = good;
  p.q_weight(0, 1) = 0.5;
  expect_invalid(p, "Q not symmetric");
  p = good;
  p.r_weight(2) = 0.0;
  expect_invalid(p, "R = 0");
  p = good;
  p.r_weight(2) = -1e-3;
  expect_invalid(p, "R < 0");
  p = good;
  p.horizon = 30;
  expect_invalid(p, "horizon > max");
  p = good;
  p.horizon = 2;
  expect_invalid(p, "horizon < 3");
  p = good;
  p.x0.resize(5);
  expect_invalid(p, "size");
  p = good;
  p.u0_fixed = true;
  p.u0(1) = nan;
  expect_invalid(p, "NaN u0");
  p = good;
  p.qd_max(0) = 0.0;
  expect_invalid(p, "zero limit");
  JerkQpSolver not_set_up;
  EXPECT_EQ(not_set_up.solve(good, sol_), JerkQpStatus::invalid_input);
  // still fine afterwards
  EXPECT_EQ(dut_.solve(good, sol_), JerkQpStatus::solved);
}

TEST_F(JerkQpTest, DetectsInfeasibility) {
  JerkQpProblem p = base();
  p.x_goal(0) = p.q_max(0) + 0.01;
  EXPECT_EQ(dut_.solve(p, sol_), JerkQpStatus::infeasible);
  EXPECT_EQ(sol_.failed_joint, 0);
  p = base();
  p.x_goal(kPandaDof + 2) = 1.1 * p.qd_max(2);
  EXPECT_EQ(dut_.solve(p, sol_), JerkQpStatus::infeasible);
  p = base();
  p.u0_fixed = true;
  p.u0(4) = 1.5 * p.jerk_max(4);
  EXPECT_EQ(dut_.solve(p, sol_), JerkQpStatus::infeasible);
  EXPECT_EQ(sol_.failed_joint, 4);
  // far too short: 3 rad in 0.2 s
  p = base();
  p.x0(3) = -3.0;
  p.x_goal(3) = -0.1;
  p.h_s = 0.2 / p.horizon;
  EXPECT_EQ(dut_.solve(p, sol_), JerkQpStatus::infeasible);
  EXPECT_GE(sol_.failed_joint, 0);
  // starting outside the velocity limit with a fixed-sign jerk budget that cannot recover
  p = base();
  p.x0(kPandaDof + 1) = 3.0 * p.qd_max(1);
  EXPECT_EQ(dut_.solve(p, sol_), JerkQpStatus::infeasible);
  // a feasible problem still solves afterwards (warm-start state was cleared)
  EXPECT_EQ(dut_.solve(base(), sol_), JerkQpStatus::solved);
}

TEST_F(JerkQpTest, SolutionSatisfiesDynamicsAndFixedInput) {
  JerkQpProblem p = base();
  p.u0_fixed = true;
  for (int j = 0; j < kPandaDof; ++j) p.u0(j) = 0.02 * (j - 3) * p.jerk_max(j);  // 0.06 jmax at h = 0.1 s already hits q̇_max
  ASSERT_EQ(dut_.solve(p, sol_), JerkQpStatus::solved) << sol_.detail;
  for (int j = 0; j < kPandaDof; ++j) EXPECT_EQ(sol_.u(j, 0), p.u0(j));
  const FohMatrices m = foh_matrices(p.h_s);
  for (int j = 0; j < kPandaDof; ++j) {
    Eigen::Vector3d x(p.x0(j), p.x0(kPandaDof + j), p.x0(2 * kPandaDof + j));
    for (int k = 0; k < p.horizon; ++k) x = foh_step(m, x, sol_.u(j, k), sol_.u(j, k + 1));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(x(c), p.x_goal(c * kPandaDof + j), 1e-9);
  }
  EXPECT_LT(sol_.kkt_residual, 1e-8);
}

// The decoupled solve of 7 joints equals 7 independent one-joint solves.
TEST_F(JerkQpTest, JointsAreIndependentAndCacheIsConsistent) {
  JerkQpProblem p = base();
  for (int j = 0; j < kPandaDof; ++j) p.q_weight(2, 3 * j + 2) = j < 4 ? 1.0 : 0.3;  // two patterns
  ASSERT_EQ(dut_.solve(p, sol_), JerkQpStatus::solved);
  const Eigen::MatrixXd u_all = sol_.u;
  for (int j = 0; j < kPandaDof; ++j) {
    JerkQpProblem s;
    s.n_joints = 1;
    s.horizon = p.horizon;
    s.h_s = p.h_s;
    s.x0 = Eigen::Vector3d(p.x0(j), p.x0(kPandaDof + j), p.x0(2 * kPandaDof + j));
    s.x_goal = Eigen::Vector3d(p.x_goal(j), p.x_goal(kPandaDof + j), p.x_goal(2 * kPandaDof + j));
    s.q_min = p.q_min.segment(j, 1);
    s.q_max = p.q_max.segment(j, 1);
    s.qd_max = p.qd_max.segment(j, 1);
    s.qdd_max = p.qdd_max.segment(j, 1);
    s.jerk_max = p.jerk_max.segment(j, 1);
    s.q_weight = p.q_weight.block(0, 3 * j, 3, 3);
    s.r_weight = p.r_weight.block(j, 0, 1, 1);
    s.u0 = Eigen::VectorXd::Zero(1);
    JerkQpSolver one;
    one.setup(1, 20);
    JerkQpSolution o;
    ASSERT_EQ(one.solve(s, o), JerkQpStatus::solved);
    for (int k = 0; k <= p.horizon; ++k)
      EXPECT_NEAR(o.u(0, k), u_all(j, k), 1e-9 * p.jerk_max(j)) << "joint " << j;
  }
  // cached factorisations give bit-identical results on a repeat solve
  dut_.reset_warm_start();
  ASSERT_EQ(dut_.solve(p, sol_), JerkQpStatus::solved);
  EXPECT_EQ((sol_.u - u_all).cwiseAbs().maxCoeff(), 0.0);
  dut_.clear_cache();
  dut_.reset_warm_start();
  ASSERT_EQ(dut_.solve(p, sol_), JerkQpStatus::solved);
  EXPECT_EQ((sol_.u - u_all).cwiseAbs().maxCoeff(), 0.0);
}

// Problems with many active limits (long moves that saturate velocity / acceleration).
TEST_F(JerkQpTest, ActiveLimitsAgreeWithAdmmAndWarmStartMatchesCold) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> tf(2.5, 4.0);
  JerkQpSolver cold;
  cold.setup(kPandaDof, 20);
  cold.options().warm_start = false;
  JerkQpSolution cs;
  cs.resize(kPandaDof, 20);
  int with_active = 0, infeasible = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const double t_f = tf(rng);
    JerkQpProblem p = testing::random_panda_problem_unrestricted(rng, t_f, 20);
    const JerkQpStatus st = dut_.solve(p, sol_);
    JerkQpStandardForm form;
    AdmmStatus ast;
    const AdmmResult r = admm_solve(p, form, ast);
    if (st == JerkQpStatus::infeasible) {
      ++infeasible;
      EXPECT_NE(ast, AdmmStatus::solved);
      continue;
    }
    ASSERT_EQ(st, JerkQpStatus::solved);
    ASSERT_EQ(ast, AdmmStatus::solved);
    if (sol_.active_constraints > 0) ++with_active;
    EXPECT_LT(sol_.kkt_residual, 1e-7);
    EXPECT_LT(sol_.primal_residual, 1e-6);
    EXPECT_NEAR(sol_.cost, r.objective + form.cost_offset, 1e-6 * (1 + sol_.cost));
    // shrinking run: warm vs cold identical up to round-off
    double t = 0.0;
    p.u0_fixed = true;
    for (int step = 0; step < 30 && st == JerkQpStatus::solved; ++step) {
      const double dt = 0.5 * p.h_s;
      const int n = kPandaDof;
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector3d xj(p.x0(j), p.x0(n + j), p.x0(2 * n + j));
        const Eigen::Vector3d y = foh_advance(xj, sol_.u(j, 0), sol_.u(j, 1), p.h_s, dt);
        for (int c = 0; c < 3; ++c) p.x0(c * n + j) = y(c);
        p.u0(j) = sol_.u(j, 0) + (sol_.u(j, 1) - sol_.u(j, 0)) * dt / p.h_s;
      }
      t += dt;
      p.h_s = (t_f - t) / p.horizon;
      const JerkQpStatus w = dut_.solve(p, sol_);
      const JerkQpStatus c = cold.solve(p, cs);
      ASSERT_EQ(w, c);
      if (w != JerkQpStatus::solved) break;
      EXPECT_LT((sol_.u - cs.u).cwiseAbs().maxCoeff(), 1e-7 * p.jerk_max.maxCoeff());
      EXPECT_NEAR(sol_.cost, cs.cost, 1e-9 * (1 + cs.cost));
    }
  }
  EXPECT_GE(with_active, 3);
  EXPECT_LE(infeasible, 5);
}

TEST_F(JerkQpTest, CoupledWeightsAgreeWithAdmm) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    JerkQpProblem p = testing::random_panda_problem(rng, 2.5, 20);
    const int n3 = 3 * kPandaDof;
    Eigen::MatrixXd b(n3, n3);
    for (int i = 0; i < n3; ++i)
      for (int j = 0; j < n3; ++j) b(i, j) = nd(rng);
    p.q_weight = Eigen::MatrixXd::Identity(n3, n3) + 0.02 * b * b.transpose();
    Eigen::MatrixXd c(kPandaDof, kPandaDof);
    for (int i = 0; i < kPandaDof; ++i)
      for (int j = 0; j < kPandaDof; ++j) c(i, j) = nd(rng);
    p.r_weight = 1e-6 * (Eigen::MatrixXd::Identity(kPandaDof, kPandaDof) + 0.1 * c * c.transpose());
    ASSERT_EQ(dut_.solve(p, sol_), JerkQpStatus::solved) << sol_.detail;
    EXPECT_EQ(sol_.failed_joint, -1);
    EXPECT_LT(sol_.kkt_residual, 1e-7);
    EXPECT_LT(sol_.terminal_residual, 1e-8);
    JerkQpStandardForm form;
    AdmmStatus ast;
    const AdmmResult r = admm_solve(p, form, ast);
    ASSERT_EQ(ast, AdmmStatus::solved);
    EXPECT_NEAR(sol_.cost, r.objective + form.cost_offset, 1e-6 * (1 + sol_.cost));
  }
  // without the coupled workspace the same problem is rejected
  JerkQpSolver small;
  small.setup(kPandaDof, 20, false);
  JerkQpProblem p = base();
  p.q_weight = Eigen::MatrixXd::Identity(3 * kPandaDof, 3 * kPandaDof);
  p.q_weight(0, 1) = p.q_weight(1, 0) = 0.1;
  EXPECT_EQ(small.solve(p, sol_), JerkQpStatus::invalid_input);
  // a full matrix that is block diagonal uses the fast path and needs no coupled workspace
  p.q_weight(0, 1) = p.q_weight(1, 0) = 0.0;
  EXPECT_EQ(small.solve(p, sol_), JerkQpStatus::solved);
}

TEST(JerkQpStatusTest, Names) {
  EXPECT_STREQ(to_string(JerkQpStatus::solved), "solved");
  EXPECT_STREQ(to_string(JerkQpStatus::infeasible), "infeasible");
  EXPECT_STREQ(to_string(JerkQpStatus::max_iterations), "max_iterations");
  EXPECT_STREQ(to_string(JerkQpStatus::invalid_input), "invalid_input");
}

}  // namespace
}  // namespace recede::mpc

namespace recede::mpc {
namespace {

// A coupled problem may give Q as 3x3 blocks or R as a vector: the coupled path must read them
// as the equivalent full matrices (the same solution as the full shapes give).
TEST(JerkQpCoupledShapes, BlockQAndVectorRMatchTheirFullForms) {
  const int n = testing::kPandaDof;
  std::mt19937_64 rng(5);
  JerkQpProblem full = testing::random_panda_problem_unrestricted(rng, 3.5, 20);
  full.q_weight = Eigen::MatrixXd::Identity(3 * n, 3 * n);
  full.r_weight = Eigen::MatrixXd::Identity(n, n) * 1e-3;
  full.r_weight(0, 1) = full.r_weight(1, 0) = 2e-4;  // coupled through R only
  JerkQpProblem block_q = full;                    // Q as 3 x 3n blocks, same values
  block_q.q_weight = Eigen::MatrixXd::Zero(3, 3 * n);
  for (int j = 0; j < n; ++j) block_q.q_weight.block(0, 3 * j, 3, 3).setIdentity();
  JerkQpProblem coupled_q = full;  // coupled through Q only, R as a vector
  coupled_q.q_weight(0, 1) = coupled_q.q_weight(1, 0) = 0.2;
  coupled_q.r_weight = Eigen::VectorXd::Constant(n, 1e-3);
  JerkQpProblem coupled_q_full_r = coupled_q;
  coupled_q_full_r.r_weight = Eigen::MatrixXd::Identity(n, n) * 1e-3;

  JerkQpSolver dut;
  dut.setup(n, 40, true);
  auto solve = [&](const JerkQpProblem& p) {
    JerkQpSolution sol;
    sol.resize(n, p.horizon);
    EXPECT_EQ(dut.solve(p, sol), JerkQpStatus::solved) << sol.detail;
    return sol;
  };
  const JerkQpSolution a = solve(full), b = solve(block_q);
  EXPECT_LT((a.u - b.u).cwiseAbs().maxCoeff(), 1e-9);
  const JerkQpSolution c = solve(coupled_q), d = solve(coupled_q_full_r);
  EXPECT_LT((c.u - d.u).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(c.cost, d.cost, 1e-9 * (1.0 + std::abs(d.cost)));
}

}  // namespace
}  // namespace recede::mpc
