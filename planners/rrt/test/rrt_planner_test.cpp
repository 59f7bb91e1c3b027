// planner: rrt — through the registry, with the real fcl backend.
#include <initializer_list>

#include <gtest/gtest.h>

#include <recede/error.hpp>
#include <recede/registry.hpp>

#include "planner_test_support.hpp"

namespace recede::planners {
namespace {

using testing::q;

struct Case {
  const char* name;
  const char* params;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class RrtTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override { testing::scan_plugins(); }
  PluginPtr<Planner> make(testing::TestContext& ctx, const std::string& extra = "") {
    std::string text = GetParam().params;
    if (!extra.empty()) text += (text.empty() ? "" : "\n") + extra;
    return ctx.make_planner("rrt", testing::yaml(text));
  }
};

TEST_P(RrtTest, FreeSpace) {
  auto s = testing::make_setup(testing::planar_arm(), Scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto planner = make(ctx);
  const auto problem = s.problem(q({-1, 0.5, 0.2}), q({1.5, -0.5, 1.0}));
  const PlanResult r = planner->plan(problem, Termination(5.0));
  testing::expect_solution(r, problem, s.robot, s.scene);
  if (std::string(GetParam().name) != "raw") {
    EXPECT_EQ(r.path.size(), 2u);  // shortcut to one edge
  }
  EXPECT_GT(r.collision_checks, 0u);
}

TEST_P(RrtTest, Wall) {
  auto s = testing::make_setup(testing::planar_arm(), testing::wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto planner = make(ctx);
  const auto problem = s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}));
  ASSERT_FALSE(s.checker->motion_valid(problem.start, problem.goal, 0.005));
  const PlanResult r = planner->plan(problem, Termination(10.0));
  testing::expect_solution(r, problem, s.robot, s.scene);
  EXPECT_GE(r.path.size(), 3u);
  // The search's share of the planning time (what `recede bench` reports beside it).
  ASSERT_EQ(r.stats.count(kSearchTimeStat), 1u);
  EXPECT_GT(r.stats.at(kSearchTimeStat), 0.0);
  EXPECT_LT(r.stats.at(kSearchTimeStat), r.planning_time_s);
}

TEST_P(RrtTest, NarrowPassage) {
  auto s = testing::make_setup(testing::planar_arm(), testing::narrow_scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto planner = make(ctx);
  const auto problem = s.problem(q({0, 0, 0}), q({1.2, 0, 0}));
  const PlanResult r = planner->plan(problem, Termination(20.0));
  testing::expect_solution(r, problem, s.robot, s.scene);
}

TEST_P(RrtTest, InvalidStartAndGoal) {
  auto s = testing::make_setup(testing::planar_arm(), testing::wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto planner = make(ctx);
  const JointVector free = q({1.2, 0, 0});
  const JointVector in_wall = q({0, 0, 0});
  EXPECT_EQ(planner->plan(s.problem(in_wall, free), Termination(1.0)).status,
            PlanStatus::kInvalidStart);
  EXPECT_EQ(planner->plan(s.problem(free, in_wall), Termination(1.0)).status,
            PlanStatus::kInvalidGoal);
  EXPECT_EQ(planner->plan(s.problem(free, q({3.2, 0, 0})), Termination(1.0)).status,
            PlanStatus::kInvalidGoal);
  EXPECT_EQ(planner->plan(s.problem(q({0, -3.0, 0}), free), Termination(1.0)).status,
            PlanStatus::kInvalidStart);
}

TEST_P(RrtTest, SealedGoalTimesOut) {
  auto s = testing::make_setup(testing::planar_arm(), testing::sealed_scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto planner = make(ctx);
  const auto problem = s.problem(q({0, 0, 0}), q({2.5, 0, 0}));
  ASSERT_FALSE(s.checker->in_collision(problem.goal));
  const PlanResult r = planner->plan(problem, Termination(0.5));
  EXPECT_EQ(r.status, PlanStatus::kTimeout) << r.message;
  EXPECT_TRUE(r.path.empty());
  EXPECT_GE(r.planning_time_s, 0.5);
}

TEST_P(RrtTest, DeterministicForTheSameSeed) {
  auto s = testing::make_setup(testing::planar_arm(), testing::wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto a = make(ctx);
  auto b = make(ctx);
  const auto problem = s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}), 42);
  const PlanResult ra = a->plan(problem, Termination(10.0));
  const PlanResult rb = b->plan(problem, Termination(10.0));
  const PlanResult ra2 = a->plan(problem, Termination(10.0));
  ASSERT_EQ(ra.status, PlanStatus::kSolved);
  EXPECT_EQ(ra.path, rb.path);
  EXPECT_EQ(ra.path, ra2.path);
  auto c = make(ctx, "seed: 5");
  const PlanResult rc = c->plan(problem, Termination(10.0));
  ASSERT_EQ(rc.status, PlanStatus::kSolved);
  EXPECT_NE(ra.path, rc.path) << "a different seed offset should give a different path";
}

INSTANTIATE_TEST_SUITE_P(
    Variants, RrtTest,
    ::testing::Values(Case{"rrt", ""}, Case{"connect", "bidirectional: true"},
                      Case{"raw", "shortcut_iterations: 0\nsimplify: false"},
                      Case{"lazy", "lazy_search_factor: 16"},
                      Case{"lazy_connect", "bidirectional: true\nlazy_search_factor: 16"},
                      // Eager: every tree edge and post-processing step at
                      // resolution_rad (the defaults are lazy: 8 and 4).
                      Case{"eager",
                           "lazy_search_factor: 0\n"
                           "postprocess_lazy_factor: 0"},
                      Case{"eager_connect",
                           "bidirectional: true\nlazy_search_factor: 0\n"
                           "postprocess_lazy_factor: 0"},
                      // Dynamic-domain sampling, single tree and balanced
                      // RRT-Connect.
                      Case{"domain",
                           "dynamic_domain_radius_rad: 1.0\n"
                           "dynamic_domain_min_radius_rad: 0.2"},
                      Case{"domain_connect",
                           "bidirectional: true\n"
                           "dynamic_domain_radius_rad: 1.0\n"
                           "dynamic_domain_min_radius_rad: 0.2"},
                      // The trees take turns (the default balances them).
                      Case{"alternating_connect", "bidirectional: true\nbalance_trees: false"},
                      // RRT-ConCon: the extending tree steps on until blocked.
                      Case{"greedy_connect", "bidirectional: true\ngreedy_extend: true"},
                      // Never greedy (the adaptive switch off).
                      Case{"nongreedy_connect", "bidirectional: true\ngreedy_below_rate: 0"}),
    [](const auto& info) { return std::string(info.param.name); });

// Solves `problem` with each parameter set (20 s): a valid path (independent check) whose stats
// report `stat` >= 1.
void expect_solved_with_stat(testing::TestContext& ctx, const testing::Setup& s,
                             const PlanningProblem& problem,
                             std::initializer_list<const char*> param_sets, const char* stat) {
  for (const char* params : param_sets) {
    SCOPED_TRACE(params);
    auto planner = ctx.make_planner("rrt", testing::yaml(params));
    const PlanResult r = planner->plan(problem, Termination(20.0));
    testing::expect_solution(r, problem, s.robot, s.scene);
    ASSERT_TRUE(r.stats.count(stat)) << stat;
    EXPECT_GE(r.stats.at(stat), 1.0) << stat;
  }
}

TEST(Rrt, PandaAroundAWall) {
  testing::scan_plugins();
  auto s = testing::make_setup(testing::panda(), testing::panda_wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  const auto problem =
      s.problem(q({-1.2, 0.3, 0, -1.8, 0, 2.0, 0.785}), q({1.2, 0.3, 0, -1.8, 0, 2.0, 0.785}));
  for (const char* params : {"bidirectional: true", "bidirectional: false"}) {
    auto planner = ctx.make_planner("rrt", testing::yaml(params));
    const PlanResult r = planner->plan(problem, Termination(20.0));
    SCOPED_TRACE(params);
    testing::expect_solution(r, problem, s.robot, s.scene);
  }
}

testing::Setup thin_wall_setup() {
  return testing::make_setup(testing::planar_arm(), testing::thin_wall_scene());
}

// A wall thinner than the coarse search's sample spacing: the lazy search's edges step over it,
// the verification at the final resolution catches every such edge, and the search goes on to a
// path the independent check accepts.
TEST(Rrt, LazySearchVerifiesEdgesItSteppedOver) {
  testing::scan_plugins();
  auto s = thin_wall_setup();
  testing::TestContext ctx(s.robot, s.scene);
  // A goal whose direct edge the coarse check (64 x 0.005 rad) passes and the fine one does not.
  double g = 0.0;
  for (double a = -0.9; a > -1.3 && g == 0.0; a -= 0.01)
    if (!s.checker->motion_valid(q({1.2, 0, 0}), q({a, 0, 0}), 0.005) &&
        s.checker->motion_valid(q({1.2, 0, 0}), q({a, 0, 0}), 0.005 * 64))
      g = a;
  ASSERT_NE(g, 0.0) << "no goal whose direct edge the coarse check misses";
  const auto problem = s.problem(q({1.2, 0, 0}), q({g, 0, 0}), 7);
  expect_solved_with_stat(ctx, s, problem,
                          {"lazy_search_factor: 64\nbidirectional: true",
                           "lazy_search_factor: 64\nbidirectional: false"},
                          "lazy_search_rejected_edges");
  EXPECT_THROW(ctx.make_planner("rrt", testing::yaml("lazy_search_factor: 65")), ConfigError);
}

// Post-processing first: shortcuts accepted on a check far coarser than the thin wall
// (postprocess_lazy_factor 64: 0.32 rad) cut through it, the final re-check catches that, the
// raw path's own edges pass their verification, and post-processing is redone at full
// resolution: a valid path, with the failed attempt in the stats.
TEST(Rrt, AFailedPostProcessingAttemptFallsBackToFullResolution) {
  testing::scan_plugins();
  auto s = thin_wall_setup();
  testing::TestContext ctx(s.robot, s.scene);
  int failed_attempts = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto problem = s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}), seed);
    for (const char* params : {"bidirectional: true\nlazy_search_factor: 2\n"
                               "postprocess_lazy_factor: 64\nshortcut_iterations: 200",
                               "lazy_search_factor: 2\npostprocess_lazy_factor: 64\n"
                               "shortcut_iterations: 200"}) {
      SCOPED_TRACE(params);
      auto planner = ctx.make_planner("rrt", testing::yaml(params));
      const PlanResult r = planner->plan(problem, Termination(20.0));
      testing::expect_solution(r, problem, s.robot, s.scene);
      failed_attempts += r.stats.count("lazy_attempt_failed") != 0 ? 1 : 0;
    }
  }
  EXPECT_GE(failed_attempts, 1) << "no run's coarse shortcuts cut through the wall";
}

