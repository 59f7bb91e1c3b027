#include "path_tools.hpp"

#include <cmath>
#include <map>
#include <string>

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

// A limited shortcut range keeps every shortcut's two points within range_ratio x the path
// length of each other: around the wall the path still shortens and stays valid, and in free
// space with a tiny range no shortcut can replace more than that much arc length.
TEST(PathTools, ShortcutRangeRatioLimitsTheSpan) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  Path p = {q({1.5, 0, 0}), q({1.5, 2.5, 0}), q({-1.5, 2.5, 0}), q({-1.5, 0, 0})};
  const double before = path_length(p);
  std::mt19937_64 rng(2);
  const int accepted = shortcut(p, *checker, 0.005, 200, rng, nullptr, 0.0, 0, nullptr, 0.33);
  EXPECT_GT(accepted, 0);
  EXPECT_LT(path_length(p), before);
  EXPECT_TRUE(path_valid(p, *testing::make_checker(robot, scene), 0.001));
  // Free space, one corner of arc length 2: with a range of 1 % no shortcut removes the corner.
  auto free_checker = testing::make_checker(robot, Scene{});
  Path corner = {q({0, 0, 0}), q({1, 0, 0}), q({1, 1, 0})};
  std::mt19937_64 rng2(3);
  shortcut(corner, *free_checker, 0.005, 200, rng2, nullptr, 0.0, 0, nullptr, 0.01);
  EXPECT_GT(path_length(corner), 2.0 - 0.02 * 2.0);  // each cut saves < its span (<= 0.02)
  EXPECT_GE(corner.size(), 3u);
}

// remove_redundant: in free space a zig-zag collapses to its endpoints with one motion check
// (the edge to the last waypoint); around the wall the kept waypoints still form a valid path,
// and a waypoint the wall forces is kept.
TEST(PathTools, RemoveRedundantJumpsToTheFarthestPassingWaypoint) {
  const RobotModel robot = testing::planar_arm();
  auto free_checker = testing::make_checker(robot, Scene{});
  Path zig;
  for (int i = 0; i <= 8; ++i) zig.push_back(q({0.2 * i, i % 2 == 0 ? 0.0 : 0.3, 0}));
  const std::uint64_t c0 = free_checker->checks();
  EXPECT_EQ(remove_redundant(zig, *free_checker, 0.005), 7);
  ASSERT_EQ(zig.size(), 2u);
  EXPECT_TRUE(zig.back() == q({1.6, 0, 0}));
  EXPECT_LE(free_checker->checks() - c0, 1 + static_cast<std::uint64_t>(std::ceil(1.6 / 0.005)));
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  Path p = {q({1.5, 0, 0}),    q({1.5, 1.2, 0}),  q({1.5, 2.5, 0}), q({0, 2.5, 0}),
            q({-1.5, 2.5, 0}), q({-1.5, 1.2, 0}), q({-1.5, 0, 0})};
  ASSERT_TRUE(path_valid(p, *checker, 0.005));
  ASSERT_FALSE(checker->motion_valid(p.front(), p.back(), 0.005));
  const int removed = remove_redundant(p, *checker, 0.005);
  EXPECT_GT(removed, 0);
  EXPECT_GE(p.size(), 3u);
  EXPECT_TRUE(p.front() == q({1.5, 0, 0}));
  EXPECT_TRUE(p.back() == q({-1.5, 0, 0}));
  EXPECT_TRUE(path_valid(p, *testing::make_checker(robot, scene), 0.005));
}

