// Fidelity and error tests of the simbody simulator: closed-form single pendulum, an independent
// RK4 double pendulum, energy conservation, gravity compensation of the Panda, events, bad input.
#include "simbody_simulator.hpp"

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/params.hpp>
#include <recede/robot_model.hpp>

#include "scurve.hpp"
#include "simbody_params.hpp"

namespace recede::sim {
namespace {

constexpr double kG = 9.81;
const std::string kSource = RECEDE_SOURCE_DIR;

// A link hanging along -z from a revolute joint about y; CoM at distance a, inertia about the CoM
// diag(jx, jy, jz).
std::string link_xml(const std::string& name, double m, double a, double jy,
                     const std::string& extra = "") {
  return "<link name=\"" + name + "\"><inertial><origin xyz=\"0 0 " + std::to_string(-a) +
         "\"/><mass value=\"" + std::to_string(m) + "\"/><inertia ixx=\"" + std::to_string(jy) +
         "\" iyy=\"" + std::to_string(jy) + "\" izz=\"" + std::to_string(jy) +
         "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>" + extra + "</link>";
}
std::string joint_xml(const std::string& name, const std::string& parent, const std::string& child,
                      double z, const std::string& limit = "") {
  return "<joint name=\"" + name + "\" type=\"" + (limit.empty() ? "continuous" : "revolute") +
         "\"><origin xyz=\"0 0 " + std::to_string(z) + "\"/><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><axis xyz=\"0 1 0\"/>" + limit + "</joint>";
}

struct DoublePendulum {
  double m1 = 1.2, a1 = 0.35, j1 = 0.02, L1 = 0.8, m2 = 0.7, a2 = 0.3, j2 = 0.01;
  std::string urdf() const {
    return "<robot name=\"double\"><link name=\"base\"/>" + link_xml("l1", m1, a1, j1) +
           link_xml("l2", m2, a2, j2) + joint_xml("j1", "base", "l1", 0.0) +
           joint_xml("j2", "l1", "l2", -L1) + "</robot>";
  }
  // Lagrange's equations for angles measured from the downward vertical about +y (the planar
  // two-link arm): M(q) qdd + c(q, qd) + dV/dq = 0.
  Eigen::Vector4d f(const Eigen::Vector4d& y) const {
    const double t1 = y[0], t2 = y[1], w1 = y[2], w2 = y[3];
    const double c2 = std::cos(t2), s2 = std::sin(t2);
    Eigen::Matrix2d M;
    M(0, 0) = j1 + m1 * a1 * a1 + j2 + m2 * (L1 * L1 + a2 * a2 + 2 * L1 * a2 * c2);
    M(0, 1) = M(1, 0) = j2 + m2 * (a2 * a2 + L1 * a2 * c2);
    M(1, 1) = j2 + m2 * a2 * a2;
    const double h = m2 * L1 * a2 * s2;
    Eigen::Vector2d rhs;
    rhs[0] = h * (2 * w1 * w2 + w2 * w2) - m1 * kG * a1 * std::sin(t1) -
             m2 * kG * (L1 * std::sin(t1) + a2 * std::sin(t1 + t2));
    rhs[1] = -h * w1 * w1 - m2 * kG * a2 * std::sin(t1 + t2);
    const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    const Eigen::Vector2d acc((M(1, 1) * rhs[0] - M(0, 1) * rhs[1]) / det,
                              (M(0, 0) * rhs[1] - M(1, 0) * rhs[0]) / det);
    return {w1, w2, acc[0], acc[1]};
  }
  Eigen::Vector4d rk4(Eigen::Vector4d y, double T, double h) const {
    const int n = static_cast<int>(std::lround(T / h));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector4d k1 = f(y), k2 = f(y + h / 2 * k1), k3 = f(y + h / 2 * k2),
                            k4 = f(y + h * k3);
      y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return y;
  }
};

SimbodyOptions passive(double accuracy = 1e-6) {
  SimbodyOptions o;
  o.mode = CommandMode::kPassive;
  o.integrator = "rkmerson";
  o.accuracy = accuracy;
  return o;
}

Params params(const std::string& yaml) {
  return validate_params(simbody_schema(), parse_yaml(yaml, "test.yaml"), "simbody");
}

// The plugin's defaults (gains, integrator) for the Panda, in the given mode.
SimbodyOptions panda_defaults(const RobotModel& robot, const std::string& mode) {
  return simbody_options(params("{command_mode: " + mode + "}"), robot);
}

// The sine-tracking task of the Panda tests: q_ref = q0 + amp sin(w t) and its derivatives.
struct SineTask {
  JointVector q0{JointVector(7)}, amp{JointVector(7)};
  double w = 2.0;
  SineTask() {
    q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
    amp << 0.3, 0.2, 0.3, 0.25, 0.3, 0.3, 0.3;
  }
  JointState start() const {
    JointState x = JointState::at_rest(q0);
    x.qd = amp * w;
    return x;
  }
  Command at(double t) const {
    Command c = Command::hold(q0);
    for (int i = 0; i < 7; ++i) {
      c.q_ref[i] = q0[i] + amp[i] * std::sin(w * t);
      c.qd_ref[i] = amp[i] * w * std::cos(w * t);
      c.qdd_ref[i] = -amp[i] * w * w * std::sin(w * t);
    }
    return c;
  }
};

RobotModel panda() {
  RobotLoadOptions o;
  o.urdf = kSource + "/configs/robots/panda/panda.urdf";
  o.limits = kSource + "/configs/robots/panda/limits.yaml";
  return RobotModel::load(o);
}

// Small-angle period of a physical pendulum T = 2 pi sqrt((J + m a^2) / (m g a)), measured from
// the downward zero crossings over 5 periods (interpolated linearly within the 1 ms step).
// Amplitude 0.01 rad: the finite-amplitude correction is theta0^2/16 = 6e-6; tolerance 2e-5.
TEST(SimbodyPendulum, SmallAnglePeriodMatchesClosedForm) {
  const double m = 1.5, a = 0.6, j = 0.03;
  const std::string urdf = "<robot name=\"pendulum\"><link name=\"base\"/>" +
                           link_xml("bob", m, a, j) + joint_xml("pin", "base", "bob", 0.0) +
                           "</robot>";
  const RobotModel robot = RobotModel::from_urdf_string(urdf, "pendulum");
  SimbodySimulator sim(robot, passive(1e-10));
  JointVector q0(1);
  q0 << 0.01;
  sim.reset(JointState::at_rest(q0), 0.0);
  const double dt = 1e-3, T = 2 * std::numbers::pi * std::sqrt((j + m * a * a) / (m * kG * a));
  std::vector<double> crossings;
  double prev = q0[0];
  while (crossings.size() < 6 && sim.time_s() < 20) {
    const double t0 = sim.time_s();
    sim.step(Command::none(), dt);
    const double q = sim.state().q[0];
    if (prev > 0 && q <= 0) crossings.push_back(t0 + dt * prev / (prev - q));
    prev = q;
  }
  ASSERT_EQ(crossings.size(), 6u);
  const double measured = (crossings.back() - crossings.front()) / 5;
  EXPECT_NEAR(measured / T, 1.0, 2e-5) << "T = " << T << " s, measured " << measured << " s";
}

// Simbody (rkmerson, accuracy 1e-10) against this file's own RK4 of Lagrange's equations
// (h = 1e-4 s) over 3 s from a large swing: every angle within 1e-6 rad.
TEST(SimbodyPendulum, DoublePendulumMatchesIndependentRk4) {
  const DoublePendulum p;
  const RobotModel robot = RobotModel::from_urdf_string(p.urdf(), "double");
  SimbodySimulator sim(robot, passive(1e-10));
  JointVector q0(2);
  q0 << 0.9, -0.5;
  sim.reset(JointState::at_rest(q0), 0.0);
  const double dt = 1e-3;
  Eigen::Vector4d y(q0[0], q0[1], 0, 0);
  double worst = 0;
  for (int seg = 0; seg < 30; ++seg) {  // compare every 0.1 s
    for (int k = 0; k < 100; ++k) sim.step(Command::none(), dt);
    y = p.rk4(y, 0.1, 1e-4);
    worst = std::max({worst, std::abs(sim.state().q[0] - y[0]), std::abs(sim.state().q[1] - y[1])});
    ASSERT_NEAR(sim.state().qd[0], y[2], 1e-5) << "t = " << sim.time_s();
    ASSERT_NEAR(sim.state().qd[1], y[3], 1e-5) << "t = " << sim.time_s();
  }
  EXPECT_LT(worst, 1e-6);
}

// Without damping or control the total energy stays put: relative drift over 10 s below 1e-5
// with rk3 and with rkmerson at accuracy 1e-6, below 1e-9 with rkmerson at accuracy 1e-10.
TEST(SimbodyPendulum, EnergyIsConservedWithoutDampingOrControl) {
  const DoublePendulum p;
  const RobotModel robot = RobotModel::from_urdf_string(p.urdf(), "double");
  struct Case {
    const char* integrator;
    double accuracy, bound;
  };
  for (const Case& c :
       {Case{"rk3", 1e-6, 1e-5}, Case{"rkmerson", 1e-6, 1e-5}, Case{"rkmerson", 1e-10, 1e-9}}) {
    SimbodyOptions o = passive(c.accuracy);
    o.integrator = c.integrator;
    const double accuracy = c.accuracy, bound = c.bound;
    SimbodySimulator sim(robot, o);
    JointVector q0(2);
    q0 << 1.2, 0.4;
    sim.reset(JointState::at_rest(q0), 0.0);
    const double e0 = sim.energy();
    double drift = 0;
    for (int k = 0; k < 10000; ++k) {
      sim.step(Command::none(), 1e-3);
      drift = std::max(drift, std::abs(sim.energy() - e0) / std::abs(e0));
    }
    EXPECT_LT(drift, bound) << c.integrator << " accuracy " << accuracy;
    std::cout << c.integrator << " accuracy " << accuracy << ": relative energy drift " << drift
              << "\n";
    EXPECT_TRUE(sim.events().empty());
  }
}

// Viscous damping removes energy (sanity check of the damping parameter).
TEST(SimbodyPendulum, DampingDissipatesEnergy) {
  const DoublePendulum p;
  const RobotModel robot = RobotModel::from_urdf_string(p.urdf(), "double");
  SimbodyOptions o = passive();
  o.damping = JointVector::Constant(2, 0.5);
  SimbodySimulator sim(robot, o);
  JointVector q0(2);
  q0 << 1.2, 0.4;
  sim.reset(JointState::at_rest(q0), 0.0);
  const double e0 = sim.energy();
  double e_prev = e0;
  for (int k = 0; k < 3000; ++k) {
    sim.step(Command::none(), 1e-3);
    ASSERT_LE(sim.energy(), e_prev + 1e-9);
    e_prev = sim.energy();
  }
  EXPECT_LT(e_prev, e0 - 0.1 * std::abs(e0));
}

// The torque changes every step (zero-order hold). A single pin without gravity driven in
// position_velocity_acceleration mode with zero gains gets tau = J qdd_ref, so q must be the exact
// double sum of the piecewise-constant qdd_ref: checks that each new torque takes effect at once.
TEST(SimbodyControl, PiecewiseConstantTorqueTakesEffectEveryStep) {
  const std::string urdf = "<robot name=\"wheel\"><link name=\"base\"/>" +
                           link_xml("wheel", 2.0, 0.0, 0.05) +
                           joint_xml("pin", "base", "wheel", 0.0) + "</robot>";
  const RobotModel robot = RobotModel::from_urdf_string(urdf, "wheel");
  SimbodyOptions o;
  o.mode = CommandMode::kPositionVelocityAcceleration;
  o.kp = JointVector::Zero(1);
  o.kd = JointVector::Zero(1);
  o.gravity_W.setZero();
  o.torque_rate_limit_nm_per_s = 0;
  o.accuracy = 1e-10;
  SimbodySimulator sim(robot, o);
  sim.reset(JointState::at_rest(JointVector::Zero(1)), 0.0);
  const double dt = 1e-3;
  double q = 0, v = 0;
  for (int k = 0; k < 500; ++k) {
    Command c = Command::hold(JointVector::Zero(1));
    c.qdd_ref[0] = 3.0 * std::sin(0.05 * k) + (k % 7 == 0 ? 2.0 : 0.0);
    sim.step(c, dt);
    q += v * dt + c.qdd_ref[0] * dt * dt / 2;
    v += c.qdd_ref[0] * dt;
    ASSERT_NEAR(sim.state().q[0], q, 1e-10) << "step " << k;
    ASSERT_NEAR(sim.state().qd[0], v, 1e-9) << "step " << k;
    ASSERT_NEAR(sim.state().qdd[0], c.qdd_ref[0], 1e-9) << "step " << k;
  }
}

// Gravity compensation holds random Panda configurations still for 5 s: position mode with
// q_ref = q0 (default gains) and pure compensation (zero gains), |q - q0| < 1e-4 rad throughout.
TEST(SimbodyPanda, GravityCompensationHoldsRandomConfigurations) {
  const RobotModel robot = panda();
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    JointVector q0(7);
    for (int i = 0; i < 7; ++i) {
      const double lo = robot.limits().lower()[i], hi = robot.limits().upper()[i];
      q0[i] =
          std::uniform_real_distribution<double>(lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo))(rng);
    }
    for (const bool zero_gains : {false, true}) {
      SimbodyOptions o = panda_defaults(robot, "position");
      if (zero_gains) o.kp = o.kd = JointVector::Zero(7);
      SimbodySimulator sim(robot, o);
      sim.reset(JointState::at_rest(q0), 0.0);
      double worst = 0;
      for (int k = 0; k < 5000; ++k) {
        sim.step(Command::hold(q0), 1e-3);
        worst = std::max(worst, (sim.state().q - q0).cwiseAbs().maxCoeff());
      }
      EXPECT_LT(worst, 1e-4) << "trial " << trial << (zero_gains ? " (zero gains)" : "");
      EXPECT_TRUE(sim.events().empty()) << sim.events().front().kind;
    }
  }
}

