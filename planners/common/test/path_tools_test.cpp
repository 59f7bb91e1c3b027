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

}  // namespace
}  // namespace recede::planners
