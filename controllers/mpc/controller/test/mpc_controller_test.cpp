#include "mpc_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <recede/error.hpp>
#include <recede/triple_integrator.hpp>

#include "mpc_test_support.hpp"

namespace recede::mpc {
namespace {

using testing::default_options;
using testing::panda_limits;
using testing::random_configuration;
using testing::run_closed_loop;

ControlTask p2p_task(const JointLimits& L, const JointVector& a, const JointVector& b) {
  ControlTask t;
  t.start = JointState::at_rest(a);
  t.path = {a, b};
  t.limits = &L;
  t.control_period_s = 1e-3;
  return t;
}

void expect_exact_arrival(const testing::ClosedLoop& r, const JointVector& goal) {
  EXPECT_EQ(r.status, ControlStatus::kFinished);
  EXPECT_LT((r.final_state.q - goal).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(r.final_state.qd.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(r.final_state.qdd.cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LE(r.worst_violation, 1e-9);
  EXPECT_LE(r.worst_jerk_ratio, 1.0 + 1e-9);
}

// Random rest-to-rest pairs, independent per joint, auto T_F: the closed loop reaches the goal at
// rest at T_F and every 1 kHz sample is within the limits.
TEST(MpcPointToPoint, ConvergesOnRandomPairsWithinLimits) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(2024);
  for (const int horizon : {10, 20, 40}) {
    for (int trial = 0; trial < 4; ++trial) {
      const JointVector a = random_configuration(L, rng), b = random_configuration(L, rng);
      JerkMpcController c(default_options(MpcMode::kPointToPoint, horizon), "mpc.point_to_point");
      const ControlTask task = p2p_task(L, a, b);
      c.start(task);
      const double tf = *c.planned_duration_s();
      EXPECT_GE(tf, c.final_time_lower_bound_s() - 1e-3);
      const testing::ClosedLoop r = run_closed_loop(c, task);
      SCOPED_TRACE("N = " + std::to_string(horizon) + ", trial " + std::to_string(trial));
      expect_exact_arrival(r, b);
      EXPECT_NEAR(r.duration_s, tf, 1e-9);
      EXPECT_EQ(c.failed_solves(), 0);
      EXPECT_GT(c.solves(), 1);
    }
  }
}

TEST(MpcPointToPoint, ConfiguredFinalTimeAndMovingStart) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(7);
  const JointVector a = random_configuration(L, rng), b = random_configuration(L, rng);
  MpcOptions o = default_options(MpcMode::kPointToPoint, 20);
  o.final_time_s = 6.0;
  JerkMpcController c(o, "mpc.point_to_point");
  ControlTask task = p2p_task(L, a, b);
  c.start(task);
  EXPECT_NEAR(*c.planned_duration_s(), 6.0, 1e-12);
  expect_exact_arrival(run_closed_loop(c, task), b);
  // a moving start (within the limits)
  task.start.qd = 0.3 * L.velocity();
  task.start.qdd = -0.2 * L.acceleration();
  c.start(task);
  expect_exact_arrival(run_closed_loop(c, task), b);
}

TEST(MpcPointToPoint, StructuredAndAdmmGiveTheSameClosedLoop) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(99);
  const JointVector a = random_configuration(L, rng);
  JointVector b = a + 0.3 * (random_configuration(L, rng) - a);
  MpcOptions o = default_options(MpcMode::kPointToPoint, 10);
  o.final_time_s = 2.0;
  o.recalc_period_s = 0.05;
  o.terminal_tolerance = 1e-4;
  JerkMpcController gi(o, "s");
  o.solver = MpcSolver::kAdmm;
  JerkMpcController admm(o, "a");
  const ControlTask task = p2p_task(L, a, b);
  gi.start(task);
  admm.start(task);
  const auto r1 = run_closed_loop(gi, task);
  const auto r2 = run_closed_loop(admm, task);
  EXPECT_EQ(r1.status, ControlStatus::kFinished);
  EXPECT_EQ(r2.status, ControlStatus::kFinished);
  EXPECT_LT((r1.final_state.q - r2.final_state.q).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((r2.final_state.q - b).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_NEAR(gi.predicted_cost(), admm.predicted_cost(), 1e-3 * (1 + gi.predicted_cost()));
}

TEST(MpcPointToPoint, Deterministic) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(5);
  const JointVector a = random_configuration(L, rng), b = random_configuration(L, rng);
  const ControlTask task = p2p_task(L, a, b);
  JerkMpcController c1(default_options(MpcMode::kPointToPoint), "x"),
      c2(default_options(MpcMode::kPointToPoint), "x");
  c1.start(task);
  c2.start(task);
  const auto r1 = run_closed_loop(c1, task);
  const auto r2 = run_closed_loop(c2, task);
  EXPECT_EQ(r1.steps, r2.steps);
  EXPECT_EQ(r1.final_state.q, r2.final_state.q);  // bit-identical
  EXPECT_EQ(*c1.planned_duration_s(), *c2.planned_duration_s());
  // and the same controller started again
  c1.start(task);
  const auto r3 = run_closed_loop(c1, task);
  EXPECT_EQ(r1.final_state.q, r3.final_state.q);
}

TEST(MpcPointToPoint, PathCostScoresTheExecutedTrajectory) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(11);
  const JointVector a = random_configuration(L, rng), b = random_configuration(L, rng);
  JerkMpcController c(default_options(MpcMode::kPointToPoint), "x");
  const ControlTask near = p2p_task(L, a, a + 0.1 * (b - a));
  const ControlTask far = p2p_task(L, a, b);
  const double c_near = c.path_cost(near), c_far = c.path_cost(far);
  EXPECT_GT(c_near, 0);
  EXPECT_LT(c_near, c_far);
  // equals the cost start() reports, and step() refuses to run before start()
  Command cmd;
  EXPECT_EQ(c.step(0.0, far.start, cmd), ControlStatus::kFailed);
  c.start(far);
  EXPECT_DOUBLE_EQ(c.predicted_cost(), c_far);
  JointVector outside = b;
  outside[0] = 4.0;
  EXPECT_TRUE(std::isinf(c.path_cost(p2p_task(L, a, outside))));
}

// --------------------------------------------------------------------------------- bad inputs

TEST(MpcBadInput, GoalOutsideLimits) {
  const JointLimits L = panda_limits();
  JointVector a = JointVector::Zero(7);
  a[3] = -1.5;
  a[5] = 1.5;
  JointVector b = a;
  b[1] = 2.0;
  JerkMpcController c(default_options(MpcMode::kPointToPoint), "mpc.point_to_point");
  try {
    c.start(p2p_task(L, a, b));
    FAIL() << "accepted a goal outside the limits";
  } catch (const TaskError& e) {
    EXPECT_THAT(std::string(e.what()),
                ::testing::MatchesRegex(".*goal is outside the joint limits: joint 2.*"));
  }
}

TEST(MpcBadInput, FinalTimeTooShortReportsTheMinimalOne) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(3);
  const JointVector a = random_configuration(L, rng), b = random_configuration(L, rng);
  MpcOptions o = default_options(MpcMode::kPointToPoint);
  JerkMpcController automatic(o, "mpc.point_to_point");
  automatic.start(p2p_task(L, a, b));
  const double t_min = *automatic.planned_duration_s();
  o.final_time_s = 0.5 * t_min;
  JerkMpcController c(o, "mpc.point_to_point");
  try {
    c.start(p2p_task(L, a, b));
    FAIL() << "accepted an infeasible final time";
  } catch (const TaskError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, ::testing::MatchesRegex(".*infeasible: final_time_s = .* is too short.*"));
    std::ostringstream os;
    os.precision(6);
    os << t_min;
    EXPECT_NE(m.find("smallest feasible final time found is " + os.str() + " s"), std::string::npos)
        << m;
  }
}