TEST(Rrt, BadParametersAreConfigErrors) {
  testing::scan_plugins();
  const RobotModel robot = testing::planar_arm();
  const Scene scene;
  testing::TestContext ctx(robot, scene);
  EXPECT_THROW(ctx.make_planner("rrt", testing::yaml("goal_bias: 2")), ConfigError);
  EXPECT_THROW(ctx.make_planner("rrt", testing::yaml("step_size: 0.1")), ConfigError);
  // A minimum radius above the first one: refused, naming the parameter.
  try {
    ctx.make_planner("rrt", testing::yaml("dynamic_domain_radius_rad: 0.5\n"
                                          "dynamic_domain_min_radius_rad: 0.8"));
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("dynamic_domain_min_radius_rad"), std::string::npos)
        << e.what();
  }
}

// Dynamic domain: on the narrow passage, nodes next to the walls get a radius after a failed
// extension, and samples beyond it are skipped (counted); the path is still found and valid.
TEST(Rrt, DynamicDomainSkipsSamplesFarFromBoundaryNodes) {
  testing::scan_plugins();
  auto s = testing::make_setup(testing::planar_arm(), testing::narrow_scene());
  testing::TestContext ctx(s.robot, s.scene);
  const auto problem = s.problem(q({0, 0, 0}), q({1.2, 0, 0}), 3);
  expect_solved_with_stat(ctx, s, problem,
                          {"dynamic_domain_radius_rad: 0.5\ndynamic_domain_min_radius_rad: 0.1",
                           "bidirectional: true\n"
                           "dynamic_domain_radius_rad: 0.5\ndynamic_domain_min_radius_rad: 0.1"},
                          "domain_rejected_samples");
}

// Adaptive greedy extension: a tree whose sample extensions rarely advance steps on greedily
// (greedy_below_rate: 1 switches after the first failures, beyond the 32-try prior); 0 never.
TEST(Rrt, AdaptiveGreedyExtensionStepsOnInClutter) {
  testing::scan_plugins();
  auto s = testing::make_setup(testing::planar_arm(), testing::narrow_scene());
  testing::TestContext ctx(s.robot, s.scene);
  const auto problem = s.problem(q({0, 0, 0}), q({1.2, 0, 0}), 3);
  expect_solved_with_stat(ctx, s, problem, {"bidirectional: true\ngreedy_below_rate: 1"},
                          "greedy_steps");
  auto never = ctx.make_planner("rrt", testing::yaml("bidirectional: true\ngreedy_below_rate: 0"));
  const PlanResult r = never->plan(problem, Termination(20.0));
  testing::expect_solution(r, problem, s.robot, s.scene);
  EXPECT_EQ(r.stats.at("greedy_steps"), 0.0);
  EXPECT_THROW(ctx.make_planner("rrt", testing::yaml("greedy_below_rate: 1.5")), ConfigError);
}

}  // namespace
}  // namespace recede::planners
