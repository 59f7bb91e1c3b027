// planner: ompl.* — through the registry, with the real fcl backend.
#include <algorithm>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include <recede/error.hpp>
#include <recede/registry.hpp>

#include "planner_test_support.hpp"

namespace recede::planners {
namespace {

using testing::q;

const std::vector<std::string> kExpected = {
    "RRT",       "RRTConnect", "RRTstar",     "InformedRRTstar",
    "SORRTstar", "RRTsharp",   "RRTXstatic",  "LazyRRT",
    "LBTRRT",    "TRRT",       "BiTRRT",      "pRRT",
    "BITstar",   "ABITstar",   "AITstar",     "PRM",
    "PRMstar",   "LazyPRM",    "LazyPRMstar", "SPARS",
    "SPARStwo",  "KPIECE1",    "BKPIECE1",    "LBKPIECE1",
    "EST",       "BiEST",      "ProjEST",     "SBL",
    "pSBL",      "STRIDE",     "PDST",        "FMT",
    "BFMT",      "SST",        "RLRT",        "BiRLRT",
    "CForest"};

TEST(Ompl, RegistryListsEveryPlanner) {
  testing::scan_plugins();
  const auto names = Registry::instance().names(Kind::kPlanner);
  for (const auto& n : kExpected)
    EXPECT_NE(std::find(names.begin(), names.end(), "ompl." + n), names.end()) << n;
}

TEST(Ompl, SchemaComesFromOmplParamSet) {
  testing::scan_plugins();
  const ParamSchema s = Registry::instance().schema(Kind::kPlanner, "ompl.RRTConnect");
  const ParamSpec* range = s.find("range");
  ASSERT_NE(range, nullptr);
  EXPECT_EQ(range->type, ParamType::kReal);
  EXPECT_EQ(range->min, 0.0);
  EXPECT_GT(range->max, 0.0);
  ASSERT_NE(s.find("intermediate_states"), nullptr);
  EXPECT_EQ(s.find("intermediate_states")->type, ParamType::kBool);
  for (const char* common : {"simplify", "resolution_rad", "seed", "stop_at_first_solution"})
    EXPECT_NE(s.find(common), nullptr) << common;
  // The lazy search is on by default where the planner returns its first solution.
  ASSERT_NE(s.find("lazy_search_factor"), nullptr);
  EXPECT_EQ(s.find("lazy_search_factor")->default_value, "8");
  const ParamSchema b = Registry::instance().schema(Kind::kPlanner, "ompl.BITstar");
  ASSERT_NE(b.find("samples_per_batch"), nullptr);
  EXPECT_EQ(b.find("samples_per_batch")->type, ParamType::kInt);
  EXPECT_EQ(b.find("samples_per_batch")->default_value, "100");
  ASSERT_NE(b.find("rewire_factor"), nullptr);
  EXPECT_EQ(b.find("rewire_factor")->min, 1.0);
  EXPECT_EQ(b.find("rewire_factor")->max, 3.0);
  EXPECT_EQ(b.find("lazy_search_factor")->default_value, "1");  // optimizing: off
}

TEST(Ompl, RecedeDefaultsForSstAndBatchSizeForFmt) {
  testing::scan_plugins();
  const ParamSchema sst = Registry::instance().schema(Kind::kPlanner, "ompl.SST");
  ASSERT_NE(sst.find("selection_radius"), nullptr);
  EXPECT_EQ(sst.find("selection_radius")->default_value, "0.2");
  EXPECT_EQ(sst.find("pruning_radius")->default_value, "0.1");
  for (const char* batch : {"ompl.FMT", "ompl.BFMT"}) {
    const ParamSchema s = Registry::instance().schema(Kind::kPlanner, batch);
    EXPECT_NE(s.find("num_samples_per_s"), nullptr) << batch;
    EXPECT_NE(s.find("num_samples"), nullptr) << batch;
  }
  EXPECT_EQ(
      Registry::instance().schema(Kind::kPlanner, "ompl.RRTConnect").find("num_samples_per_s"),
      nullptr);
}

TEST(Ompl, BadParameterValueIsAConfigError) {
  testing::scan_plugins();
  const RobotModel robot = testing::planar_arm();
  const Scene scene;
  testing::TestContext ctx(robot, scene);
  EXPECT_THROW(ctx.make_planner("ompl.RRTConnect", testing::yaml("range: -1")), ConfigError);
  EXPECT_THROW(ctx.make_planner("ompl.RRTConnect", testing::yaml("rnage: 1")), ConfigError);
  EXPECT_NO_THROW(ctx.make_planner("ompl.RRTConnect", testing::yaml("range: 0.5")));
}

class OmplWall : public ::testing::TestWithParam<std::string> {};

TEST_P(OmplWall, SolvesTheWallProblem) {
  testing::scan_plugins();
  auto s = testing::make_setup(testing::planar_arm(), testing::wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto planner =
      ctx.make_planner("ompl." + GetParam(), testing::yaml("stop_at_first_solution: true"));
  const auto problem = s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}));
  const PlanResult r = planner->plan(problem, Termination(20.0));
  testing::expect_solution(r, problem, s.robot, s.scene);
  ASSERT_EQ(r.stats.count(kSearchTimeStat), 1u);  // planning minus simplification and re-check
  EXPECT_GT(r.stats.at(kSearchTimeStat), 0.0);
  EXPECT_LE(r.stats.at(kSearchTimeStat), r.planning_time_s);
}