TEST(MpcBadInput, NonFiniteStateIsRefusedWithoutNaNCommands) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(4);
  const JointVector a = random_configuration(L, rng), b = random_configuration(L, rng);
  JerkMpcController c(default_options(MpcMode::kPointToPoint), "mpc.point_to_point");
  ControlTask task = p2p_task(L, a, b);
  c.start(task);
  Command cmd;
  ASSERT_EQ(c.step(0.0, task.start, cmd), ControlStatus::kRunning);
  JointState bad = task.start;
  bad.qd[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(c.step(1e-3, bad, cmd), ControlStatus::kFailed);
  EXPECT_TRUE(cmd.jerk_begin.allFinite() && cmd.jerk_end.allFinite() && cmd.q_ref.allFinite());
  EXPECT_EQ(cmd.jerk_begin.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NE(c.message().find("not finite"), std::string::npos) << c.message();
  // a NaN start is refused by start()
  task.start.q[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(c.start(task), TaskError);
  // a non-finite time too
  c.start(p2p_task(L, a, b));
  EXPECT_EQ(c.step(std::numeric_limits<double>::infinity(), JointState::at_rest(a), cmd),
            ControlStatus::kFailed);
}

TEST(MpcBadInput, WrongSizesAndMissingLimits) {
  const JointLimits L = panda_limits();
  JerkMpcController c(default_options(MpcMode::kPointToPoint), "mpc.point_to_point");
  ControlTask t;
  EXPECT_THROW(c.start(t), TaskError);  // no limits
  t.limits = &L;
  t.start = JointState::at_rest(JointVector::Zero(6));
  t.path = {JointVector::Zero(6)};
  EXPECT_THROW(c.start(t), TaskError);
}

// ----------------------------------------------------------------------------------- tracking

TEST(MpcTracking, FollowsMultiWaypointPathsCloselyAndArrivesExactly) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(31);
  double worst_dev = 0;
  for (const int horizon : {10, 20}) {
    for (int trial = 0; trial < 3; ++trial) {
      ControlTask task;
      task.limits = &L;
      JointVector q = random_configuration(L, rng);
      task.path.push_back(q);
      for (int w = 0; w < 3; ++w) {
        // waypoints within 0.6 rad per joint of the previous one, inside the limits
        JointVector next = q;
        for (int i = 0; i < 7; ++i)
          next[i] = std::clamp(q[i] + std::uniform_real_distribution<double>(-0.6, 0.6)(rng),
                               L.lower()[i], L.upper()[i]);
        task.path.push_back(next);
        q = next;
      }
      task.start = JointState::at_rest(task.path.front());
      JerkMpcController c(default_options(MpcMode::kTracking, horizon, 1000.0, 1.0, 1e-3, 1e-6),
                          "mpc.tracking");
      c.start(task);
      const testing::ClosedLoop r = run_closed_loop(c, task);
      SCOPED_TRACE("N = " + std::to_string(horizon) + ", trial " + std::to_string(trial));
      expect_exact_arrival(r, task.path.back());
      worst_dev = std::max(worst_dev, r.max_path_deviation_rad);
      EXPECT_LT(r.max_path_deviation_rad, 5e-3);
    }
  }
  std::printf("tracking: worst deviation from the path polyline %.3g rad\n", worst_dev);
}

// A moving start along the path (0.5-1 rad/s along the first segment, some acceleration): the
// controller accepts, the reference starts at that speed (no slower than from rest), the closed
// loop stays within the limits, stays near the path and arrives; the first command continues the
// start state's acceleration (jerk within its limit).
TEST(MpcTracking, StartsFromAMovingStateOnThePath) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    ControlTask task;
    task.limits = &L;
    task.control_period_s = 1e-3;
    JointVector q = random_configuration(L, rng);
    // keep the first waypoint away from the limits so the lead-in is not cut short
    for (int i = 0; i < 7; ++i) q[i] = std::clamp(q[i], L.lower()[i] + 0.3, L.upper()[i] - 0.3);
    task.path.push_back(q);
    for (int w = 0; w < 2; ++w) {
      JointVector next = q;
      for (int i = 0; i < 7; ++i)
        next[i] = std::clamp(q[i] + std::uniform_real_distribution<double>(-0.8, 0.8)(rng),
                             L.lower()[i], L.upper()[i]);
      task.path.push_back(next);
      q = next;
    }
    const JointVector u = (task.path[1] - task.path[0]).normalized();
    const double speed = 0.5 + 0.25 * trial;  // 0.5, 0.75, 1.0 rad/s along the path
    task.start = JointState::at_rest(task.path.front());
    JerkMpcController rest(default_options(MpcMode::kTracking, 20, 1000.0, 1.0, 1e-3, 1e-6),
                           "mpc.tracking");
    rest.start(task);
    const double t_rest = *rest.planned_duration_s();
    task.start.qd = speed * u;
    task.start.qdd = 0.5 * u;
    SCOPED_TRACE("trial " + std::to_string(trial) + ", " + std::to_string(speed) + " rad/s");
    JerkMpcController c(default_options(MpcMode::kTracking, 20, 1000.0, 1.0, 1e-3, 1e-6),
                        "mpc.tracking");
    ASSERT_NO_THROW(c.start(task));
    EXPECT_THAT(c.message(), ::testing::HasSubstr("moving start"));
    // the acceleration mismatch (0.5 rad/s² against the lead-in's) may make the first attempt
    // overshoot a limit between knots and fall back to a lower time_scale: still not much slower
    EXPECT_LE(*c.planned_duration_s(), 1.25 * t_rest) << c.message() << " / " << rest.message();
    Command first = Command::zeros(7);
    ASSERT_EQ(c.step(0.0, task.start, first), ControlStatus::kRunning);
    for (int i = 0; i < 7; ++i) {
      EXPECT_LE(std::abs(first.jerk_begin[i]), L.jerk()[i] * (1 + 1e-9));
      EXPECT_LE(std::abs(first.jerk_end[i]), L.jerk()[i] * (1 + 1e-9));
      EXPECT_LE(std::abs(first.qdd_ref[i] - task.start.qdd[i]), L.jerk()[i] * 1e-3 * (1 + 1e-9));
      EXPECT_NEAR(first.qd_ref[i], task.start.qd[i], 1e-3 * L.acceleration()[i]);
    }
    c.start(task);
    const testing::ClosedLoop r = run_closed_loop(c, task);
    expect_exact_arrival(r, task.path.back());
    EXPECT_LT(r.max_path_deviation_rad, 2e-2);
    std::printf("moving start %.2f rad/s: T_F %.3f s (from rest %.3f s), deviation %.3g rad\n",
                speed, r.duration_s, t_rest, r.max_path_deviation_rad);
  }
}

