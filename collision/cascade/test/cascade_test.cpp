// collision: cascade — through the registry (spheres fast, fcl exact) on the Panda reference
// meshes in MotionBenchMaker scenes: verdicts equal fcl's, errors name the parameter.
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <recede/collision.hpp>
#include <recede/error.hpp>
#include <recede/mbm/problem.hpp>
#include <recede/robot_model.hpp>

#include "planner_test_support.hpp"

namespace recede::collision {
namespace {

namespace fs = std::filesystem;
namespace pt = recede::planners::testing;

const std::string kModel =
    std::string(RECEDE_SOURCE_DIR) + "/collision/spheres/models/panda_reference_spheres.yaml";

fs::path mbm_file(const std::string& family, int index) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%04d.yaml", family.c_str(), index);
  return fs::path(RECEDE_DATA_DIR) / "mbm" / family / name;
}

std::string cascade_params() { return "fast_params: {model: " + kModel + "}"; }

class CascadeTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    pt::scan_plugins();
  }
};

JointVector random_q(const RobotModel& robot, std::mt19937_64& rng) {
  const JointVector& lo = robot.limits().lower();
  const JointVector& hi = robot.limits().upper();
  JointVector q(lo.size());
  for (int i = 0; i < q.size(); ++i)
    q[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
  return q;
}

// The cascade is exact when the fast model is conservative: its verdicts equal fcl's on the
// meshes, and it accepts configurations the sphere model alone rejects.
TEST_P(CascadeTest, VerdictsEqualTheExactBackend) {
  const fs::path file = mbm_file(GetParam(), 1);
  ASSERT_TRUE(fs::exists(file)) << "missing test data " << file;
  const RobotModel robot = pt::panda();
  const mbm::Problem problem = mbm::load_problem(file);
  const Scene scene = mbm::problem_scene(problem);
  pt::TestContext ctx(robot, scene);
  auto cascade = ctx.make_collision("cascade", pt::yaml(cascade_params()));
  auto exact = ctx.make_collision("fcl", pt::yaml(""));
  auto fast = ctx.make_collision("spheres", pt::yaml("model: " + kModel));
  std::mt19937_64 rng(11);
  int hits = 0, fast_only = 0, n = 0;
  // Random configurations, plus some near the start and goal (where MBM obstacles are close).
  const JointVector start = mbm::to_robot_order(problem, problem.start, robot);
  const JointVector goal = mbm::to_robot_order(problem, problem.goal, robot);
  std::normal_distribution<double> jitter(0.0, 0.05);
  for (int i = 0; i < 900; ++i, ++n) {
    JointVector q;
    if (i < 600) {
      q = random_q(robot, rng);
    } else {
      q = i % 2 == 0 ? start : goal;
      for (int j = 0; j < q.size(); ++j) q[j] += jitter(rng);
    }
    const bool want = exact->in_collision(q);
    ASSERT_EQ(cascade->in_collision(q), want) << "configuration " << i;
    hits += want ? 1 : 0;
    fast_only += (!want && fast->in_collision(q)) ? 1 : 0;
  }
  EXPECT_EQ(cascade->in_collision(start), exact->in_collision(start));
  EXPECT_EQ(cascade->in_collision(goal), exact->in_collision(goal));
  std::printf(
      "[cascade] %s_0001: %d configurations, %d in collision (fcl), %d rejected by the "
      "sphere model only (the cascade accepts them)\n",
      GetParam().c_str(), n, hits, fast_only);
  EXPECT_GT(hits, 0);       // the comparison means something
  EXPECT_GT(fast_only, 0);  // and the cascade is not just the sphere model
  // Motion checks: same verdict as fcl's own motion_valid (same samples at 0.01 rad).
  int invalid = 0;
  for (int i = 0; i < 60; ++i) {
    const JointVector q0 = i % 2 == 0 ? goal : random_q(robot, rng);
    JointVector q1 = q0;
    for (int j = 0; j < q1.size(); ++j) q1[j] += 4 * jitter(rng);
    const bool want = exact->motion_valid(q0, q1, 0.01);
    ASSERT_EQ(cascade->motion_valid(q0, q1, 0.01), want) << "edge " << i;
    invalid += want ? 0 : 1;
  }
  EXPECT_GT(invalid, 0);
}

INSTANTIATE_TEST_SUITE_P(Mbm, CascadeTest,
                         ::testing::Values(std::string("table_bars"),
                                           std::string("bookshelf_small")));

TEST(Cascade, CloneAndDistanceFollowTheExactBackend) {
  pt::scan_plugins();
  const fs::path file = mbm_file("box", 1);
  ASSERT_TRUE(fs::exists(file)) << "missing test data " << file;
  const RobotModel robot = pt::panda();
  const mbm::Problem problem = mbm::load_problem(file);
  const Scene scene = mbm::problem_scene(problem);
  pt::TestContext ctx(robot, scene);
  auto cascade = ctx.make_collision("cascade", pt::yaml(cascade_params()));
  auto exact = ctx.make_collision("fcl", pt::yaml(""));
  std::mt19937_64 rng(5);
  std::vector<JointVector> qs;
  std::vector<char> verdicts;
  for (int i = 0; i < 100; ++i) {
    qs.push_back(random_q(robot, rng));
    verdicts.push_back(cascade->in_collision(qs.back()));
    if (i < 10) {
      EXPECT_DOUBLE_EQ(cascade->distance(qs.back()).distance_m,
                       exact->distance(qs.back()).distance_m);
    }
  }
  auto copy = cascade.adopt(cascade->clone());
  cascade = PluginPtr<CollisionChecker>();  // the clone must not depend on the original
  for (std::size_t i = 0; i < qs.size(); ++i) EXPECT_EQ(copy->in_collision(qs[i]), verdicts[i]);
  EXPECT_EQ(copy->body_name(0), exact->body_name(0));
}

/// Creating the cascade with `text` throws a recede::Error whose message names every word.
void expect_error(const std::string& text, const std::vector<std::string>& words) {
  const RobotModel robot = pt::panda();
  const Scene scene;
  pt::TestContext ctx(robot, scene);
  try {
    (void)ctx.make_collision("cascade", pt::yaml(text));
    ADD_FAILURE() << "no error for: " << text;
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const auto& w : words) EXPECT_NE(what.find(w), std::string::npos) << w << " in: " << what;
  }
}

TEST(Cascade, BadParametersNameThePluginAndParameter) {
  pt::scan_plugins();
  expect_error("fast: no_such_backend\nfast_params: {}", {"cascade", "fast", "no_such_backend"});
  expect_error(cascade_params() + "\nexact: no_such_exact", {"cascade", "exact", "no_such_exact"});
  expect_error("fast: cascade\nfast_params: {}", {"cascade", "fast", "nest"});
  expect_error("fast_params: {model: /no/such/model.yaml}", {"cascade", "fast_params", "spheres"});
  expect_error("fast_params: [1, 2]", {"cascade", "fast_params"});
  expect_error(cascade_params() + "\nexact_params: {no_such_key: 1}",
               {"cascade", "exact_params", "no_such_key"});
  expect_error("exact: fcl", {"cascade", "fast_params"});  // required
}

}  // namespace
}  // namespace recede::collision
