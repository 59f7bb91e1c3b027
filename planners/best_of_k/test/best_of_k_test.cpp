// planner: best_of_k — through the registry, with rrt / ompl inner planners and the fcl backend.
#include <gtest/gtest.h>

#include <recede/error.hpp>
#include <recede/registry.hpp>

#include "path_tools.hpp"
#include "planner_test_support.hpp"

namespace recede::planners {
namespace {

using testing::q;

class BestOfKTest : public ::testing::Test {
 protected:
  void SetUp() override { testing::scan_plugins(); }
  testing::Setup s = testing::make_setup(testing::planar_arm(), testing::wall_scene());
  testing::TestContext ctx{s.robot, s.scene};
  PlanningProblem problem() { return s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}), 3); }
};

TEST_F(BestOfKTest, ReturnsTheCheapestCandidateAndRecordsAll) {
  auto planner = ctx.make_planner(
      "best_of_k",
      testing::yaml("inner: rrt\ninner_params: {shortcut_iterations: 5}\nk: 4\nthreads: 2"));
  const auto p = problem();
  const PlanResult r = planner->plan(p, Termination(20.0));
  testing::expect_solution(r, p, s.robot, s.scene);
  double min_cost = 1e300;
  for (int i = 0; i < 4; ++i) {
    const std::string key = "candidate_" + std::to_string(i) + "_";
    ASSERT_TRUE(r.stats.count(key + "cost")) << key;
    ASSERT_TRUE(r.stats.count(key + "time_s")) << key;
    EXPECT_EQ(r.stats.at(key + "cost_is_path_length"), 1.0);
    min_cost = std::min(min_cost, r.stats.at(key + "cost"));
  }
  EXPECT_DOUBLE_EQ(r.stats.at("best_cost"), min_cost);
  EXPECT_EQ(r.stats.at("scorer_is_path_length"), 1.0);
  EXPECT_NEAR(path_length(r.path), min_cost, 1e-9);
  // The candidates differ (different seeds), so choosing matters.
  EXPECT_NE(r.stats.at("candidate_0_cost"), r.stats.at("candidate_1_cost"));
}

TEST_F(BestOfKTest, DeterministicRegardlessOfThreads) {
  const auto p = problem();
  auto a = ctx.make_planner("best_of_k", testing::yaml("k: 3\nthreads: 3"));
  auto b = ctx.make_planner("best_of_k", testing::yaml("k: 3\nthreads: 1"));
  const PlanResult ra = a->plan(p, Termination(20.0));
  const PlanResult rb = b->plan(p, Termination(20.0));
  ASSERT_EQ(ra.status, PlanStatus::kSolved);
  EXPECT_EQ(ra.path, rb.path);
  EXPECT_EQ(ra.stats.at("best_candidate"), rb.stats.at("best_candidate"));
}

TEST_F(BestOfKTest, OmplInnerInParallel) {
  auto planner =
      ctx.make_planner("best_of_k", testing::yaml("inner: ompl.RRTConnect\nk: 3\nthreads: 3"));
  const auto p = problem();
  const PlanResult r = planner->plan(p, Termination(20.0));
  testing::expect_solution(r, p, s.robot, s.scene);
  EXPECT_EQ(r.stats.at("solved_candidates"), 3.0);
}

TEST_F(BestOfKTest, ScorerWithoutPathCostFallsBackToLength) {
  const auto names = Registry::instance().names(Kind::kController);
  ASSERT_NE(std::find(names.begin(), names.end(), "scurve"), names.end()) << "no scurve plugin";
  auto planner = ctx.make_planner("best_of_k", testing::yaml("k: 2\nscorer: scurve"));
  const PlanResult r = planner->plan(problem(), Termination(20.0));
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
  EXPECT_EQ(r.stats.at("scorer_is_path_length"), 0.0);
  EXPECT_EQ(r.stats.at("scorer_fallbacks"), 2.0);
}

TEST_F(BestOfKTest, FailuresAreReported) {
  auto planner = ctx.make_planner("best_of_k", testing::yaml("k: 2"));
  EXPECT_EQ(planner->plan(s.problem(q({0, 0, 0}), q({1.2, 0, 0})), Termination(1.0)).status,
            PlanStatus::kInvalidStart);
  auto sealed = testing::make_setup(testing::planar_arm(), testing::sealed_scene());
  testing::TestContext sctx(sealed.robot, sealed.scene);
  auto p2 = sctx.make_planner("best_of_k", testing::yaml("k: 2\nthreads: 2"));
  const PlanResult r = p2->plan(sealed.problem(q({0, 0, 0}), q({2.5, 0, 0})), Termination(0.5));
  EXPECT_EQ(r.status, PlanStatus::kTimeout) << r.message;
}

TEST_F(BestOfKTest, BadInput) {
  EXPECT_THROW(ctx.make_planner("best_of_k", testing::yaml("inner: nope")), PluginError);
  EXPECT_THROW(ctx.make_planner("best_of_k", testing::yaml("scorer: nope")), PluginError);
  EXPECT_THROW(ctx.make_planner("best_of_k", testing::yaml("k: 0")), ConfigError);
  EXPECT_THROW(ctx.make_planner("best_of_k", testing::yaml("inner_params: {goal_bias: 7}")),
               ConfigError);
  try {
    ctx.make_planner("best_of_k", testing::yaml("inner: rtt"));
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("rrt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace recede::planners