TEST(MpcTracking, PathCostPrefersTheShorterPath) {
  const JointLimits L = panda_limits();
  JointVector a = JointVector::Zero(7), b = JointVector::Zero(7), detour = JointVector::Zero(7);
  a << 0, -0.5, 0, -2.0, 0, 1.5, 0.7;
  b << 0.8, 0.2, 0.3, -1.5, 0.2, 2.0, 0.7;
  detour << -0.8, -1.0, -0.5, -2.5, -0.5, 1.0, 0.0;
  JerkMpcController c(default_options(MpcMode::kTracking, 20, 1000.0, 1.0, 1e-3), "mpc.tracking");
  ControlTask direct;
  direct.limits = &L;
  direct.start = JointState::at_rest(a);
  direct.path = {a, b};
  ControlTask around = direct;
  around.path = {a, detour, b};
  EXPECT_LT(c.path_cost(direct), c.path_cost(around));
}

// A joint-level servo plant (unit inertia per joint, PD on the Command's references, substepped):
// what the dynamic simulator's position modes do, without the dynamics.
struct ServoRun {
  JointState final_state;
  double worst_ref_error = 0.0;  ///< max |q_ref(k) - q_nominal(k)| vs the exact jerk integral
  ControlStatus status = ControlStatus::kRunning;
};

