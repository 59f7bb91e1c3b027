#include "scurve.hpp"

#include <random>

#include <gtest/gtest.h>

#include <recede/triple_integrator.hpp>

namespace recede::control {
namespace {

JointLimits panda_limits() {
  JointVector lo(7), up(7), v(7), a(7), j(7);
  lo << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  up << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  v << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61;
  a << 15, 7.5, 10, 12.5, 15, 20, 20;
  j << 7500, 3750, 5000, 6250, 7500, 10000, 10000;
  return JointLimits(lo, up, v, a, j);
}

TEST(SCurve, UnitProfileTimesReachExactDistance) {
  for (auto [v, a, j] :
       {std::tuple{1.0, 1.0, 1.0}, {10.0, 1.0, 100.0}, {0.1, 5.0, 50.0}, {5.0, 5.0, 1.0}}) {
    const SCurveTimes t = scurve_times(v, a, j);
    const double J = 1.0 / (t.tj * (t.tj + t.ta) * (2 * t.tj + t.ta + t.tv));
    EXPECT_LE(J, j * (1 + 1e-9));
    EXPECT_LE(J * t.tj, a * (1 + 1e-9));
    EXPECT_LE(J * t.tj * (t.tj + t.ta), v * (1 + 1e-9));
    EXPECT_GE(t.ta, 0);
    EXPECT_GE(t.tv, 0);
  }
}

// Random multi-segment paths: executed exactly at the control rate, the state ends at the goal at
// rest and never exceeds any limit.
TEST(SCurve, FollowsPathsWithinLimitsAndArrivesExactly) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    ControlTask task;
    task.limits = &L;
    task.control_period_s = 1e-3;
    for (int w = 0; w < 4; ++w) {
      JointVector q(7);
      for (int i = 0; i < 7; ++i)
        q[i] = std::uniform_real_distribution<double>(L.lower()[i], L.upper()[i])(rng);
      task.path.push_back(q);
    }
    task.start = JointState::at_rest(task.path.front());
    SCurveController c(1.0);
    c.start(task);
    JointState x = task.start;
    Command cmd;
    ControlStatus s = ControlStatus::kRunning;
    double worst = 0;
    int k = 0;
    for (; k < 100000 && s == ControlStatus::kRunning; ++k) {
      s = c.step(k * 1e-3, x, cmd);
      if (s != ControlStatus::kRunning) break;
      integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, 1e-3);
      worst = std::max(worst, L.worst_violation(x));
      for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(cmd.jerk_begin[i]), L.jerk()[i] * (1 + 1e-9));
    }
    EXPECT_EQ(s, ControlStatus::kFinished);
    EXPECT_LT((x.q - task.path.back()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(x.qd.cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE(worst, 1e-9);
    EXPECT_NEAR(*c.planned_duration_s(), k * 1e-3, 1e-9);
  }
}

TEST(SCurve, RefusesBadTasks) {
  const JointLimits L = panda_limits();
  ControlTask task;
  task.limits = &L;
  JointVector q = JointVector::Zero(7);
  q[3] = -1.0;
  task.start = JointState::at_rest(q);
  JointVector outside = q;
  outside[0] = 5.0;
  task.path = {q, outside};
  SCurveController c(1.0);
  EXPECT_THROW(c.start(task), TaskError);
  task.path = {q, q};
  task.control_period_s = 0.0;
  EXPECT_THROW(c.start(task), TaskError);
}

}  // namespace
}  // namespace recede::control