// A shortcut that would save less than min_gain_rad is not tried: a corner whose best cut saves
// 0.0074 rad is left alone (and nothing is motion-checked) with a 0.01 rad minimum, and cut with
// none; a corner worth cutting is cut either way.
TEST(PathTools, ShortcutMinGainSkipsCutsNotWorthTheirCheck) {
  const RobotModel robot = testing::planar_arm();
  auto checker = testing::make_checker(robot, Scene{});
  // Corner at (1, 0.05, 0): the direct edge saves 0.0074 rad, any other cut less.
  const Path shallow = {q({0, 0, 0}), q({1, 0.05, 0}), q({1.2, 0, 0})};
  const double shallow_gain = path_length(shallow) - (shallow.back() - shallow.front()).norm();
  ASSERT_LT(shallow_gain, 0.01);
  Path p = shallow;
  std::mt19937_64 rng(4);
  const std::uint64_t checks0 = checker->checks();
  EXPECT_EQ(shortcut(p, *checker, 0.005, 200, rng, nullptr, 0.0, 0, nullptr, 1.0, 0.01), 0);
  EXPECT_EQ(checker->checks(), checks0);
  EXPECT_TRUE(p == shallow);
  std::mt19937_64 rng2(4);
  EXPECT_GT(shortcut(p, *checker, 0.005, 200, rng2, nullptr, 0.0, 0, nullptr, 1.0, 0.0), 0);
  EXPECT_LT(path_length(p), path_length(shallow));
  // A right-angle corner (gain up to 2 - sqrt 2) is cut with the minimum too.
  Path corner = {q({0, 0, 0}), q({1, 0, 0}), q({1, 1, 0})};
  std::mt19937_64 rng3(4);
  EXPECT_GT(shortcut(corner, *checker, 0.005, 200, rng3, nullptr, 0.0, 0, nullptr, 1.0, 0.01), 0);
  EXPECT_LT(path_length(corner), 2.0 - 0.3);
}

// Lazy post-processing (candidates accepted on a coarse check) still returns a path valid at the
// final resolution, around the wall, for coarse factors that do and do not need the redo.
TEST(PathTools, LazyPostprocessStillPassesTheFineCheck) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  for (int factor : {2, 4, 16, 64}) {
    Path p = {q({1.5, 0, 0}), q({1.5, 2.5, 0}), q({-1.5, 2.5, 0}), q({-1.5, 0, 0})};
    std::mt19937_64 rng(2);
    PostProcessOptions o;
    o.shortcut_iterations = 200;
    o.lazy_factor = factor;
    std::map<std::string, double> stats;
    ASSERT_TRUE(postprocess(p, *checker, o, rng, nullptr, &stats)) << factor;
    EXPECT_TRUE(path_valid(p, *testing::make_checker(robot, scene), 0.001)) << factor;
    EXPECT_EQ(stats.count("lazy_redone"), 1u);
    EXPECT_LE(path_length(p), 2.5 + 3.0 + 2.5 + 1e-9) << factor;
  }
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

namespace recede::planners {
namespace {

// A zigzag of n + 1 waypoints beside the wall of testing::wall_scene(), every edge collision-free.
Path zigzag(int n) {
  Path p;
  for (int i = 0; i <= n; ++i) p.push_back(q({-1.5 - 0.1 * (i % 2), 2.5 - 0.3 * i, 0}));
  return p;
}

// path_valid's verdict is exactly "every edge passes motion_valid", whatever order it checks in,
// and the edge it reports fails motion_valid.
TEST(PathTools, PathValidCoarseToFineKeepsTheMotionValidVerdict) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  int valid = 0, invalid = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Path p;
    const int n = 2 + trial % 4;
    for (int i = 0; i < n; ++i) p.push_back(q({u(rng), 0.3 * u(rng), 0.3 * u(rng)}));
    bool want = true;
    for (std::size_t i = 1; i < p.size(); ++i)
      want = want && checker->motion_valid(p[i - 1], p[i], 0.005);
    int bad = -1;
    const bool got = path_valid(p, *checker, 0.005, &bad);
    ASSERT_EQ(got, want) << "trial " << trial;
    if (!got) {
      ASSERT_GE(bad, 0);
      ASSERT_LT(bad, static_cast<int>(p.size()) - 1);
      EXPECT_FALSE(checker->motion_valid(p[static_cast<std::size_t>(bad)],
                                         p[static_cast<std::size_t>(bad) + 1], 0.005));
    }
    (want ? valid : invalid)++;
  }
  EXPECT_GT(valid, 10);
  EXPECT_GT(invalid, 10);
}