// Tracking a smooth joint trajectory: computed torque (position_velocity_acceleration) tracks
// within 1e-3 rad and better than position-only PD.
TEST(SimbodyPanda, ComputedTorqueTracksBetterThanPositionPd) {
  const RobotModel robot = panda();
  const SineTask task;
  const double dt = 1e-3;
  auto worst_error = [&](const std::string& mode) {
    const SimbodyOptions o = panda_defaults(robot, mode);
    SimbodySimulator sim(robot, o);
    sim.reset(task.start(), 0.0);
    double worst = 0;
    for (int k = 0; k < 2000; ++k) {
      const Command c = task.at((k + 1) * dt);
      sim.step(c, dt);
      worst = std::max(worst, (sim.state().q - c.q_ref).cwiseAbs().maxCoeff());
    }
    EXPECT_FALSE(sim.diverged());
    return worst;
  };
  const double e_pva = worst_error("position_velocity_acceleration");
  const double e_p = worst_error("position");
  EXPECT_LT(e_pva, 1e-3);
  EXPECT_LT(e_pva, e_p);
}

// The straight-line demo of configs/experiments/control_modes.yaml in computed-torque mode: the
// scurve controller from "ready" to its goal, then the pipeline's goal hold (q_ref = goal, qd_ref
// = qdd_ref = 0) for 0.3 s. The last S-curve phase asks for more than 1000 N m/s on joints 1 and
// 3 with the axes of joints 1 and 3 nearly aligned (q2 = 0.4); clipping each joint's torque rate
// on its own would turn the torque change into the light anti-phase mode of joints 1 and 3 and
// push the simulated jerk (finite difference of the simulated acceleration) of joint 3 past its
// limit at the hand-over. The uniformly scaled change keeps it within the limits over the whole
// run, and the arm settles at the goal.
TEST(SimbodyPanda, ControllerToHoldHandOverKeepsSimulatedJerkWithinLimits) {
  const RobotModel robot = panda();
  SimbodyOptions o = panda_defaults(robot, "position_velocity_acceleration");
  o.report_statistics = true;
  SimbodySimulator sim(robot, o);
  JointVector start(7), goal(7);
  start << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  goal << -0.6, 0.4, 0.2, -1.9, 0.1, 2.3, 0.785;
  const double dt = 1e-3;
  control::SCurveController controller(0.8);
  controller.start({JointState::at_rest(start), {start, goal}, &robot.limits(), dt});
  sim.reset(JointState::at_rest(start), 0.0);
  Command c = Command::hold(start);
  JointVector worst = JointVector::Zero(7);
  bool rate_limited = false;
  auto step = [&](const Command& cmd) {
    const JointVector qdd0 = sim.state().qdd;
    sim.step(cmd, dt);
    const JointVector jerk = (sim.state().qdd - qdd0) / dt;
    EXPECT_TRUE(jerk.isApprox(sim.applied_jerk()));
    worst = worst.cwiseMax(jerk.cwiseAbs());
  };
  long k = 0;
  for (; k < 5000; ++k) {
    if (controller.step(static_cast<double>(k) * dt, sim.state(), c) != ControlStatus::kRunning)
      break;
    step(c);
  }
  ASSERT_LT(k, 5000) << "the controller did not finish";
  for (const auto& e : sim.events()) rate_limited |= e.kind == "torque_rate_limit";
  EXPECT_TRUE(rate_limited) << "the case no longer exercises the torque-rate limit";
  for (int i = 0; i < 300; ++i) step(Command::hold(goal));
  for (int j = 0; j < 7; ++j) EXPECT_LE(worst[j], robot.limits().jerk()[j]) << "joint " << j + 1;
  EXPECT_LT((sim.state().q - goal).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(sim.state().qd.cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_FALSE(sim.diverged());
  // report_statistics: peak torque per joint and the tracking error vs the references.
  int peaks = 0;
  double rms = -1, max = -1;
  for (const auto& e : sim.events()) {
    if (e.kind == "peak_torque") {
      ++peaks;
      EXPECT_GT(e.value, 0.0);
      EXPECT_LE(e.value, robot.limits().effort()[e.joint]);
    }
    if (e.kind == "tracking_error_rms") rms = e.value;
    if (e.kind == "tracking_error_max") max = e.value;
  }
  EXPECT_EQ(peaks, 7);
  EXPECT_GT(rms, 0.0);
  EXPECT_LE(rms, max);
  EXPECT_LT(max, 1e-2);
}

// jerk_limit_fraction bounds the acceleration jump of one step: a hand-over whose feed-forward
// jumps from 0 to 6 rad/s^2 and back to 0 in one step (an MPC's last reference vs the hold) stays
// within 0.8 of the jerk limits at the step boundary (plus the drift of the acceleration within the
// step).
TEST(SimbodyPanda, JerkLimitFractionBoundsAFeedForwardStep) {
  const RobotModel robot = panda();
  SimbodyOptions o = panda_defaults(robot, "position_velocity_acceleration");
  o.jerk_limit_fraction = 0.8;
  SimbodySimulator sim(robot, o);
  JointVector q0(7);
  q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  const double dt = 1e-3;
  sim.reset(JointState::at_rest(q0), 0.0);
  Command c = Command::hold(q0);
  c.qdd_ref = JointVector::Constant(7, 6.0);
  double worst = 0;
  for (int k = 0; k < 400; ++k) {
    if (k == 100) c = Command::hold(sim.state().q);
    const JointVector qdd0 = sim.state().qdd;
    sim.step(c, dt);
    const JointVector jerk = (sim.state().qdd - qdd0) / dt;
    worst = std::max(worst, jerk.cwiseAbs().cwiseQuotient(robot.limits().jerk()).maxCoeff());
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_FALSE(sim.diverged());
  bool jerk_limited = false;
  for (const auto& e : sim.events()) jerk_limited |= e.kind == "jerk_limit";
  EXPECT_TRUE(jerk_limited);
}

// The integrators at the default accuracy (1e-6) against rkmerson at 1e-10 on the Panda's sine
// tracking in computed-torque mode (2 s, 1 kHz): the error bound stated in docs/simbody.md.
TEST(SimbodyPanda, IntegratorsAtDefaultAccuracyMatchAReference) {
  const RobotModel robot = panda();
  const SineTask task;
  const double dt = 1e-3;
  auto run = [&](const std::string& integrator, double accuracy) {
    SimbodyOptions o = panda_defaults(robot, "position_velocity_acceleration");
    o.integrator = integrator;
    o.accuracy = accuracy;
    SimbodySimulator sim(robot, o);
    sim.reset(task.start(), 0.0);
    std::vector<JointVector> q;
    for (int k = 0; k < 2000; ++k) {
      sim.step(task.at((k + 1) * dt), dt);
      q.push_back(sim.state().q);
    }
    EXPECT_FALSE(sim.diverged()) << integrator;
    return q;
  };
  const auto ref = run("rkmerson", 1e-10);
  for (const char* integrator : {"rk3", "verlet"}) {
    const auto q = run(integrator, 1e-6);
    double worst = 0;
    for (std::size_t k = 0; k < q.size(); ++k)
      worst = std::max(worst, (q[k] - ref[k]).cwiseAbs().maxCoeff());
    std::cout << integrator << ": max |q - q_ref| = " << worst << " rad\n";
    EXPECT_LT(worst, 1e-6) << integrator;
  }
}

bool has_event(const SimbodySimulator& sim, const std::string& kind, int joint) {
  for (const auto& e : sim.events())
    if (e.kind == kind && e.joint == joint) return true;
  return false;
}

// A far position reference saturates the Panda's joint torque and its rate.
TEST(SimbodyEvents, TorqueSaturationAndRateLimitAreReported) {
  const RobotModel robot = panda();
  SimbodySimulator sim(robot, panda_defaults(robot, "position"));
  JointVector q0(7);
  q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  sim.reset(JointState::at_rest(q0), 0.0);
  JointVector target = q0;
  target[0] += 1.0;
  for (int k = 0; k < 200; ++k) {
    sim.step(Command::hold(target), 1e-3);
    ASSERT_LE(std::abs(sim.applied_torque()[0]), 87.0 + 1e-9);
  }
  EXPECT_TRUE(has_event(sim, "torque_limit", 0));
  EXPECT_TRUE(has_event(sim, "torque_rate_limit", 0));
  EXPECT_FALSE(has_event(sim, "torque_limit", 3));
  EXPECT_FALSE(sim.diverged());
}

// A passive pendulum released at 0.3 rad swings through tight position, velocity and
// acceleration limits: each is reported once for joint 0.
TEST(SimbodyEvents, LimitViolationsAreReported) {
  const std::string urdf =
      "<robot name=\"pendulum\"><link name=\"base\"/>" + link_xml("bob", 1.0, 0.5, 0.01) +
      joint_xml("pin", "base", "bob", 0.0,
                "<limit lower=\"-0.2\" upper=\"0.2\" velocity=\"0.5\" effort=\"10\"/>") +
      "</robot>";
  JointVector lo(1), hi(1), v(1), a(1), j(1), e(1);
  lo << -0.2;
  hi << 0.2;
  v << 0.5;
  a << 1.0;
  j << 1e6;
  e << 10;
  const JointLimits limits(lo, hi, v, a, j, e);
  const RobotModel robot = RobotModel::from_urdf_string(urdf, "pendulum", &limits);
  SimbodySimulator sim(robot, passive());
  JointVector q0(1);
  q0 << 0.19;
  JointState x0 = JointState::at_rest(q0);
  x0.qd << 0.4;  // moving towards the upper bound, fast enough to pass it
  sim.reset(x0, 0.0);
  for (int k = 0; k < 1500; ++k) sim.step(Command::none(), 1e-3);
  EXPECT_TRUE(has_event(sim, "position_limit", 0));
  EXPECT_TRUE(has_event(sim, "velocity_limit", 0));
  EXPECT_TRUE(has_event(sim, "acceleration_limit", 0));
  int n_position = 0;
  for (const auto& ev : sim.events()) n_position += ev.kind == "position_limit";
  EXPECT_EQ(n_position, 1);
}

// An unstable discrete controller (huge stiffness on a light link, no torque limits) makes the
// motion diverge: reported as an event, the simulator stops instead of throwing or making NaNs.
TEST(SimbodyEvents, DivergenceIsReportedNotThrown) {
  const std::string urdf =
      "<robot name=\"light\"><link name=\"base\"/>" + link_xml("tip", 0.1, 0.05, 1e-4) +
      joint_xml("pin", "base", "tip", 0.0,
                "<limit lower=\"-3\" upper=\"3\" velocity=\"2\" effort=\"1e9\"/>") +
      "</robot>";
  const RobotModel robot = RobotModel::from_urdf_string(urdf, "light");
  SimbodyOptions o;
  o.mode = CommandMode::kPosition;
  o.kp = JointVector::Constant(1, 1e4);
  o.kd = JointVector::Constant(1, 5.0);
  o.torque_rate_limit_nm_per_s = 0;
  SimbodySimulator sim(robot, o);
  sim.reset(JointState::at_rest(JointVector::Zero(1)), 0.0);
  JointVector target(1);
  target << 0.1;
  for (int k = 0; k < 2000; ++k) ASSERT_NO_THROW(sim.step(Command::hold(target), 1e-3));
  EXPECT_TRUE(sim.diverged());
  EXPECT_TRUE(has_event(sim, "divergence", 0)) << sim.divergence_reason();
  EXPECT_TRUE(sim.state().q.allFinite());
  EXPECT_NEAR(sim.time_s(), 2.0, 1e-9);
}

// ---------------------------------------------------------------------------- bad input

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

void expect_error(const std::string& message, const std::string& pattern) {
  EXPECT_TRUE(std::regex_search(message, std::regex(pattern))) << message;
}

TEST(SimbodyBadInput, MovingLinkWithoutInertialIsNamed) {
  const std::string urdf = "<robot name=\"r\"><link name=\"base\"/><link name=\"bare_link\"/>" +
                           joint_xml("pin", "base", "bare_link", 0.0) + "</robot>";
  const RobotModel robot = RobotModel::from_urdf_string(urdf, "r");
  EXPECT_THROW(SimbodySimulator(robot, passive()), ConfigError);
  expect_error(error_of([&] { SimbodySimulator s(robot, passive()); }),
               "link 'bare_link'.*no <inertial>");
}

TEST(SimbodyBadInput, ZeroAndNegativeMassesAreNamed) {
  const std::string zero = "<robot name=\"r\"><link name=\"base\"/>" +
                           link_xml("massless", 0.0, 0.1, 0.0) +
                           joint_xml("pin", "base", "massless", 0.0) + "</robot>";
  const RobotModel robot = RobotModel::from_urdf_string(zero, "r");
  EXPECT_THROW(SimbodySimulator(robot, passive()), ConfigError);
  expect_error(error_of([&] { SimbodySimulator s(robot, passive()); }), "link 'massless'.*mass 0");
  const std::string negative = "<robot name=\"r\"><link name=\"base\"/>" +
                               link_xml("heavy", -1.0, 0.1, 0.01) +
                               joint_xml("pin", "base", "heavy", 0.0) + "</robot>";
  // Rejected by the URDF loader already, or by the simulator: either way the link is named.
  expect_error(error_of([&] {
                 const RobotModel r = RobotModel::from_urdf_string(negative, "r");
                 SimbodySimulator s(r, passive());
               }),
               "heavy.*(negative|mass)|(negative|mass).*heavy");
}

TEST(SimbodyBadInput, NonPhysicalInertiaIsNamed) {
  const std::string urdf =
      "<robot name=\"r\"><link name=\"base\"/><link name=\"odd\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.5\" ixy=\"0\" ixz=\"0\" "
      "iyz=\"0\"/></inertial></link>" +
      joint_xml("pin", "base", "odd", 0.0) + "</robot>";
  const RobotModel robot = RobotModel::from_urdf_string(urdf, "r");
  expect_error(error_of([&] { SimbodySimulator s(robot, passive()); }), "link 'odd'.*triangle");
}

TEST(SimbodyBadInput, CommandModeAndGainErrorsNameTheParameter) {
  const RobotModel robot = panda();
  expect_error(error_of([&] { params("{command_mode: telepathy}"); }), "command_mode");
  EXPECT_NO_THROW(simbody_options(params("{command_mode: torque}"), robot));
  expect_error(error_of([&] { simbody_options(params("{kp_nm_per_rad: [1, 2, 3]}"), robot); }),
               "kp_nm_per_rad.*needs 7 entries.*got 3");
  expect_error(error_of([&] { simbody_options(params("{kd_nm_s_per_rad: [1, 2]}"), robot); }),
               "kd_nm_s_per_rad.*needs 7 entries");
  expect_error(error_of([&] { simbody_options(params("{damping_nm_s_per_rad: [1, 2]}"), robot); }),
               "damping_nm_s_per_rad.*needs 7 entries");
  expect_error(error_of([&] { params("{integrator: rk4}"); }), "integrator");
  // The defaults are valid for the Panda, and a 1-entry vector applies to every joint.
  const SimbodyOptions o = simbody_options(params("{kd_nm_s_per_rad: [7]}"), robot);
  EXPECT_EQ(o.kd, JointVector::Constant(7, 7.0));
  EXPECT_EQ(o.kp[6], 50.0);
  // Passive mode ignores the gains, so the Panda defaults do not bother a 1-dof robot.
  const std::string urdf = "<robot name=\"p\"><link name=\"base\"/>" +
                           link_xml("bob", 1.0, 0.5, 0.01) + joint_xml("pin", "base", "bob", 0.0) +
                           "</robot>";
  const RobotModel pendulum = RobotModel::from_urdf_string(urdf, "p");
  EXPECT_NO_THROW(simbody_options(params("{command_mode: passive}"), pendulum));
  expect_error(error_of([&] { simbody_options(params("{command_mode: position}"), pendulum); }),
               "kp_nm_per_rad.*needs 1 entries");
}

// Torque mode is a pass-through: replaying the torques a computed-torque run applied reproduces
// that run (same integrator, same torques; they already respect the effort and rate limits, so
// the pass-through changes nothing), and the gravity torque alone holds the arm.
TEST(SimbodyTorqueMode, ReplayingAppliedTorquesReproducesTheMotion) {
  const RobotModel robot = panda();
  const SineTask task;
  const double dt = 1e-3;
  SimbodySimulator reference(robot, panda_defaults(robot, "position_velocity_acceleration"));
  SimbodySimulator replay(robot, panda_defaults(robot, "torque"));
  // From rest: before t0 each mode assumes its own holding torque (pva: ID at x0, torque mode:
  // gravity), which only coincide at rest, and the first step's rate limit starts from it.
  reference.reset(JointState::at_rest(task.q0), 0.0);
  replay.reset(JointState::at_rest(task.q0), 0.0);
  double worst = 0, moved = 0;
  for (int k = 0; k < 1000; ++k) {
    reference.step(task.at((k + 1) * dt), dt);
    Command torque;
    torque.torque_Nm = reference.applied_torque();
    replay.step(torque, dt);
    worst = std::max(worst, (replay.state().q - reference.state().q).cwiseAbs().maxCoeff());
    moved = std::max(moved, (reference.state().q - task.q0).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 0.1);
  EXPECT_LT(worst, 1e-9);
  EXPECT_FALSE(replay.diverged());
  EXPECT_EQ(replay.applied_torque(), reference.applied_torque());
}

TEST(SimbodyTorqueMode, GravityTorqueHoldsAndAMissingTorqueIsAClearError) {
  const RobotModel robot = panda();
  JointVector q0(7);
  q0 << 0.3, -0.5, 0.2, -2.0, 0.1, 1.8, -0.4;
  // The holding torque of position mode at rest with zero error is the gravity torque.
  SimbodySimulator position(robot, panda_defaults(robot, "position"));
  position.reset(JointState::at_rest(q0), 0.0);
  position.step(Command::hold(q0), 1e-3);
  const JointVector gravity = position.applied_torque();
  SimbodySimulator sim(robot, panda_defaults(robot, "torque"));
  sim.reset(JointState::at_rest(q0), 0.0);
  Command c;
  c.torque_Nm = gravity;
  for (int k = 0; k < 1000; ++k) sim.step(c, 1e-3);
  EXPECT_LT((sim.state().q - q0).cwiseAbs().maxCoeff(), 1e-4);
  // Without gravity compensation the arm falls: the torque is really what moves it.
  SimbodySimulator fall(robot, panda_defaults(robot, "torque"));
  fall.reset(JointState::at_rest(q0), 0.0);
  c.torque_Nm = JointVector::Zero(7);
  for (int k = 0; k < 200; ++k) fall.step(c, 1e-3);
  EXPECT_GT((fall.state().q - q0).cwiseAbs().maxCoeff(), 1e-2);
  // A controller that sends no torque in torque mode: PluginError naming the mode.
  const Command none = Command::hold(q0);
  expect_error(error_of([&] { sim.step(none, 1e-3); }), "command_mode 'torque'.*torque_Nm.*sent 0");
  EXPECT_THROW(sim.step(none, 1e-3), PluginError);
}

}  // namespace
}  // namespace recede::sim
