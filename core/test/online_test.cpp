// Moving obstacles in the scene (parsing, interpolation, errors) and the online loop's brake.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/joint_limits.hpp>
#include <recede/scene.hpp>

#include "../src/online.hpp"

namespace recede {
namespace {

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

}  // namespace
}  // namespace recede
