// Both solvers on the identical jerk-MPC QP: random first solves and whole shrinking-horizon runs.

#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "recede/mpc/admm_qp.hpp"
#include "recede/mpc/foh.hpp"
#include "recede/mpc/jerk_qp.hpp"
#include "recede/mpc/qp_io.hpp"
#include "test_support.hpp"

namespace recede::mpc {
namespace {

AdmmSettings tight_settings() {
  AdmmSettings s;
  s.eps_abs = 1e-9;
  s.eps_rel = 1e-9;
  s.max_iter = 200000;
  s.polish = true;
  return s;
}

struct Compared {
  JerkQpStatus gi;
  AdmmStatus admm;
  double cost_gi = 0, cost_admm = 0, du = 0, ujmax = 0;
};

Compared compare(JerkQpSolver& gi, const JerkQpProblem& p, JerkQpSolution& sol) {
  Compared c;
  c.gi = gi.solve(p, sol);
  JerkQpStandardForm form;
  EXPECT_TRUE(build_jerk_qp_standard_form(p, form));
  AdmmQpSolver admm;
  EXPECT_EQ(admm.setup(form.qp, tight_settings()), AdmmStatus::solved);
  AdmmResult r;
  c.admm = admm.solve(r);
  if (c.gi == JerkQpStatus::solved && c.admm == AdmmStatus::solved) {
    c.cost_gi = sol.cost;
    c.cost_admm = r.objective + form.cost_offset;
    Eigen::MatrixXd u, x;
    jerk_solution_from_standard_form(form, r.x, p.x0, u, x);
    c.du = (u - sol.u).cwiseAbs().maxCoeff();
    c.ujmax = p.jerk_max.maxCoeff();
  }
  return c;
}

void expect_accurate(const JerkQpSolution& sol, const JerkQpProblem& p) {
  EXPECT_LT(sol.terminal_residual, 1e-8);
  EXPECT_LT(sol.primal_residual, 1e-7 * p.jerk_max.maxCoeff());
  EXPECT_LT(sol.kkt_residual, 1e-7);
}

class AgreementTest : public ::testing::TestWithParam<int> {};

TEST_P(AgreementTest, RandomFirstSolves) {
  const int horizon = GetParam();
  std::mt19937_64 rng(1000 + horizon);
  std::uniform_real_distribution<double> tf(1.0, 4.0);
  JerkQpSolver gi;
  gi.setup(testing::kPandaDof, horizon);
  JerkQpSolution sol;
  sol.resize(testing::kPandaDof, horizon);
  int solved = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const JerkQpProblem p = testing::random_panda_problem(rng, tf(rng), horizon);
    const Compared c = compare(gi, p, sol);
    ASSERT_EQ(c.gi, JerkQpStatus::solved) << sol.detail;
    ASSERT_EQ(c.admm, AdmmStatus::solved);
    ++solved;
    expect_accurate(sol, p);
    EXPECT_NEAR(c.cost_gi, c.cost_admm, 1e-6 * (1.0 + std::abs(c.cost_gi)));
    EXPECT_LT(c.du, 1e-4 * c.ujmax);
  }
  EXPECT_EQ(solved, 12);
}

// Receding horizon with T_F fixed: h = (T_F − t)/N shrinks; the plant is advanced by half an
// interval each step with the exact FOH integral and u0 is fixed to the applied jerk.
TEST_P(AgreementTest, ShrinkingHorizonSequences) {
  const int horizon = GetParam();
  std::mt19937_64 rng(2000 + horizon);
  std::uniform_real_distribution<double> tf(1.0, 4.0);
  JerkQpSolver gi;
  gi.setup(testing::kPandaDof, horizon);
  JerkQpSolution sol;
  sol.resize(testing::kPandaDof, horizon);
  const int n = testing::kPandaDof;
  for (int run = 0; run < 3; ++run) {
    const double t_f = tf(rng);
    JerkQpProblem p = testing::random_panda_problem(rng, t_f, horizon);
    double t = 0.0;
    int steps = 0;
    bool first = true;
    while ((t_f - t) / horizon > 0.02) {  // down to h = 0.02 s (remaining time 0.2 .. 0.8 s)
      p.h_s = (t_f - t) / horizon;
      p.u0_fixed = !first;
      const Compared c = compare(gi, p, sol);
      ASSERT_EQ(c.gi, JerkQpStatus::solved) << "step " << steps << " h " << p.h_s << " " << sol.detail;
      ASSERT_EQ(c.admm, AdmmStatus::solved) << "step " << steps;
      expect_accurate(sol, p);
      EXPECT_NEAR(c.cost_gi, c.cost_admm, 1e-6 * (1.0 + std::abs(c.cost_gi))) << "step " << steps;
      EXPECT_LT(c.du, 1e-4 * c.ujmax) << "step " << steps;
      // advance the plant by dt = h/2
      const double dt = 0.5 * p.h_s;
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector3d xj(p.x0(j), p.x0(n + j), p.x0(2 * n + j));
        const Eigen::Vector3d y = foh_advance(xj, sol.u(j, 0), sol.u(j, 1), p.h_s, dt);
        for (int c2 = 0; c2 < 3; ++c2) p.x0(c2 * n + j) = y(c2);
        p.u0(j) = sol.u(j, 0) + (sol.u(j, 1) - sol.u(j, 0)) * dt / p.h_s;
      }
      t += dt;
      first = false;
      ++steps;
    }
    EXPECT_GT(steps, 5);
  }
}

INSTANTIATE_TEST_SUITE_P(Horizons, AgreementTest, ::testing::Values(10, 20, 40));

TEST(AgreementInfeasible, FarTooShortHorizonIsInfeasibleForBoth) {
  std::mt19937_64 rng(77);
  JerkQpSolver gi;
  gi.setup(testing::kPandaDof, 20);
  JerkQpSolution sol;
  sol.resize(testing::kPandaDof, 20);
  for (int trial = 0; trial < 5; ++trial) {
    JerkQpProblem p = testing::random_panda_problem_unrestricted(rng, 0.1, 20);
    p.x_goal(0) = p.q_min(0) + 0.1;
    p.x0(0) = p.q_max(0) - 0.1;  // ≥ 5.6 rad in 0.1 s
    EXPECT_EQ(gi.solve(p, sol), JerkQpStatus::infeasible);
    EXPECT_STRNE(sol.detail, "");
    JerkQpStandardForm form;
    ASSERT_TRUE(build_jerk_qp_standard_form(p, form));
    AdmmSettings s;
    s.max_iter = 50000;
    AdmmQpSolver admm;
    ASSERT_EQ(admm.setup(form.qp, s), AdmmStatus::solved);
    AdmmResult r;
    EXPECT_EQ(admm.solve(r), AdmmStatus::primal_infeasible);
  }
}

}  // namespace
}  // namespace recede::mpc