INSTANTIATE_TEST_SUITE_P(Planners, OmplWall,
                         ::testing::Values("RRTConnect", "BITstar", "PRM", "KPIECE1", "RRT",
                                           "RRTstar", "EST", "SBL", "LBKPIECE1", "pRRT"));

// BITstar's own ParamSet has stop_on_each_solution_improvement (OMPL returns from solve() at its
// first solution and at each improvement; recede calls solve() once): the bench's BITstar rows
// use it, so they measure the time to BITstar's first solution, not the whole time limit.
TEST(Ompl, BitstarStopsAtItsFirstSolutionWithItsOwnParameter) {
  testing::scan_plugins();
  const ParamSchema b = Registry::instance().schema(Kind::kPlanner, "ompl.BITstar");
  const ParamSpec* stop = b.find("stop_on_each_solution_improvement");
  ASSERT_NE(stop, nullptr);
  EXPECT_EQ(stop->type, ParamType::kBool);
  EXPECT_EQ(stop->default_value, "false");
  auto s = testing::make_setup(testing::planar_arm(), testing::wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto planner =
      ctx.make_planner("ompl.BITstar", testing::yaml("stop_on_each_solution_improvement: true"));
  const auto problem = s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}));
  const PlanResult r = planner->plan(problem, Termination(20.0));
  testing::expect_solution(r, problem, s.robot, s.scene);
}

// endpoint_sample_fraction: that share of the uniform samples is drawn around the start or the
// goal — for BIT* through its informed sampler's default sampler (allocDefaultStateSampler), for
// RRT-Connect through the sampler allocator; counted in the endpoint_samples stat, deterministic.
TEST(Ompl, EndpointSamplingReachesTheDefaultAndTheAllocatedSampler) {
  testing::scan_plugins();
  const ParamSchema b = Registry::instance().schema(Kind::kPlanner, "ompl.BITstar");
  ASSERT_NE(b.find("endpoint_sample_fraction"), nullptr);
  EXPECT_EQ(b.find("endpoint_sample_fraction")->default_value, "0");
  auto s = testing::make_setup(testing::planar_arm(), testing::wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  const auto problem = s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}), 5);
  const std::string bit = "stop_on_each_solution_improvement: true\n";
  for (const auto& [name, base] :
       {std::pair<std::string, std::string>{"ompl.BITstar", bit}, {"ompl.RRTConnect", ""}}) {
    SCOPED_TRACE(name);
    const PlanResult plain =
        ctx.make_planner(name, testing::yaml(base))->plan(problem, Termination(20.0));
    testing::expect_solution(plain, problem, s.robot, s.scene);
    EXPECT_EQ(plain.stats.count("endpoint_samples"), 0u);  // off: OMPL's samplers as they are
    auto biased = ctx.make_planner(
        name,
        testing::yaml(base + "endpoint_sample_fraction: 0.5\nendpoint_sample_sigma_rad: 0.2"));
    const PlanResult r1 = biased->plan(problem, Termination(20.0));
    testing::expect_solution(r1, problem, s.robot, s.scene);
    ASSERT_EQ(r1.stats.count("endpoint_samples"), 1u);
    EXPECT_GT(r1.stats.at("endpoint_samples"), 0.0);
    const PlanResult r2 = biased->plan(problem, Termination(20.0));
    EXPECT_EQ(r1.path, r2.path);
    EXPECT_EQ(r1.stats.at("endpoint_samples"), r2.stats.at("endpoint_samples"));
  }
  EXPECT_THROW(ctx.make_planner("ompl.BITstar", testing::yaml("endpoint_sample_fraction: 1.5")),
               ConfigError);
}

