// Time-varying cost reference (JerkQpProblem::x_ref): both solvers agree on the identical QP, an
// x_ref equal to x_goal at every knot reproduces the plain problem, and bad shapes are refused.

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "recede/mpc/admm_qp.hpp"
#include "recede/mpc/jerk_qp.hpp"
#include "recede/mpc/qp_io.hpp"
#include "test_support.hpp"

namespace recede::mpc {
namespace {

// A reference moving linearly from x0 to x_goal in q (rest in q̇, q̈ entries).
Eigen::MatrixXd ramp_reference(const JerkQpProblem& p) {
  Eigen::MatrixXd r(3 * p.n_joints, p.horizon);
  for (int k = 1; k <= p.horizon; ++k) {
    const double s = static_cast<double>(k) / p.horizon;
    r.col(k - 1) = (1.0 - s) * p.x0 + s * p.x_goal;
  }
  return r;
}

TEST(JerkQpReferenceTest, ConstantReferenceEqualsPlainProblem) {
  std::mt19937_64 rng(77);
  for (const int horizon : {10, 20}) {
    JerkQpSolver a, b;
    a.setup(testing::kPandaDof, horizon);
    b.setup(testing::kPandaDof, horizon);
    JerkQpSolution sa, sb;
    sa.resize(testing::kPandaDof, horizon);
    sb.resize(testing::kPandaDof, horizon);
    JerkQpProblem p = testing::random_panda_problem(rng, 2.0, horizon);
    ASSERT_EQ(a.solve(p, sa), JerkQpStatus::solved);
    p.x_ref = p.x_goal.replicate(1, horizon);
    ASSERT_EQ(b.solve(p, sb), JerkQpStatus::solved);
    EXPECT_LT((sa.u - sb.u).cwiseAbs().maxCoeff(), 1e-9 * p.jerk_max.maxCoeff());
    EXPECT_NEAR(sa.cost, sb.cost, 1e-9 * (1.0 + sa.cost));
  }
}

TEST(JerkQpReferenceTest, StructuredAndAdmmAgreeWithRampReference) {
  std::mt19937_64 rng(78);
  for (const int horizon : {10, 20, 40}) {
    JerkQpSolver gi;
    gi.setup(testing::kPandaDof, horizon);
    JerkQpSolution sol;
    sol.resize(testing::kPandaDof, horizon);
    for (int trial = 0; trial < 4; ++trial) {
      JerkQpProblem p = testing::random_panda_problem(rng, 2.5, horizon);
      p.q_weight.topRows(1) *= 100.0;  // heavier position tracking
      p.x_ref = ramp_reference(p);
      ASSERT_EQ(gi.solve(p, sol), JerkQpStatus::solved) << sol.detail;
      EXPECT_LT(sol.terminal_residual, 1e-8);
      EXPECT_LT(sol.kkt_residual, 1e-7);
      JerkQpStandardForm form;
      ASSERT_TRUE(build_jerk_qp_standard_form(p, form));
      AdmmSettings s;
      s.eps_abs = s.eps_rel = 1e-9;
      s.max_iter = 200000;
      s.polish = true;
      AdmmQpSolver admm;
      ASSERT_EQ(admm.setup(form.qp, s), AdmmStatus::solved);
      AdmmResult r;
      ASSERT_EQ(admm.solve(r), AdmmStatus::solved);
      EXPECT_NEAR(r.objective + form.cost_offset, sol.cost, 1e-6 * (1.0 + std::abs(sol.cost)));
      Eigen::MatrixXd u, x;
      jerk_solution_from_standard_form(form, r.x, p.x0, u, x);
      EXPECT_LT((u - sol.u).cwiseAbs().maxCoeff(), 1e-4 * p.jerk_max.maxCoeff());
    }
  }
}

TEST(JerkQpReferenceTest, RefusesBadReference) {
  std::mt19937_64 rng(79);
  JerkQpSolver gi;
  gi.setup(testing::kPandaDof, 10);
  JerkQpSolution sol;
  sol.resize(testing::kPandaDof, 10);
  JerkQpProblem p = testing::random_panda_problem(rng, 2.0, 10);
  p.x_ref = Eigen::MatrixXd::Zero(3 * testing::kPandaDof, 9);
  EXPECT_EQ(gi.solve(p, sol), JerkQpStatus::invalid_input);
  p.x_ref = p.x_goal.replicate(1, 10);
  p.x_ref(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(gi.solve(p, sol), JerkQpStatus::invalid_input);
  JerkQpStandardForm form;
  p.x_ref = Eigen::MatrixXd::Zero(3, 10);
  EXPECT_FALSE(build_jerk_qp_standard_form(p, form));
}

}  // namespace
}  // namespace recede::mpc
