// Moving obstacles in the scene (parsing, interpolation, errors), the online loop's brake and its
// time-indexed safety check.
#include "../src/online.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/controller.hpp>
#include <recede/error.hpp>
#include <recede/joint_limits.hpp>
#include <recede/planner.hpp>
#include <recede/scene.hpp>
#include <recede/simulator.hpp>
#include <recede/trajectory.hpp>
#include <recede/triple_integrator.hpp>

namespace recede {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::vector<Obstacle> parse(const std::string& yaml) {
  return parse_obstacles(parse_yaml(yaml, "<test>"));
}

TEST(MovingObstacles, ConstantVelocityAndWaypoints) {
  const auto obs = parse(R"(
- {name: a, type: box, size: [0.1, 0.1, 0.1], position: [1, 0, 0], velocity_m_s: [0, 0.5, 0]}
- name: b
  type: sphere
  radius: 0.1
  cyclic: true
  waypoints:
    - {t_s: 0, position: [0, 0, 0]}
    - {t_s: 2, position: [2, 0, 0], orientation_xyzw: [0, 0, 0.7071067811865476, 0.7071067811865476]}
    - {t_s: 4, position: [0, 0, 0]}
)");
  ASSERT_EQ(obs.size(), 2u);
  const Scene scene(obs);
  EXPECT_TRUE(scene.dynamic());
  EXPECT_NEAR((obs[0].pose_at(2.0).p - Eigen::Vector3d(1, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((obs[1].pose_at(1.0).p - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  // Half-way in time: half the 90-degree rotation about z.
  const Eigen::Matrix3d R = obs[1].pose_at(1.0).R;
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), M_PI / 4, 1e-9);
  // Cyclic with period 4 s.
  EXPECT_NEAR((obs[1].pose_at(5.0).p - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((obs[1].pose_at(-1.0).p - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(obs[0].max_speed_m_s(), 0.5, 1e-12);
  EXPECT_GE(obs[1].max_speed_m_s(), 1.0);  // 2 m in 2 s, plus the rotation at 0.1 m radius
  EXPECT_FALSE(Scene({obs[0]}).dynamic() == false);
  Obstacle still = obs[0];
  still.motion = {};
  EXPECT_FALSE(Scene({still}).dynamic());
}

TEST(MovingObstacles, BadTrajectoriesNameTheLine) {
  try {
    parse(R"(
- name: a
  type: box
  size: [0.1, 0.1, 0.1]
  waypoints:
    - {t_s: 0, position: [0, 0, 0]}
    - {t_s: 1, position: [1, 0, 0]}
    - {t_s: 1, position: [2, 0, 0]}
)");
    FAIL() << "non-increasing time stamps accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("strictly increasing"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("<test>:8"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse("- {type: box, size: [1, 1, 1], waypoints: []}"), ConfigError);
  EXPECT_THROW(parse("- {type: box, size: [1, 1, 1], velocity_m_s: [1, 0]}"), ConfigError);
  EXPECT_THROW(parse("- {type: box, size: [1, 1, 1], cyclic: true, waypoints: [{t_s: 0}, "
                     "{t_s: 1, position: [1, 0, 0]}]}"),
               ConfigError);  // cyclic but not closed
  EXPECT_THROW(parse("- {type: box, size: [1, 1, 1], velocity_m_s: [1, 0, 0], waypoints: "
                     "[{t_s: 0}]}"),
               ConfigError);
}

// The brake brings any state within the limits to rest, never exceeding jerk or acceleration.
TEST(OnlineBrake, StopsFromAnyStateWithinLimits) {
  const int n = 7;
  JointVector lo = JointVector::Constant(n, -3), hi = JointVector::Constant(n, 3);
  JointVector v(n), a(n), j(n);
  v << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61;
  a << 15, 7.5, 10, 12.5, 15, 20, 20;
  j << 7500, 3750, 5000, 6250, 7500, 10000, 10000;
  const JointLimits limits(lo, hi, v, a, j);
  std::mt19937 rng(5);
  const double dt = 1e-3;
  for (int trial = 0; trial < 200; ++trial) {
    JointState x = JointState::at_rest(JointVector::Zero(n));
    for (int k = 0; k < n; ++k) {
      x.qd[k] = std::uniform_real_distribution<double>(-v[k], v[k])(rng);
      x.qdd[k] = std::uniform_real_distribution<double>(-a[k], a[k])(rng);
    }
    Command cmd;
    int steps = 0;
    for (; steps < 2000; ++steps) {
      if (x.qd.cwiseAbs().maxCoeff() < 1e-9 && x.qdd.cwiseAbs().maxCoeff() < 1e-7) break;
      online::brake_command(x, limits, dt, cmd);
      for (int k = 0; k < n; ++k) {
        ASSERT_LE(std::abs(cmd.jerk_begin[k]), j[k] * (1 + 1e-12)) << "trial " << trial;
        const double jj = cmd.jerk_begin[k];
        x.q[k] += x.qd[k] * dt + 0.5 * x.qdd[k] * dt * dt + jj * dt * dt * dt / 6;
        x.qd[k] += x.qdd[k] * dt + 0.5 * jj * dt * dt;
        x.qdd[k] += jj * dt;
        ASSERT_LE(std::abs(x.qdd[k]), a[k] * (1 + 1e-9)) << "trial " << trial;
      }
    }
    // Time-optimal stops from these states take < 0.5 s; allow a margin.
    EXPECT_LT(steps, 800) << "trial " << trial << " did not stop";
  }
}

// A point robot at (q[0], q[1], 0) and spherical obstacles of radius 0.1 m at their poses.
class PointChecker final : public CollisionChecker, public MovingObstacles {
 public:
  explicit PointChecker(std::size_t obstacles) : poses_(obstacles) {}
  bool do_in_collision(const JointVector& q) override {
    for (const Pose& p : poses_)
      if ((p.p - Eigen::Vector3d(q[0], q[1], 0)).norm() < 0.1) return true;
    return false;
  }
  DistanceResult do_distance(const JointVector& q) override {
    DistanceResult d;
    d.distance_m = 1e9;
    for (const Pose& p : poses_)
      d.distance_m = std::min(d.distance_m, (p.p - Eigen::Vector3d(q[0], q[1], 0)).norm() - 0.1);
    return d;
  }
  std::unique_ptr<CollisionChecker> clone() const override {
    auto c = std::make_unique<PointChecker>(poses_.size());
    c->poses_ = poses_;
    return c;
  }
  std::string body_name(int) const override { return "point"; }
  void set_obstacle_poses(const std::vector<Pose>& X_WO) override { poses_ = X_WO; }

 private:
  std::vector<Pose> poses_;
};

// The point moves along y from (0, y0) at 1 m/s; the obstacle along x from (-1, 0) at 1 m/s,
// crossing the point's line at t = 1 s.
std::vector<online::TimedConfig> crossing_motion(double y0, double t_end) {
  online::TimedMotion m(0.01);
  for (double t = 0; t <= t_end + 1e-9; t += 1e-3) {
    JointVector q(2);
    q << 0.0, y0 + t;
    m.add(t, q);
  }
  return m.samples();
}

const Scene& crossing_scene() {
  static const Scene scene(parse(
      "- {name: o, type: sphere, radius: 0.1, position: [-1, 0, 0], velocity_m_s: [1, 0, 0]}"));
  return scene;
}

TEST(OnlineTimedCheck, AcceptsAPathTheObstacleCrossesAfterTheArmPassed) {
  const PointChecker base(1);
  online::TimedChecker timed(base, crossing_scene(), 0.01, 0.0);
  // The point passes y = 0 at t = 0.5 s (obstacle still at x = -0.5) and is at y = 0.5 when
  // the obstacle crosses x = 0: clear at the times the arm is there.
  const auto motion = crossing_motion(-0.5, 1.5);
  EXPECT_FALSE(std::isfinite(timed.first_hit(motion, 0.0, 2.0)));
  // The swept (not time-indexed) check over the same window rejects the path.
  online::SweptChecker swept(base, crossing_scene(), 0.01);
  swept.set_window(0.0, 2.0);
  JointVector a(2), b(2);
  a << 0.0, -0.5;
  b << 0.0, 1.0;
  EXPECT_FALSE(swept.motion_valid(a, b, 0.01));
  // Thinned to the resolution: consecutive samples at most 0.01 apart.
  for (std::size_t i = 1; i < motion.size(); ++i)
    EXPECT_LE((motion[i].q - motion[i - 1].q).cwiseAbs().maxCoeff(), 0.01 + 1e-12);
}

TEST(OnlineTimedCheck, RejectsAMeetingAndReportsWhen) {
  const PointChecker base(1);
  online::TimedChecker timed(base, crossing_scene(), 0.01, 0.0);
  // The point reaches y = 0 at t = 1 s, when the obstacle is at x = 0: contact from about
  // t = 1 - 0.1 / sqrt(2) s (centres 0.1 m apart).
  const double hit = timed.first_hit(crossing_motion(-1.0, 2.0), 0.0, 2.0);
  ASSERT_TRUE(std::isfinite(hit));
  EXPECT_NEAR(hit, 1.0 - 0.1 / std::sqrt(2.0), 0.02);
  // Checked only from t = 1.2 s on (the meeting is over): clear.
  EXPECT_FALSE(std::isfinite(timed.first_hit(crossing_motion(-1.0, 2.0), 1.2, 2.0)));
  // Holding still on the obstacle's line: hit when it arrives (x = -0.1 at t = 0.9 s).
  JointVector q(2);
  q << 0.0, 0.0;
  const double hold = timed.first_hit({{0.0, q}}, 0.0, 3.0);
  EXPECT_NEAR(hold, 0.9, 0.02);
  EXPECT_FALSE(std::isfinite(timed.first_hit({{0.0, q}}, 0.0, 0.85)));  // not yet within 0.85 s
}

TEST(OnlineTimedCheck, TimingMarginGrowsWithTimeAhead) {
  const PointChecker base(1);
  // The point is at (0, 0) from t = 0.6 s to 0.7 s only, the obstacle arrives at t = 0.9 s.
  std::vector<online::TimedConfig> m;
  JointVector far(2), on(2);
  far << 0.0, -1.0;
  on << 0.0, 0.0;
  m.push_back({0.0, far});
  m.push_back({0.55, far});
  m.push_back({0.6, on});
  m.push_back({0.7, on});
  m.push_back({0.75, far});
  online::TimedChecker exact(base, crossing_scene(), 0.01, 0.0);
  EXPECT_FALSE(std::isfinite(exact.first_hit(m, 0.0, 2.0)));
  // With 0.3 s of timing error per second ahead, the arm may be there until 0.675 + 0.2 s.
  online::TimedChecker margin(base, crossing_scene(), 0.01, 0.3);
  EXPECT_TRUE(std::isfinite(margin.first_hit(m, 0.0, 2.0)));
}

// ---------------------------------------------------------------------------------------------
// Replanning from the moving state, on a toy world: the point robot of PointChecker (q = x, y),
// a triple integrator, a controller that steers to the path's waypoints in turn (poles at -p,
// jerk clamped), a planner that goes straight or around one via point (instant: the budget is
// never the question here; the budget, 0.8 s, is far above the attempt's wall time). A sphere
// slides onto the straight path at y = 0.3 and stays.

class ToyTriple final : public Simulator {
 public:
  void reset(const JointState& x0, double t0_s) override { x_ = x0, t_ = t0_s; }
  void step(const Command& c, double dt_s) override {
    integrate_linear_jerk(x_, c.jerk_begin, c.jerk_end, dt_s);
    t_ += dt_s;
    jerk_ = c.jerk_end;
  }
  const JointState& state() const override { return x_; }
  double time_s() const override { return t_; }
  const std::vector<SimEvent>& events() const override { return events_; }
  JointVector applied_jerk() const override { return jerk_; }

 private:
  JointState x_;
  double t_ = 0;
  JointVector jerk_;
  std::vector<SimEvent> events_;
};

class WaypointController final : public Controller {
 public:
  void start(const ControlTask& task) override {
    if (task.path.size() < 2) throw TaskError("toy: a path needs two waypoints");
    path_ = task.path;
    jerk_max_ = task.limits->jerk();
    dt_ = task.control_period_s;
    i_ = 1;
  }
  ControlStatus step(double, const JointState& x, Command& out) noexcept override {
    if (i_ + 1 < path_.size() && (path_[i_] - x.q).norm() < 0.05) ++i_;
    const JointVector e = path_[i_] - x.q;
    const bool last = i_ + 1 == path_.size();
    JointVector jerk = kP * kP * kP * e - 3 * kP * kP * x.qd - 3 * kP * x.qdd;
    jerk = jerk.cwiseMax(-jerk_max_).cwiseMin(jerk_max_);
    out.jerk_begin = jerk;
    out.jerk_end = jerk;
    JointState r = x;
    integrate_linear_jerk(r, jerk, jerk, dt_);
    out.q_ref = r.q, out.qd_ref = r.qd, out.qdd_ref = r.qdd;
    if (last && e.norm() < 1e-4 && x.qd.norm() < 1e-3 && x.qdd.norm() < 1e-2)
      return ControlStatus::kFinished;
    return ControlStatus::kRunning;
  }

 private:
  static constexpr double kP = 2.5;
  Path path_;
  JointVector jerk_max_;
  double dt_ = 1e-3;
  std::size_t i_ = 1;
};

class ViaPlanner final : public Planner {
 public:
  int calls = 0;
  PlanResult plan(const PlanningProblem& p, const Termination&) override {
    ++calls;
    PlanResult r;
    if (p.checker->in_collision(p.start)) {
      r.status = PlanStatus::kInvalidStart;
      return r;
    }
    if (p.checker->motion_valid(p.start, p.goal, 0.005)) {
      r.status = PlanStatus::kSolved;
      r.path = {p.start, p.goal};
      return r;
    }
    for (const double vx : {0.6, -0.6}) {
      JointVector via(2);
      via << vx, 0.3;
      if (p.checker->motion_valid(p.start, via, 0.005) &&
          p.checker->motion_valid(via, p.goal, 0.005)) {
        r.status = PlanStatus::kSolved;
        r.path = {p.start, via, p.goal};
        return r;
      }
    }
    r.status = PlanStatus::kTimeout;
    return r;
  }
};

TEST(OnlineMovingReplan, HandsOverFromTheMovingStateContinuouslyAndReachesTheGoal) {
  const Scene scene(parse(R"(
- name: slider
  type: sphere
  radius: 0.1
  waypoints:
    - {t_s: 0.0, position: [1.5, 0.3, 0]}
    - {t_s: 0.8, position: [1.5, 0.3, 0]}
    - {t_s: 1.4, position: [0.0, 0.3, 0]}
)"));
  const int n = 2;
  const JointLimits limits(JointVector::Constant(n, -3), JointVector::Constant(n, 3),
                           JointVector::Constant(n, 2), JointVector::Constant(n, 10),
                           JointVector::Constant(n, 100));
  const PointChecker moving_base(1), empty(0);
  online::SweptChecker watch(moving_base, scene, 0.01);
  online::TimedChecker timed(moving_base, scene, 0.01, 0.05);
  PointChecker static_checker(0), exact_checker(0);
  online::CombinedChecker plan_checker(empty.clone(), watch);
  ViaPlanner planner;
  WaypointController controller, shadow;
  ToyTriple sim;
  online::LoopInput in;
  in.planner = &planner;
  in.controller = &controller;
  in.shadow = &shadow;
  in.simulator = &sim;
  in.plan_checker = &plan_checker;
  in.static_checker = &static_checker;
  in.exact_checker = &exact_checker;
  in.watch = &watch;
  in.timed = &timed;
  in.limits = &limits;
  in.start = JointVector::Zero(n);
  in.start << 0.0, -1.0;
  in.goal = JointVector::Zero(n);
  in.goal << 0.0, 1.0;
  in.control_period_s = 1e-3;
  in.max_steps = 15000;
  in.first_plan_budget_s = 1.0;
  in.settings.lookahead_s = 1.0;
  in.settings.replan_budget_s = 0.8;
  in.settings.retry_period_s = 0.2;
  sim.reset(JointState::at_rest(in.start), 0.0);
  Trajectory traj;
  const online::LoopResult r = online::run(in, traj);

  std::string log;
  for (const auto& e : r.events)
    log += std::to_string(e.t_s) + " " + e.kind + " " + e.detail + " | " + e.reason + "\n";
  ASSERT_EQ(r.status, ControlStatus::kFinished) << r.message << "\n" << log;
  EXPECT_NEAR((traj.back().q - in.goal).norm(), 0.0, 1e-3);
  // A replan from the moving state was accepted and taken over while moving.
  ASSERT_GE(r.replans_moving, 1) << log;
  ASSERT_GE(r.handovers_moving, 1) << log;
  const online::Event* handover = nullptr;
  for (const auto& e : r.events)
    if (e.kind == "handover" && e.ok) handover = &e;
  ASSERT_NE(handover, nullptr);
  EXPECT_EQ(handover->from_state, "moving");
  EXPECT_GT(handover->handover_speed_rad_s, 0.1);
  RecordProperty("handover_t_s", std::to_string(handover->t_s));
  RecordProperty("handover_speed_rad_s", std::to_string(handover->handover_speed_rad_s));
  // State-continuous: the new controller started from exactly the arm's state, and the executed
  // samples around t_h follow the triple integrator with the commanded jerk (no jump).
  EXPECT_LE(handover->handover_jump, 1e-9);
  const auto kh = static_cast<std::size_t>(std::lround(handover->t_s / in.control_period_s));
  ASSERT_LT(kh + 5, traj.size());
  ASSERT_NEAR(traj[kh].t_s, handover->t_s, 1e-9);
  for (std::size_t k = kh - 5; k < kh + 5; ++k) {
    JointState x{traj[k].q, traj[k].qd, traj[k].qdd};
    integrate_linear_jerk(x, traj[k].jerk, traj[k].jerk, in.control_period_s);
    EXPECT_LE((x.q - traj[k + 1].q).cwiseAbs().maxCoeff(), 1e-12) << k;
    EXPECT_LE((x.qd - traj[k + 1].qd).cwiseAbs().maxCoeff(), 1e-12) << k;
    EXPECT_LE((x.qdd - traj[k + 1].qdd).cwiseAbs().maxCoeff(), 1e-12) << k;
    EXPECT_LE(traj[k].jerk.cwiseAbs().maxCoeff(), 100 * (1 + 1e-12)) << k;
  }
  // Independent check: every executed sample against the sphere where it was at that time.
  double clearance = kInfinity;
  for (const auto& s : traj) {
    const Eigen::Vector3d p = scene.poses_at(s.t_s).front().p;
    clearance = std::min(clearance, (p - Eigen::Vector3d(s.q[0], s.q[1], 0)).norm() - 0.1);
  }
  EXPECT_GT(clearance, 0.0);
  // The moving replan went through the planner (the straight line is blocked for good).
  EXPECT_GE(planner.calls, 2);
}

}  // namespace
}  // namespace recede
