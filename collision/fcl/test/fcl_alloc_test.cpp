// in_collision / distance / motion_valid allocate nothing after set-up (global operator new is
// counted) with the default GJK narrow phase, also when primitive pairs reach the narrow phase
// (obstacles around the arm, self-collision on, penetrating configurations for EPA). FCL 0.7's own
// primitive narrow phase (narrow_phase = kFcl) allocates per pair (libccd support objects): the
// last test documents that, so a regression of the default to FCL's path would show.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "count_new.hpp"  // this binary's global operator new counts
#include "fcl_backend.hpp"

using recede::test_support::g_counting;
using recede::test_support::g_new_calls;

namespace recede::collision {
namespace {

TEST(FclAlloc, QueriesDoNotAllocate) {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  const RobotModel robot = RobotModel::load(o);
  std::vector<Obstacle> obstacles;
  for (int k = 0; k < 10; ++k) {
    Obstacle b;
    b.name = "b" + std::to_string(k);
    b.shape.type = k % 2 ? ShapeType::kBox : ShapeType::kCylinder;
    b.shape.size = {0.2, 0.2, 0.2};
    b.shape.radius = 0.08;
    b.shape.length = 0.3;
    b.X_WO.p = {3.0 + 0.05 * k, -0.4 + 0.08 * k, 0.1 * k};  // beyond the arm's reach
    obstacles.push_back(b);
  }
  FclOptions options;
  options.self_collision = false;
  FclChecker c(robot, Scene(obstacles), options);
  JointVector a(7), b(7);
  a << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  b << 1.0, 0.3, 0.5, -1.5, 0.4, 2.0, 0.0;
  (void)c.in_collision(a);  // warm-up
  (void)c.motion_valid(a, b, 0.01);
  g_counting = true;
  const long before = g_new_calls.load();
  int hits = 0;
  for (int k = 0; k < 200; ++k) {
    const JointVector q = a + (b - a) * (k / 199.0);
    hits += c.in_collision(q) ? 1 : 0;
  }
  EXPECT_TRUE(c.motion_valid(a, b, 0.005));
  EXPECT_EQ(g_new_calls.load() - before, 0);
  EXPECT_EQ(hits, 0);
  EXPECT_GE(c.checks(), 400u);
}

Scene scene_around_the_arm() {
  std::vector<Obstacle> obstacles;
  for (int k = 0; k < 10; ++k) {
    Obstacle b;
    b.name = "b" + std::to_string(k);
    b.shape.type =
        k % 3 == 0 ? ShapeType::kBox : (k % 3 == 1 ? ShapeType::kCylinder : ShapeType::kSphere);
    b.shape.size = {0.15, 0.2, 0.1};
    b.shape.radius = 0.06;
    b.shape.length = 0.3;
    const double a = 0.628 * k;
    b.X_WO.p = {0.45 * std::cos(a), 0.45 * std::sin(a), 0.15 + 0.08 * k};
    obstacles.push_back(b);
  }
  return Scene(obstacles);
}

RobotModel panda() {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  return RobotModel::load(o);
}

TEST(FclAlloc, NarrowPhaseQueriesDoNotAllocate) {
  const RobotModel robot = panda();
  FclOptions options;
  options.padding_m = 0.01;  // padded obstacle pairs + unpadded self pairs
  FclChecker c(robot, scene_around_the_arm(), options);
  std::mt19937 rng(3);
  std::vector<JointVector> qs;
  for (int k = 0; k < 300; ++k) {
    JointVector q(7);
    for (int j = 0; j < 7; ++j) {
      std::uniform_real_distribution<double> u(robot.limits().lower()[j],
                                               robot.limits().upper()[j]);
      q[j] = u(rng);
    }
    qs.push_back(q);
  }
  (void)c.in_collision(qs[0]);  // warm-up
  (void)c.distance(qs[0]);
  g_counting = true;
  const long before = g_new_calls.load();
  int hits = 0, penetrating = 0, separated = 0;
  for (const auto& q : qs) {
    hits += c.in_collision(q) ? 1 : 0;
    const double d = c.distance(q).distance_m;
    (d < 0 ? penetrating : separated) += 1;
  }
  for (std::size_t k = 1; k < 40; ++k) (void)c.motion_valid(qs[k - 1], qs[k], 0.01);
  EXPECT_EQ(g_new_calls.load() - before, 0);
  EXPECT_GT(hits, 30);         // the narrow phase ran and found contacts ...
  EXPECT_GT(penetrating, 30);  // ... EPA ran ...
  EXPECT_GT(separated, 10);    // ... and GJK distances
}

TEST(FclAlloc, FclNarrowPhaseAllocatesWhichIsWhyItIsNotTheDefault) {
  const RobotModel robot = panda();
  FclOptions options;
  options.narrow_phase = FclOptions::NarrowPhase::kFcl;
  FclChecker c(robot, scene_around_the_arm(), options);
  JointVector q(7);
  q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  (void)c.distance(q);
  g_counting = true;
  const long before = g_new_calls.load();
  (void)c.distance(q);
  EXPECT_GT(g_new_calls.load() - before, 0);
}

}  // namespace
}  // namespace recede::collision