ServoRun run_servo(JerkMpcController& c, const ControlTask& task, bool use_velocity,
                   bool frozen = false, double hold_s = 2.0) {
  const double kp = 400.0, kd = 40.0, dt = task.control_period_s;
  const int sub = 10;
  ServoRun r;
  JointState x = task.start, nominal = task.start;
  Command cmd;
  long k_done = -1;
  for (long k = 0; k < 60000; ++k) {
    const ControlStatus st = c.step(static_cast<double>(k) * dt, x, cmd);
    r.status = st;
    if (st == ControlStatus::kFailed) break;
    if (st == ControlStatus::kFinished && k_done < 0) k_done = k;
    if (k_done >= 0 && static_cast<double>(k - k_done) * dt >= hold_s) break;
    if (st == ControlStatus::kRunning) {
      integrate_linear_jerk(nominal, cmd.jerk_begin, cmd.jerk_end, dt);
      r.worst_ref_error =
          std::max(r.worst_ref_error, (cmd.q_ref - nominal.q).cwiseAbs().maxCoeff());
    }
    if (frozen) continue;
    for (int i = 0; i < sub; ++i) {
      const JointVector a =
          kp * (cmd.q_ref - x.q) +
          kd * ((use_velocity ? cmd.qd_ref : JointVector::Zero(x.q.size())) - x.qd);
      x.qdd = a;
      x.qd += a * (dt / sub);
      x.q += x.qd * (dt / sub);
    }
  }
  r.final_state = x;
  return r;
}