// A long valid path whose last edge crosses the wall: the coarse pass over the whole path finds
// it before the fine samples of the valid edges (counted checks, not time).
TEST(PathTools, PathValidFindsALateBadEdgeEarly) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  Path p = zigzag(8);
  p.push_back(q({-1.5, 0, 0}));
  p.push_back(q({1.5, 0, 0}));  // through the wall (the extended arm sweeps x in [0.7, 1.0])
  ASSERT_FALSE(checker->motion_valid(p[p.size() - 2], p.back(), 0.005));
  double valid_samples = 0;
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    ASSERT_TRUE(checker->motion_valid(p[i - 1], p[i], 0.005)) << i;
    valid_samples += fine_check_samples(Path{p[i - 1], p[i]}, 0.005);
  }
  const std::uint64_t before = checker->checks();
  int bad = -1;
  EXPECT_FALSE(path_valid(p, *checker, 0.005, &bad));
  EXPECT_EQ(bad, static_cast<int>(p.size()) - 2);
  EXPECT_LT(static_cast<double>(checker->checks() - before), 0.5 * valid_samples);
}

// Edges in VerifiedEdges (bit-identical endpoints) are not re-checked; any other edge is, so a
// colliding edge that is not in the set is still found (counted checks, not time).
TEST(PathTools, PathValidSkipsVerifiedEdgesOnly) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  Path p = zigzag(4);
  for (std::size_t i = 1; i < p.size(); ++i)
    ASSERT_TRUE(checker->motion_valid(p[i - 1], p[i], 0.005)) << i;
  VerifiedEdges all;
  for (std::size_t i = 1; i < p.size(); ++i) all.add(p[i - 1], p[i]);
  EXPECT_TRUE(all.contains(p[0], p[1]));
  EXPECT_FALSE(all.contains(p[1], p[0]));  // direction matters (same samples only one way)
  std::uint64_t before = checker->checks();
  EXPECT_TRUE(path_valid(p, *checker, 0.005, nullptr, &all));
  EXPECT_EQ(checker->checks() - before, 0u);
  // One more edge, through the wall, not verified: found.
  p.push_back(q({-1.5, 0, 0}));
  p.push_back(q({1.5, 0, 0}));
  all.add(p[p.size() - 3], p[p.size() - 2]);
  before = checker->checks();
  int bad = -1;
  EXPECT_FALSE(path_valid(p, *checker, 0.005, &bad, &all));
  EXPECT_EQ(bad, static_cast<int>(p.size()) - 2);
  EXPECT_GT(checker->checks() - before, 0u);
  // Without the set every edge is checked again, with the same verdict.
  EXPECT_FALSE(path_valid(p, *checker, 0.005));
}

// Prechecked edges (passed at a coarser resolution) skip only the waypoint and coarse passes:
// their full check still runs and still decides, so an edge that fails finely is found.
TEST(PathTools, PathValidPrecheckedEdgesAreStillCheckedFinely) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  Path p = zigzag(4);
  VerifiedEdges pre;
  for (std::size_t i = 1; i < p.size(); ++i) pre.add(p[i - 1], p[i]);
  std::uint64_t before = checker->checks();
  ASSERT_TRUE(path_valid(p, *checker, 0.005));
  const std::uint64_t plain = checker->checks() - before;
  before = checker->checks();
  EXPECT_TRUE(path_valid(p, *checker, 0.005, nullptr, nullptr, &pre));
  const std::uint64_t skipped = checker->checks() - before;
  EXPECT_GT(skipped, 0u);     // the fine checks ran
  EXPECT_LT(skipped, plain);  // the waypoint and coarse passes did not
  // An edge through the wall marked prechecked (wrongly): the fine check still rejects it.
  p.push_back(q({-1.5, 0, 0}));
  p.push_back(q({1.5, 0, 0}));
  pre.add(p[p.size() - 3], p[p.size() - 2]);
  pre.add(p[p.size() - 2], p[p.size() - 1]);
  int bad = -1;
  EXPECT_FALSE(path_valid(p, *checker, 0.005, &bad, nullptr, &pre));
  EXPECT_FALSE(checker->motion_valid(p[static_cast<std::size_t>(bad)],
                                     p[static_cast<std::size_t>(bad) + 1], 0.005));
}

