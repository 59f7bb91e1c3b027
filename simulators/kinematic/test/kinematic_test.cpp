#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "kinematic_simulator.hpp"

namespace recede::sim {
namespace {

JointLimits wide(int n) {
  return JointLimits(JointVector::Constant(n, -100), JointVector::Constant(n, 100),
                     JointVector::Constant(n, 100), JointVector::Constant(n, 1000),
                     JointVector::Constant(n, 1e6));
}

// Jerk j(t) = c0 + c1 t is linear, so a first-order-hold step reproduces it exactly and the
// state must match the closed-form polynomial to rounding error after 2,000 steps.
TEST(Kinematic, MatchesClosedFormTripleIntegrator) {
  const int n = 3;
  KinematicSimulator sim(wide(n), 1e-9);
  JointState x0{JointVector(n), JointVector(n), JointVector(n)};
  x0.q << 0.1, -0.2, 0.3;
  x0.qd << 0.5, 0.0, -0.25;
  x0.qdd << -1.0, 2.0, 0.5;
  JointVector c0(n), c1(n);
  c0 << 3.0, -2.0, 1.0;
  c1 << -1.5, 4.0, 0.25;
  sim.reset(x0, 0.0);
  const double dt = 1e-3;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * dt;
    Command c{.jerk_begin = c0 + c1 * t, .jerk_end = c0 + c1 * (t + dt)};
    sim.step(c, dt);
  }
  const double T = 2.0;
  for (int i = 0; i < n; ++i) {
    const double q = x0.q[i] + x0.qd[i] * T + x0.qdd[i] * T * T / 2 + c0[i] * std::pow(T, 3) / 6 +
                     c1[i] * std::pow(T, 4) / 24;
    const double v = x0.qd[i] + x0.qdd[i] * T + c0[i] * T * T / 2 + c1[i] * std::pow(T, 3) / 6;
    const double a = x0.qdd[i] + c0[i] * T + c1[i] * T * T / 2;
    EXPECT_NEAR(sim.state().q[i], q, 1e-10);
    EXPECT_NEAR(sim.state().qd[i], v, 1e-10);
    EXPECT_NEAR(sim.state().qdd[i], a, 1e-10);
  }
  EXPECT_NEAR(sim.time_s(), 2.0, 1e-12);
  EXPECT_TRUE(sim.events().empty());
}

TEST(Kinematic, ZeroCommandFromRestStaysAtRest) {
  KinematicSimulator sim(wide(2), 1e-9);
  sim.reset(JointState::at_rest(JointVector::Constant(2, 0.3)), 0.0);
  Command zero{.jerk_begin = JointVector::Zero(2), .jerk_end = JointVector::Zero(2)};
  for (int k = 0; k < 100; ++k) sim.step(zero, 1e-3);
  EXPECT_EQ(sim.state().q, JointVector::Constant(2, 0.3));
  EXPECT_EQ(sim.state().qd, JointVector::Zero(2));
}

TEST(Kinematic, ReportsLimitViolations) {
  JointLimits L(JointVector::Constant(1, -1), JointVector::Constant(1, 1),
                JointVector::Constant(1, 0.5), JointVector::Constant(1, 2.0),
                JointVector::Constant(1, 10.0));
  KinematicSimulator sim(L, 1e-9);
  sim.reset(JointState::at_rest(JointVector::Zero(1)), 0.0);
  Command c{.jerk_begin = JointVector::Constant(1, 20.0),
            .jerk_end = JointVector::Constant(1, 20.0)};
  for (int k = 0; k < 1000; ++k) sim.step(c, 1e-3);
  std::set<std::string> kinds;
  for (const auto& e : sim.events()) kinds.insert(e.kind);
  EXPECT_TRUE(kinds.count("jerk_limit"));
  EXPECT_TRUE(kinds.count("acceleration_limit"));
  EXPECT_TRUE(kinds.count("velocity_limit"));
  EXPECT_TRUE(kinds.count("position_limit"));
}

}  // namespace
}  // namespace recede::sim
