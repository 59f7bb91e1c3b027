// The MPC's re-solve schedule and the first-order hold of a plan's jerk knots.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <climits>
#include <recede/mpc/receding_horizon.hpp>

namespace recede::mpc {
namespace {

TEST(SolveSchedule, ReSolvesEveryStrideUntilTheLastPlanCoversTheFinalHorizons) {
  // 1 kHz, N = 20 (a 0.02 s window): the last plan spans >= 0.05 s, i.e. 2 windows = 40 steps.
  SolveSchedule s(1000, 20, 1e-3, 0.05, 0.01);
  EXPECT_EQ(s.k_last(), 960);
  EXPECT_EQ(s.stride(), 10);
  EXPECT_TRUE(s.due(0));
  s.solved_at(0);
  EXPECT_FALSE(s.due(5));
  EXPECT_TRUE(s.due(10));
  s.solved_at(953);
  EXPECT_TRUE(s.due(960));
  s.solved_at(960);
  EXPECT_FALSE(s.due(961));
  s.request(970);  // past k_last: the last plan plays out
  EXPECT_FALSE(s.due(970));
  EXPECT_TRUE(s.is_regular_solve_step(950));
  EXPECT_FALSE(s.is_regular_solve_step(955));
  EXPECT_TRUE(s.is_regular_solve_step(960));
}

TEST(SolveSchedule, AShortTaskSolvesOnceAtLeastOneHorizonFromTheEnd) {
  const SolveSchedule s(30, 20, 1e-3, 0.05, 0.01);
  EXPECT_EQ(s.k_last(), 10);
}

TEST(JerkPlan, LinearBetweenKnotsAndTheLastKnotAfterTheEnd) {
  JerkPlan p;
  p.u = Eigen::MatrixXd(1, 3);
  p.u << 0.0, 1.0, 2.0;
  p.k0 = 100;
  p.span = 10;  // knots at steps 100, 105, 110
  Eigen::VectorXd out(1);
  p.jerk_at(102, out);
  EXPECT_DOUBLE_EQ(out[0], 0.4);
  p.jerk_at(105, out);
  EXPECT_DOUBLE_EQ(out[0], 1.0);
  p.jerk_at(110, out);
  EXPECT_DOUBLE_EQ(out[0], 2.0);
  p.jerk_at(130, out);
  EXPECT_DOUBLE_EQ(out[0], 2.0);
}

}  // namespace
}  // namespace recede::mpc