TEST(Ompl, InvalidEndpointsAndSealedGoal) {
  testing::scan_plugins();
  auto s = testing::make_setup(testing::planar_arm(), testing::sealed_scene());
  testing::TestContext ctx(s.robot, s.scene);
  auto planner = ctx.make_planner("ompl.RRTConnect", testing::yaml(""));
  EXPECT_EQ(planner->plan(s.problem(q({0, 0, 0}), q({3.1, 0, 0})), Termination(1.0)).status,
            PlanStatus::kInvalidGoal);
  EXPECT_EQ(planner->plan(s.problem(q({-0.4, 0, 0}), q({0, 0, 0})), Termination(1.0)).status,
            PlanStatus::kSolved);
  const PlanResult r = planner->plan(s.problem(q({0, 0, 0}), q({2.5, 0, 0})), Termination(0.5));
  EXPECT_EQ(r.status, PlanStatus::kTimeout) << r.message;
  EXPECT_TRUE(r.path.empty());
}

TEST(Ompl, DeterministicForTheSameSeed) {
  testing::scan_plugins();
  auto s = testing::make_setup(testing::planar_arm(), testing::wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  const auto problem = s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}), 11);
  for (const char* name : {"ompl.RRTConnect", "ompl.KPIECE1"}) {
    auto a = ctx.make_planner(name, testing::yaml(""));
    const PlanResult r1 = a->plan(problem, Termination(10.0));
    const PlanResult r2 = a->plan(problem, Termination(10.0));
    ASSERT_EQ(r1.status, PlanStatus::kSolved) << name;
    EXPECT_EQ(r1.path, r2.path) << name;
  }
}

// The lazy search: OMPL's checks at 64 x 0.005 rad step over a 1 cm wall; the final re-check
// catches every such path, the planner starts again with half the factor, and what it returns
// passes the independent check. Some seed must have needed a restart.
TEST(Ompl, LazySearchRestartsWhenTheFinalCheckFails) {
  testing::scan_plugins();
  auto s = testing::make_setup(testing::planar_arm(), testing::thin_wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  int restarted = 0;
  for (const char* params : {"lazy_search_factor: 64\nrange: 3.0",
                             "lazy_search_factor: 64\nrange: 3.0\nsimplify: false"}) {
    SCOPED_TRACE(params);
    auto planner = ctx.make_planner("ompl.RRTConnect", testing::yaml(params));
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      const auto problem = s.problem(q({1.2, 0, 0}), q({-1.2, 0, 0}), seed);
      const PlanResult r = planner->plan(problem, Termination(20.0));
      testing::expect_solution(r, problem, s.robot, s.scene);
      restarted += r.stats.count("lazy_restarts") != 0 ? 1 : 0;
    }
  }
  EXPECT_GE(restarted, 1) << "no run's coarse search stepped over the wall";
  EXPECT_THROW(ctx.make_planner("ompl.RRTConnect", testing::yaml("lazy_search_factor: 65")),
               ConfigError);
}

TEST(Ompl, PandaAroundAWall) {
  testing::scan_plugins();
  auto s = testing::make_setup(testing::panda(), testing::panda_wall_scene());
  testing::TestContext ctx(s.robot, s.scene);
  const auto problem =
      s.problem(q({-1.2, 0.3, 0, -1.8, 0, 2.0, 0.785}), q({1.2, 0.3, 0, -1.8, 0, 2.0, 0.785}));
  auto planner = ctx.make_planner("ompl.RRTConnect", testing::yaml(""));
  const PlanResult r = planner->plan(problem, Termination(20.0));
  testing::expect_solution(r, problem, s.robot, s.scene);
}

}  // namespace
}  // namespace recede::planners
