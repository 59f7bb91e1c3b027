#include "path_tools.hpp"

#include <gtest/gtest.h>

#include "planner_test_support.hpp"

namespace recede::planners {
namespace {

using testing::q;

TEST(PathTools, RemoveCollinearKeepsEndpointsAndDropsDuplicates) {
  Path p = {q({0, 0}), q({0.5, 0.5}), q({0.5, 0.5}), q({1, 1}), q({2, 1})};
  EXPECT_EQ(remove_collinear(p), 2);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_TRUE(p.front() == q({0, 0}));
  EXPECT_TRUE(p[1] == q({1, 1}));
  EXPECT_TRUE(p.back() == q({2, 1}));
}

TEST(PathTools, MixSeedDiffersPerOffset) {
  EXPECT_NE(mix_seed(1, 0), mix_seed(1, 1));
  EXPECT_NE(mix_seed(1, 0), mix_seed(2, 0));
  EXPECT_EQ(mix_seed(5, 9), mix_seed(5, 9));
}

TEST(PathTools, ShortcutAndSimplifyShortenAValidDetourInFreeSpace) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene;
  auto checker = testing::make_checker(robot, scene);
  Path p = {q({0, 0, 0}), q({0.5, 1.0, 0}), q({1.0, -1.0, 0.5}), q({1.5, 0.5, 0}), q({2, 0, 0})};
  const Path before = p;
  std::mt19937_64 rng(1);
  PostProcessOptions o;
  o.shortcut_iterations = 50;
  std::map<std::string, double> stats;
  ASSERT_TRUE(postprocess(p, *checker, o, rng, nullptr, &stats));
  EXPECT_LT(path_length(p), path_length(before));
  EXPECT_TRUE(p.front() == before.front());
  EXPECT_TRUE(p.back() == before.back());
  EXPECT_TRUE(path_valid(p, *checker, 0.001));
  EXPECT_EQ(p.size(), 2u);  // free space: one straight edge remains
}

TEST(PathTools, ShortcutNeverCutsThroughTheWall) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  // Around the wall with the elbow bent (each edge valid), start and goal on either side.
  Path p = {q({1.5, 0, 0}), q({1.5, 2.5, 0}), q({-1.5, 2.5, 0}), q({-1.5, 0, 0})};
  ASSERT_TRUE(path_valid(p, *checker, 0.005));
  std::mt19937_64 rng(2);
  PostProcessOptions o;
  o.shortcut_iterations = 200;
  ASSERT_TRUE(postprocess(p, *checker, o, rng, nullptr));
  EXPECT_TRUE(path_valid(p, *testing::make_checker(robot, scene), 0.001));
  EXPECT_GE(p.size(), 3u);
}

TEST(PathTools, PostprocessRejectsAnInvalidPath) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  Path p = {q({1.2, 0, 0}), q({-1.2, 0, 0})};  // straight through the wall
  std::mt19937_64 rng(2);
  EXPECT_FALSE(postprocess(p, *checker, PostProcessOptions{}, rng, nullptr));
}

TEST(PathTools, FineCheckSamplesCountsEverySampleOfEveryEdge) {
  const Path p = {q({0, 0}), q({0.01, -0.004}), q({0.01, 0.026})};
  // Edge 1: max span 0.01 -> 10 steps + 1; edge 2: span 0.03 -> 30 steps + 1.
  EXPECT_DOUBLE_EQ(fine_check_samples(p, 0.001), 11.0 + 31.0);
  EXPECT_DOUBLE_EQ(fine_check_samples(Path{q({0, 0})}, 0.001), 0.0);
}

TEST(PathTools, PostprocessWithAnExpiredBudgetStillRunsTheFinalCheck) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  const Termination expired(0.0);
  std::mt19937_64 rng(2);
  PostProcessOptions o;
  o.shortcut_iterations = 200;
  Path through = {q({1.2, 0, 0}), q({-1.2, 0, 0})};  // straight through the wall
  EXPECT_FALSE(postprocess(through, *checker, o, rng, &expired));
  Path around = {q({1.5, 0, 0}), q({1.5, 2.5, 0}), q({-1.5, 2.5, 0}), q({-1.5, 0, 0})};
  const Path before = around;
  std::map<std::string, double> stats;
  EXPECT_TRUE(postprocess(around, *checker, o, rng, &expired, &stats));
  EXPECT_EQ(stats.at("shortcuts_accepted"), 0.0);  // no time for optional steps
  EXPECT_TRUE(around == before);
}

}  // namespace
}  // namespace recede::planners