// postprocess(known): the final re-check skips edges the caller already passed at its resolution
// (the rrt lazy search's verified edges), and still checks every other edge.
TEST(PathTools, PostprocessSkipsKnownEdgesInTheFinalCheck) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene = testing::wall_scene();
  auto checker = testing::make_checker(robot, scene);
  Path p = zigzag(4);
  PostProcessOptions only_check;  // no optional steps: the path stays, only the re-check runs
  only_check.shortcut_iterations = 0;
  only_check.simplify = false;
  only_check.final_check_resolution_rad = 0.005;
  VerifiedEdges known;
  for (std::size_t i = 2; i < p.size(); ++i) known.add(p[i - 1], p[i]);  // all but the first
  std::mt19937_64 rng(1);
  Path a = p, b = p;
  std::uint64_t before = checker->checks();
  ASSERT_TRUE(postprocess(a, *checker, only_check, rng, nullptr, nullptr));
  const std::uint64_t full = checker->checks() - before;
  before = checker->checks();
  ASSERT_TRUE(postprocess(b, *checker, only_check, rng, nullptr, nullptr, &known));
  const std::uint64_t with_known = checker->checks() - before;
  EXPECT_GT(with_known, 0u) << "the first edge is not known: it must be checked";
  EXPECT_LT(with_known, full / 2) << "3 of 4 edges known";
  // An unknown edge through the wall still fails the re-check.
  Path c = {q({-1.5, 0, 0}), q({1.5, 0, 0})};
  EXPECT_FALSE(postprocess(c, *checker, only_check, rng, nullptr, nullptr, &known));
}

// simplify: false keeps collinear waypoints (merging them would make a new, unchecked edge):
// with every edge known, the final re-check has nothing left to do.
TEST(PathTools, NoSimplifyKeepsCollinearWaypointsAndTheirKnownEdges) {
  const RobotModel robot = testing::planar_arm();
  const Scene scene;
  auto checker = testing::make_checker(robot, scene);
  const Path p = {q({0, 0, 0}), q({0.2, 0.1, 0}), q({0.4, 0.2, 0}), q({0.4, 0.6, 0})};
  PostProcessOptions only_check;
  only_check.shortcut_iterations = 0;
  only_check.simplify = false;
  only_check.final_check_resolution_rad = 0.005;
  VerifiedEdges known;
  for (std::size_t i = 1; i < p.size(); ++i) known.add(p[i - 1], p[i]);
  std::mt19937_64 rng(1);
  Path a = p;
  const std::uint64_t before = checker->checks();
  std::map<std::string, double> stats;
  ASSERT_TRUE(postprocess(a, *checker, only_check, rng, nullptr, &stats, &known));
  EXPECT_EQ(checker->checks() - before, 0u);
  EXPECT_EQ(a, p);
  EXPECT_EQ(stats.at("waypoints_removed"), 0.0);
  // With simplify waypoints go (collinear, then redundant in free space: new edges, checked).
  PostProcessOptions simplify = only_check;
  simplify.simplify = true;
  Path b = p;
  ASSERT_TRUE(postprocess(b, *checker, simplify, rng, nullptr, nullptr, &known));
  EXPECT_LT(b.size(), p.size());
  EXPECT_GT(checker->checks() - before, 0u);
}

TEST(PathTools, FinalCheckResolutionDefaultAndValidatorSetting) {
  EXPECT_DOUBLE_EQ(PostProcessOptions{}.final_check_resolution_rad, 0.001);
  const RobotModel robot = testing::planar_arm();
  const Scene scene;
  auto checker = testing::make_checker(robot, scene);
  Path p = {q({0, 0, 0}), q({0.5, 1.0, 0}), q({1.0, 0, 0})};
  std::mt19937_64 rng(1);
  std::map<std::string, double> stats;
  ASSERT_TRUE(postprocess(p, *checker, PostProcessOptions{}, rng, nullptr, &stats));
  EXPECT_DOUBLE_EQ(stats.at("final_check_resolution_rad"), 0.001);
  PostProcessOptions validator;
  validator.final_check_resolution_rad = kValidatorResolutionRad;
  ASSERT_TRUE(postprocess(p, *checker, validator, rng, nullptr, &stats));
  EXPECT_DOUBLE_EQ(stats.at("final_check_resolution_rad"), 0.005);
}

}  // namespace
}  // namespace recede::planners
