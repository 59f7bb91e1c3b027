#include "fcl_backend.hpp"

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace recede::collision {
namespace {

JointVector q1(double v) {
  JointVector q(1);
  q[0] = v;
  return q;
}

Obstacle box(const std::string& name, Eigen::Vector3d center, Eigen::Vector3d size) {
  Obstacle o;
  o.name = name;
  o.shape.type = ShapeType::kBox;
  o.shape.size = size;
  o.X_WO.p = center;
  return o;
}

// A 0.2 m cube sliding along x (prismatic joint), against a 0.2 m cube centred at x = 1.
TEST(Fcl, TwoBoxesHandComputed) {
  const RobotModel robot = RobotModel::from_urdf_string(
      "<robot name='slider'><link name='base'/>"
      "<link name='cube'><collision><geometry><box size='0.2 0.2 "
      "0.2'/></geometry></collision></link>"
      "<joint name='x' type='prismatic'><parent link='base'/><child link='cube'/><axis xyz='1 0 "
      "0'/>"
      "<limit lower='-2' upper='2' velocity='1' effort='1'/></joint></robot>",
      "<slider>");
  const Scene scene({box("wall", {1.0, 0, 0}, {0.2, 0.2, 0.2})});
  FclChecker c(robot, scene, {});
  EXPECT_FALSE(c.in_collision(q1(0.0)));
  EXPECT_FALSE(c.in_collision(q1(0.79)));  // faces 0.01 m apart
  EXPECT_TRUE(c.in_collision(q1(0.81)));
  EXPECT_TRUE(c.in_collision(q1(1.0)));
  EXPECT_FALSE(c.in_collision(q1(1.21)));
  EXPECT_NEAR(c.distance(q1(0.5)).distance_m, 0.3, 1e-6);
  EXPECT_EQ(c.body_name(c.distance(q1(0.5)).body_b), "obstacle:wall");
  EXPECT_LT(c.distance(q1(0.95)).distance_m, 0.0);
  // Motion check: the sweep through the wall collides although both ends are free.
  EXPECT_FALSE(c.motion_valid(q1(0.0), q1(1.5), 0.01));
  EXPECT_TRUE(c.motion_valid(q1(-1.0), q1(0.7), 0.01));
  // Padding: 0.05 m inflation makes 0.79 collide.
  FclOptions padded;
  padded.padding_m = 0.05;
  EXPECT_TRUE(FclChecker(robot, scene, padded).in_collision(q1(0.79)));
  // A clone answers the same.
  auto clone = c.clone();
  EXPECT_TRUE(clone->in_collision(q1(0.9)));
  EXPECT_FALSE(clone->in_collision(q1(0.5)));
}

// A 1 m bar rotating about z touches a sphere (r = 0.1) centred on the y axis at 0.8 m.
TEST(Fcl, LinkTouchingABox) {
  const RobotModel robot = RobotModel::from_urdf_string(
      "<robot name='bar'><link name='base'/>"
      "<link name='bar'><collision><origin xyz='0.5 0 0'/><geometry><box size='1 0.1 "
      "0.1'/></geometry></collision></link>"
      "<joint name='z' type='revolute'><parent link='base'/><child link='bar'/><axis xyz='0 0 1'/>"
      "<limit lower='-3.14' upper='3.14' velocity='1' effort='1'/></joint></robot>",
      "<bar>");
  Obstacle ball;
  ball.name = "ball";
  ball.shape.type = ShapeType::kSphere;
  ball.shape.radius = 0.1;
  ball.X_WO.p = {0, 0.8, 0};
  FclChecker c(robot, Scene({ball}), {});
  EXPECT_FALSE(c.in_collision(q1(0.0)));
  EXPECT_TRUE(c.in_collision(q1(M_PI / 2)));
  EXPECT_NEAR(c.distance(q1(0.0)).distance_m, 0.65, 1e-6);
  // The bar's edge at angle t is at distance 0.8 sin(pi/2 - t) ... find the touching angle by
  // bisection on the hand-derived condition: the sphere centre's distance to the bar's long side
  // (0.8 cos t - 0.05) equals the radius 0.1 -> cos t = 0.15 / 0.8.
  const double touch = std::acos(0.15 / 0.8);
  EXPECT_FALSE(c.in_collision(q1(touch - 0.01)));
  EXPECT_TRUE(c.in_collision(q1(touch + 0.01)));
}

// Link 3 folds back over link 1 (not adjacent) -> self-collision, unless the pair is allowed.
TEST(Fcl, SelfCollisionPairs) {
  const std::string urdf =
      "<robot name='fold'><link name='l1'><collision><origin xyz='0.5 0 0'/><geometry><box size='1 "
      "0.1 0.1'/>"
      "</geometry></collision></link>"
      "<link name='l2'><collision><origin xyz='0.25 0 0'/><geometry><box size='0.5 0.1 "
      "0.1'/></geometry></collision></link>"
      "<link name='l3'><collision><origin xyz='0.5 0 0'/><geometry><box size='1 0.1 "
      "0.1'/></geometry></collision></link>"
      "<joint name='j2' type='revolute'><origin xyz='1 0 0'/><parent link='l1'/><child "
      "link='l2'/><axis xyz='0 0 1'/>"
      "<limit lower='-3.2' upper='3.2' velocity='1' effort='1'/></joint>"
      "<joint name='j3' type='revolute'><origin xyz='0.5 0 0'/><parent link='l2'/><child "
      "link='l3'/><axis xyz='0 0 1'/>"
      "<limit lower='-3.2' upper='3.2' velocity='1' effort='1'/></joint></robot>";
  const RobotModel robot = RobotModel::from_urdf_string(urdf, "<fold>");
  FclChecker c(robot, Scene(), {});
  EXPECT_EQ(c.num_self_pairs(), 1);  // only l1-l3: the other pairs are adjacent
  JointVector q(2);
  q << 0.0, 0.0;
  EXPECT_FALSE(c.in_collision(q));
  q << M_PI, 0.0;  // l2 back along l1 (adjacent: allowed), l3 continues over l1
  EXPECT_TRUE(c.in_collision(q));
  q << M_PI / 2, M_PI / 2;  // l3 parallel to l1, 0.5 m away
  EXPECT_FALSE(c.in_collision(q));
  EXPECT_NEAR(c.distance(q).distance_m, 0.4, 1e-6);
  FclOptions no_self;
  no_self.self_collision = false;
  q << M_PI, 0.0;
  EXPECT_FALSE(FclChecker(robot, Scene(), no_self).in_collision(q));
}

TEST(Fcl, PandaPrimitivesAgainstABox) {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  const RobotModel robot = RobotModel::load(o);
  JointVector ready(7);
  ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  EXPECT_FALSE(FclChecker(robot, Scene(), {}).in_collision(ready))
      << "ready pose must be self-collision free";
  std::vector<Pose> X(static_cast<std::size_t>(robot.num_links()));
  robot.forward_kinematics(ready, X);
  const Eigen::Vector3d hand = X[static_cast<std::size_t>(robot.link_index("panda_hand"))].p;
  EXPECT_TRUE(
      FclChecker(robot, Scene({box("at_hand", hand, {0.05, 0.05, 0.05})}), {}).in_collision(ready));
  EXPECT_FALSE(
      FclChecker(robot, Scene({box("far", {2, 2, 2}, {0.1, 0.1, 0.1})}), {}).in_collision(ready));
}

// The GJK narrow phase (default) and FCL's own answer the same on the Panda among mixed primitives,
// except within 1 mm of contact (FCL's libccd tolerances); distances agree to FCL's accuracy.
TEST(Fcl, GjkNarrowPhaseAgreesWithFclsOnThePanda) {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  const RobotModel robot = RobotModel::load(o);
  std::vector<Obstacle> obstacles;
  for (int k = 0; k < 8; ++k) {
    Obstacle b = box("o" + std::to_string(k),
                     {0.5 * std::cos(0.8 * k), 0.5 * std::sin(0.8 * k), 0.1 * k}, {0.1, 0.3, 0.08});
    if (k % 3 == 1)
      b.shape.type = ShapeType::kCylinder, b.shape.radius = 0.07, b.shape.length = 0.25;
    if (k % 3 == 2) b.shape.type = ShapeType::kSphere, b.shape.radius = 0.09;
    b.X_WO.R = Eigen::AngleAxisd(0.4 * k, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    obstacles.push_back(b);
  }
  const Scene scene(obstacles);
  FclOptions gjk_options, fcl_options;
  gjk_options.padding_m = fcl_options.padding_m = 0.01;
  fcl_options.narrow_phase = FclOptions::NarrowPhase::kFcl;
  FclChecker gjk(robot, scene, gjk_options), ref(robot, scene, fcl_options);
  std::mt19937 rng(11);
  int compared = 0, hits = 0;
  for (int k = 0; k < 2000; ++k) {
    JointVector q(7);
    for (int j = 0; j < 7; ++j)
      q[j] = std::uniform_real_distribution<double>(robot.limits().lower()[j],
                                                    robot.limits().upper()[j])(rng);
    const double d = gjk.distance(q).distance_m;
    const double d_ref = ref.distance(q).distance_m;
    if (d_ref > 1e-3) {
      EXPECT_NEAR(d, d_ref, 2e-3) << "configuration " << k;
    }
    EXPECT_EQ(d < 0, gjk.in_collision(q)) << "configuration " << k;
    if (std::abs(d) < 1e-3) continue;
    ++compared;
    const bool hit = gjk.in_collision(q);
    hits += hit ? 1 : 0;
    EXPECT_EQ(hit, ref.in_collision(q)) << "configuration " << k << " distance " << d;
  }
  EXPECT_GT(compared, 1900);
  EXPECT_GT(hits, 100);
  EXPECT_LT(hits, compared - 100);
}

TEST(Fcl, ReferencePandaMeshes) {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_DATA_DIR) + "/panda_reference/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.package_paths = {std::string(RECEDE_DATA_DIR) + "/panda_reference"};
  const RobotModel robot = RobotModel::load(o);
  FclChecker c(robot, Scene({box("shelf", {0.8, 0, 0.2}, {0.6, 1.0, 0.1})}), {});
  JointVector ready(7);
  ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  EXPECT_FALSE(c.in_collision(ready));
  JointVector down = ready;
  down[1] = 1.7;  // shoulder pitched forward, arm stretched into the shelf
  down[3] = -0.1;
  EXPECT_TRUE(c.in_collision(down));
}

// max_step_m: between consecutive motion-check samples no robot point moves farther than the
// bound (checked on every link origin and every geometry's bounding-sphere centre by FK).
TEST(Fcl, MaxStepBoundsCartesianDisplacement) {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  const RobotModel robot = RobotModel::load(o);
  FclOptions opt;
  opt.max_step_m = 0.01;
  FclChecker c(robot, Scene(), opt);
  for (int j = 0; j < 7; ++j) EXPECT_GT(c.joint_reach_m()[j], 0.05) << j;
  EXPECT_GT(c.joint_reach_m()[0], c.joint_reach_m()[6]);  // the base joint reaches farthest
  std::mt19937_64 rng(3);
  std::vector<Pose> X0(static_cast<std::size_t>(robot.num_links())), X1 = X0;
  double worst = 0.0;
  for (int k = 0; k < 50; ++k) {
    JointVector q0(7), q1(7);
    for (int j = 0; j < 7; ++j) {
      std::uniform_real_distribution<double> u(robot.limits().lower()[j],
                                               robot.limits().upper()[j]);
      q0[j] = u(rng);
      q1[j] = q0[j] + 0.3 * (u(rng) - q0[j]);
    }
    const int n = c.motion_segments(q0, q1, 1.0);  // joint resolution inactive: Cartesian bound
    ASSERT_GE(n, 1);
    for (int i = 0; i < n; ++i) {
      robot.forward_kinematics(q0 + (q1 - q0) * (double(i) / n), X0);
      robot.forward_kinematics(q0 + (q1 - q0) * (double(i + 1) / n), X1);
      for (std::size_t l = 0; l < X0.size(); ++l) {
        worst = std::max(worst, (X1[l].p - X0[l].p).norm());
        for (const auto& g : robot.links()[l].collision)
          worst = std::max(worst, ((X1[l] * g.X_LG).p - (X0[l] * g.X_LG).p).norm());
      }
    }
  }
  EXPECT_LE(worst, 0.01);
  EXPECT_GT(worst, 0.001);  // the bound is conservative but not absurdly so
  // motion_valid uses those samples: a thin wall between two free poses is found.
  JointVector a(7), b(7);
  a << -1.2, 0, 0, -1.5, 0, 1.5, 0.785;
  b << 1.2, 0, 0, -1.5, 0, 1.5, 0.785;
  std::vector<Pose> X(static_cast<std::size_t>(robot.num_links()));
  JointVector mid = 0.5 * (a + b);
  robot.forward_kinematics(mid, X);
  const Eigen::Vector3d hand = X[static_cast<std::size_t>(robot.link_index("panda_hand"))].p;
  FclOptions no_self = opt;
  no_self.self_collision = false;
  FclChecker walled(robot, Scene({box("wall", hand, {0.3, 0.005, 0.02})}), no_self);
  ASSERT_FALSE(walled.in_collision(a));
  ASSERT_FALSE(walled.in_collision(b));
  EXPECT_FALSE(
      walled.motion_valid(a, b, 10.0));  // huge joint resolution: the Cartesian bound decides
}

}  // namespace
}  // namespace recede::collision