// Nominal state feedback: the references are the exact integral of the commanded jerk (the
// MPC's plan), so a PD servo follows the plan and ends at the goal; with measured feedback the
// same position-only servo is a pure damper and the arm hardly moves.
TEST(MpcStateFeedback, NominalReferencesDriveAJointServoToTheGoal) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(11);
  const JointVector a = random_configuration(L, rng), b = random_configuration(L, rng);
  for (const MpcMode mode : {MpcMode::kPointToPoint, MpcMode::kTracking}) {
    for (const bool use_velocity : {false, true}) {
      MpcOptions o = default_options(mode);
      o.state_feedback = MpcStateFeedback::kNominal;
      o.resync_threshold_rad = 0.0;
      JerkMpcController c(o, "mpc");
      const ControlTask task = p2p_task(L, a, b);
      c.start(task);
      const ServoRun r = run_servo(c, task, use_velocity);
      EXPECT_EQ(r.status, ControlStatus::kFinished);
      EXPECT_LT(r.worst_ref_error, 1e-9);
      EXPECT_LT((r.final_state.q - b).cwiseAbs().maxCoeff(), 1e-3) << c.message();
      EXPECT_EQ(c.resyncs(), 0);
      EXPECT_GT(c.max_deviation_rad(), 0.0);
      EXPECT_NE(c.message().find("nominal state feedback"), std::string::npos);
    }
  }
  MpcOptions o = default_options(MpcMode::kPointToPoint);
  o.state_feedback = MpcStateFeedback::kMeasured;
  JerkMpcController c(o, "mpc");
  const ControlTask task = p2p_task(L, a, b);
  c.start(task);
  const JointState before = task.start;
  const ServoRun r = run_servo(c, task, false, false, 0.0);
  // the motion ends (T_F) with the arm still far from the goal: it moved < 20% of the way
  EXPECT_GT((r.final_state.q - b).cwiseAbs().maxCoeff(),
            0.8 * (before.q - b).cwiseAbs().maxCoeff());
}

// On the exact kinematic model the measured and the nominal state coincide: both modes give the
// identical closed loop.
TEST(MpcStateFeedback, KinematicClosedLoopIsTheSameInBothModes) {
  const JointLimits L = panda_limits();
  std::mt19937_64 rng(12);
  const JointVector a = random_configuration(L, rng), b = random_configuration(L, rng);
  MpcOptions o = default_options(MpcMode::kTracking);
  o.state_feedback = MpcStateFeedback::kMeasured;
  JerkMpcController cm(o, "mpc");
  o.state_feedback = MpcStateFeedback::kNominal;
  JerkMpcController cn(o, "mpc");
  const ControlTask task = p2p_task(L, a, b);
  cm.start(task);
  cn.start(task);
  const testing::ClosedLoop rm = run_closed_loop(cm, task), rn = run_closed_loop(cn, task);
  expect_exact_arrival(rn, b);
  EXPECT_EQ(rm.steps, rn.steps);
  EXPECT_EQ((rm.final_state.q - rn.final_state.q).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(cn.resyncs(), 0);
  EXPECT_EQ(cn.max_deviation_rad(), 0.0);
}

// A blocked arm (the measured state never moves): the nominal state is re-synchronised to it
// when the deviation exceeds resync_threshold_rad, never with threshold 0.
TEST(MpcStateFeedback, ResynchronisesAboveTheThreshold) {
  const JointLimits L = panda_limits();
  JointVector a = JointVector::Zero(7), b = JointVector::Zero(7);
  a << 0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0;
  b = a;
  b[0] = 1.5;
  for (const double thr : {0.0, 0.1}) {
    MpcOptions o = default_options(MpcMode::kPointToPoint);
    o.final_time_s = 3.0;  // slack: a re-planned motion from the start still fits
    o.resync_threshold_rad = thr;
    JerkMpcController c(o, "mpc");
    const ControlTask task = p2p_task(L, a, b);
    c.start(task);
    const ServoRun r = run_servo(c, task, true, /*frozen=*/true, 0.0);
    EXPECT_NE(r.status, ControlStatus::kFailed) << c.message();
    if (thr == 0.0) {
      EXPECT_EQ(c.resyncs(), 0);
      EXPECT_GT(c.max_deviation_rad(), 1.0);
    } else {
      EXPECT_GT(c.resyncs(), 0) << c.message();
    }
  }
}

}  // namespace
}  // namespace recede::mpc
