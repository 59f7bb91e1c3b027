// Counts global operator new calls during JerkQpSolver::solve() after setup (expects zero).
// The replacement operators below apply to the whole test binary; they only count.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "count_new.hpp"  // this binary's global operator new counts
#include "recede/mpc/jerk_qp.hpp"
#include "test_support.hpp"

using recede::test_support::g_counting;
using recede::test_support::g_new_calls;

namespace recede::mpc {
namespace {

TEST(JerkQpAllocationTest, SolveDoesNotAllocateAfterSetup) {
  for (const bool coupled : {false, true}) {
    for (const int horizon : {10, 20, 40}) {
      JerkQpSolver dut;
      dut.setup(testing::kPandaDof, 40, coupled);
      JerkQpSolution sol;
      sol.resize(testing::kPandaDof, horizon);
      std::mt19937_64 rng(11 + horizon);
      std::vector<JerkQpProblem> problems;
      for (int i = 0; i < 6; ++i) {
        JerkQpProblem p = testing::random_panda_problem_unrestricted(rng, 3.5, horizon);
        p.u0_fixed = i % 2 == 1;
        if (coupled && i >= 4) {
          p.q_weight = Eigen::MatrixXd::Identity(3 * testing::kPandaDof, 3 * testing::kPandaDof);
          p.q_weight(0, 1) = p.q_weight(1, 0) = 0.2;
        }
        problems.push_back(p);
      }
      // an invalid and an infeasible problem take the early-exit paths
      problems.push_back(problems[0]);
      problems.back().h_s = -1.0;
      problems.push_back(problems[0]);
      problems.back().h_s = 0.001;
      g_new_calls = 0;
      g_counting = true;
      int solved = 0;
      for (int rep = 0; rep < 2; ++rep)
        for (const auto& p : problems) solved += dut.solve(p, sol) == JerkQpStatus::solved;
      g_counting = false;
      EXPECT_EQ(g_new_calls.load(), 0) << "horizon " << horizon << " coupled " << coupled;
      EXPECT_GT(solved, 0);
    }
  }
}

TEST(JerkQpAllocationTest, CounterWorks) {
  g_new_calls = 0;
  g_counting = true;
  auto* v = new std::vector<int>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_new_calls.load(), 1);
}

}  // namespace
}  // namespace recede::mpc
