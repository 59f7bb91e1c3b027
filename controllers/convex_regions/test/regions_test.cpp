// Region library: growth on a 2-D toy with analytic obstacles (a tiny in-test backend), the
// certificate, coverage, YAML round trip and bad files, the region graph, and growth on the
// Panda with fcl.
#include <cmath>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include <recede/collision.hpp>
#include <recede/error.hpp>
#include <recede/regions/iris.hpp>
#include <recede/regions/refine.hpp>
#include <recede/regions/region_graph.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "disc_world.hpp"
#include "fcl_backend.hpp"

namespace {

using namespace recede;
using namespace recede::regions;

using recede::regions::testing::DiscWorld;

Eigen::VectorXd v2(double x, double y) {
  Eigen::VectorXd v(2);
  v << x, y;
  return v;
}

const Eigen::VectorXd kLo = v2(-1, -1), kHi = v2(1, 1);

// Two boxes whose chain segment from the start to their intersection point runs through a disc
// inside the left box (a region that contains an obstacle): refinement cuts the left box so that
// every chain segment is collision-free, keeps the start inside and the region a polytope.
RegionSet two_boxes() {
  RegionSet s;
  s.regions.push_back(box_polytope(v2(-1, -1), v2(0.2, 1), "left"));
  s.regions.push_back(box_polytope(v2(-0.2, -1), v2(1, 1), "right"));
  s.regions[0].seed = v2(-0.6, -0.6);
  s.regions[1].seed = v2(0.6, -0.6);
  s.margin_rad = 0.02;
  return s;
}

TEST(Refine, CutsTheObstacleOutOfTheChain) {
  DiscWorld w({Eigen::Vector3d(-0.4, 0.1, 0.15)});
  RegionSet s = two_boxes();
  const Eigen::VectorXd start = v2(-0.8, 0.8), goal = v2(0.8, 0.8);
  {  // before: the chain's first segment collides
    const RegionGraph g(s, 0.01);
    const RegionChain c = g.shortest_chain(start, goal);
    ASSERT_TRUE(c.found);
    Eigen::VectorXd hit;
    EXPECT_TRUE(first_collision(w, c.waypoints[0], c.waypoints[1], 0.005, hit));
  }
  const double before = estimate_collision_fraction(w, s.regions[0], 400, 7);
  EXPECT_GT(before, 0.0);
  RefineOptions o;
  o.margin_rad = s.margin_rad;
  RegionChain c;
  RefineStats st;
  const RefineStatus status = refine_chain(w, s, start, goal, o, c, st);
  ASSERT_EQ(status, RefineStatus::kCollisionFree) << st.message;
  EXPECT_GE(st.cuts, 1);
  EXPECT_GT(s.regions[0].faces(), 4);
  ASSERT_TRUE(c.found);
  Eigen::VectorXd hit;
  for (std::size_t i = 0; i + 1 < c.waypoints.size(); ++i) {
    EXPECT_FALSE(first_collision(w, c.waypoints[i], c.waypoints[i + 1], 0.001, hit)) << i;
    // each segment lies in its (convex) region
    const Polytope& p = s.regions[static_cast<std::size_t>(c.regions[i])];
    for (double t = 0; t <= 1.0; t += 0.05)
      EXPECT_TRUE(p.contains(c.waypoints[i] + t * (c.waypoints[i + 1] - c.waypoints[i]), 1e-9));
  }
  EXPECT_TRUE(s.regions[0].contains(start));
  EXPECT_TRUE(s.regions[1].contains(goal));
  for (const Polytope& p : s.regions) EXPECT_TRUE(p.contains(p.seed));
  EXPECT_LT(s.regions[0].collision_fraction_bound, 0);  // the growth certificate is dropped
  // the left region no longer holds the disc's centre, and less of the disc
  EXPECT_FALSE(s.regions[0].contains(v2(-0.4, 0.1)));
  EXPECT_LT(estimate_collision_fraction(w, s.regions[0], 400, 7), before);
}

TEST(Refine, CutKeepsTheFreePointsItCan) {
  DiscWorld w({Eigen::Vector3d(0.5, 0.5, 0.1)});
  Polytope p = box_polytope(kLo, kHi, "box");
  p.seed = v2(0, 0);
  const std::vector<Eigen::VectorXd> knots{v2(-0.5, 0.5), v2(0.5, -0.5), v2(0.2, 0.2)};
  RefineOptions o;
  ASSERT_TRUE(cut_region(w, p, v2(0.5, 0.5), {p.seed, knots[2]}, {}, knots, o));
  EXPECT_EQ(p.faces(), 5);
  EXPECT_FALSE(p.contains(v2(0.5, 0.5)));
  for (const auto& k : knots) EXPECT_TRUE(p.contains(k)) << k.transpose();
  EXPECT_TRUE(p.contains(p.seed));
  // a "collision" with no free candidate inside the region cannot be cut
  Polytope q = box_polytope(kLo, kHi, "box");
  o.probe_radius_rad = 0.0;  // only the given candidate
  EXPECT_FALSE(cut_region(w, q, v2(0.5, 0.5), {v2(0.5, 0.52)}, {}, {}, o));
  EXPECT_EQ(q.faces(), 4);
}

TEST(Refine, ImpossibleRefinementEndsWithAStatus) {
  // one convex region holds start and goal, the disc sits on the straight line between them:
  // no cut can keep both, so the chain is lost (kNoChain), never a crash or a silent success
  DiscWorld w({Eigen::Vector3d(0.0, 0.0, 0.2)});
  RegionSet s;
  s.regions.push_back(box_polytope(kLo, kHi, "box"));
  s.regions[0].seed = v2(-0.8, 0.0);
  RefineOptions o;
  RegionChain c;
  RefineStats st;
  EXPECT_EQ(refine_chain(w, s, v2(-0.8, 0), v2(0.8, 0), o, c, st), RefineStatus::kNoChain);
  EXPECT_FALSE(st.message.empty());
  // and a cap: no cuts allowed
  RegionSet s2 = two_boxes();
  DiscWorld w2({Eigen::Vector3d(-0.4, 0.1, 0.15)});
  o.max_cuts = 0;
  RefineStats st2;
  EXPECT_EQ(refine_chain(w2, s2, v2(-0.8, 0.8), v2(0.8, 0.8), o, c, st2), RefineStatus::kCutLimit);
  EXPECT_NE(st2.message.find("collides"), std::string::npos) << st2.message;
}

TEST(Regions, CertificateSampleCount) {
  EXPECT_EQ(certificate_samples(0.01, 0.05), 300);  // ln 20 / 0.01 = 299.6
  EXPECT_EQ(certificate_samples(0.1, 0.1), 24);
  EXPECT_THROW(certificate_samples(0.0, 0.1), std::invalid_argument);
}

TEST(Regions, GrowsAroundADiscAndExcludesIt) {
  DiscWorld w({Eigen::Vector3d(0.5, 0.0, 0.2)});
  std::mt19937_64 rng(1);
  GrowOptions o;
  o.margin_rad = 0.01;
  GrowStats st;
  const Polytope p = grow_region(w, kLo, kHi, v2(-0.5, 0.0), o, rng, &st);
  EXPECT_TRUE(st.certified);
  EXPECT_TRUE(p.contains(v2(-0.5, 0.0)));
  EXPECT_GT(p.faces(), 4);  // the box plus at least one face against the disc
  // a dense grid: no point of the region is inside the disc (margin 0.01 keeps it clear)
  int inside = 0, colliding = 0;
  for (double x = -1; x <= 1; x += 0.01)
    for (double y = -1; y <= 1; y += 0.01)
      if (p.contains(v2(x, y))) {
        ++inside;
        if (std::hypot(x - 0.5, y) < 0.2) ++colliding;
      }
  EXPECT_EQ(colliding, 0);
  // it is a large region: more than half of the free box area left of the disc
  EXPECT_GT(inside, 0.5 * 201 * 100);
  // and it fits the box
  for (double x : {-1.0, 1.0})
    for (double y : {-1.0, 1.0}) EXPECT_TRUE(p.contains(v2(x, y)) == (x < 0));
}

TEST(Regions, SeedInCollisionOrOutsideIsAnError) {
  DiscWorld w({Eigen::Vector3d(0.0, 0.0, 0.3)});
  std::mt19937_64 rng(1);
  try {
    grow_region(w, kLo, kHi, v2(0.1, 0.0), {}, rng);
    FAIL();
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("in collision"), std::string::npos) << e.what();
  }
  EXPECT_THROW(grow_region(w, kLo, kHi, v2(2.0, 0.0), {}, rng), TaskError);
}

TEST(Regions, DeterministicForASeed) {
  DiscWorld w({Eigen::Vector3d(0.3, 0.3, 0.2), Eigen::Vector3d(-0.4, 0.2, 0.15)});
  std::mt19937_64 a(7), b(7);
  const Polytope p = grow_region(w, kLo, kHi, v2(0.0, -0.5), {}, a);
  const Polytope q = grow_region(w, kLo, kHi, v2(0.0, -0.5), {}, b);
  ASSERT_EQ(p.faces(), q.faces());
  EXPECT_EQ((p.a - q.a).norm(), 0.0);
  EXPECT_EQ((p.b - q.b).norm(), 0.0);
}

TEST(Regions, CoverageReachesTargetAndGraphConnects) {
  // one disc in the middle: regions must be chained around it
  DiscWorld w({Eigen::Vector3d(0.0, 0.0, 0.45)});
  std::mt19937_64 rng(3);
  CoverageOptions o;
  o.target_coverage = 0.9;
  o.time_budget_s = 20;
  const CoverageResult res = cover(w, kLo, kHi, {v2(-0.8, 0.0), v2(0.8, 0.0)}, o, rng);
  EXPECT_GE(res.coverage, 0.85) << res.stop_reason;
  EXPECT_GE(res.set.regions.size(), 3u);
  // the certificate: each region's collision fraction (2,000 independent hit-and-run samples)
  // is below epsilon (slivers of the disc are allowed; faces are tangent to the ellipsoid, not
  // to the disc)
  std::mt19937_64 check_rng(5);
  for (const auto& p : res.set.regions) {
    std::vector<Eigen::VectorXd> xs;
    hit_and_run(p, p.seed, 2000, 10, check_rng, xs);
    int hits = 0;
    for (const auto& x : xs) hits += x.norm() < 0.45 ? 1 : 0;
    EXPECT_LT(hits, 2000 * o.grow.epsilon) << p.name;
  }
  const RegionGraph g(res.set);
  const RegionChain c = g.shortest_chain(v2(-0.8, 0.0), v2(0.8, 0.0));
  ASSERT_TRUE(c.found) << c.message;
  ASSERT_EQ(c.waypoints.size(), c.regions.size() + 1);
  // every segment lies in its region (convexity: both ends inside) and avoids the disc
  for (std::size_t i = 0; i < c.regions.size(); ++i) {
    const Polytope& p = res.set.regions[static_cast<std::size_t>(c.regions[i])];
    EXPECT_TRUE(p.contains(c.waypoints[i], 1e-7));
    EXPECT_TRUE(p.contains(c.waypoints[i + 1], 1e-7));
    for (double s = 0; s <= 1; s += 0.01) {
      const Eigen::VectorXd x = c.waypoints[i] + s * (c.waypoints[i + 1] - c.waypoints[i]);
      EXPECT_GE(x.norm(), 0.45);
    }
  }
  EXPECT_GT(c.length_rad, 1.6);  // longer than the blocked straight line
}

TEST(Regions, DisconnectedRegionsReportNoChain) {
  RegionSet set;
  set.regions.push_back(box_polytope(v2(-1, -1), v2(-0.5, 1), "left"));
  set.regions.push_back(box_polytope(v2(0.5, -1), v2(1, 1), "right"));
  const RegionGraph g(set);
  EXPECT_TRUE(g.edges().empty());
  const RegionChain c = g.shortest_chain(v2(-0.8, 0), v2(0.8, 0));
  EXPECT_FALSE(c.found);
  EXPECT_NE(c.message.find("no chain"), std::string::npos) << c.message;
  EXPECT_NE(g.shortest_chain(v2(0, 0), v2(0.8, 0)).message.find("start is in no region"),
            std::string::npos);
  // overlapping boxes are connected through a point in both
  set.regions.push_back(box_polytope(v2(-0.6, -0.2), v2(0.6, 0.2), "bridge"));
  const RegionGraph g2(set);
  EXPECT_EQ(g2.edges().size(), 2u);
  const RegionChain c2 = g2.shortest_chain(v2(-0.8, 0), v2(0.8, 0));
  ASSERT_TRUE(c2.found) << c2.message;
  EXPECT_EQ(c2.regions.size(), 3u);
}

std::filesystem::path tmp(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("recede_regions_" + name);
}

TEST(Regions, YamlRoundTrip) {
  DiscWorld w({Eigen::Vector3d(0.5, 0.0, 0.2)});
  std::mt19937_64 rng(1);
  RegionSet set;
  set.scene = "disc";
  set.joint_names = {"x", "y"};
  set.regions.push_back(grow_region(w, kLo, kHi, v2(-0.5, 0.0), {}, rng));
  set.regions.back().name = "left";
  save_regions(tmp("rt.yaml"), set);
  const RegionSet back = load_regions(tmp("rt.yaml"), 2);
  ASSERT_EQ(back.regions.size(), 1u);
  EXPECT_EQ(back.regions[0].name, "left");
  EXPECT_LT((back.regions[0].a - set.regions[0].a).norm(), 1e-14);
  EXPECT_LT((back.regions[0].b - set.regions[0].b).norm(), 1e-14);
  EXPECT_EQ(back.joint_names, set.joint_names);
}

std::string load_error(const std::string& text, int dof = 2) {
  const auto f = tmp("bad.yaml");
  std::ofstream(f) << text;
  try {
    load_regions(f, dof);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Regions, BadFilesNameFileAndLine) {
  EXPECT_NE(load_error("schema: 1\nregions: []\n").find("has no regions"), std::string::npos);
  const std::string wrong_dim =
      load_error("regions:\n  - name: a\n    seed: [0, 0, 0]\n    a: [[1, 0, 0]]\n    b: [1]\n");
  EXPECT_NE(wrong_dim.find("expected 2"), std::string::npos) << wrong_dim;
  EXPECT_NE(wrong_dim.find("bad.yaml:3"), std::string::npos) << wrong_dim;
  const std::string row =
      load_error("regions:\n  - name: a\n    seed: [0, 0]\n    a: [[1, 0], [1]]\n    b: [1, 1]\n");
  EXPECT_NE(row.find("bad.yaml:4"), std::string::npos) << row;
  EXPECT_NE(load_error("regions:\n  - name: a\n    seed: [5, 0]\n    a: [[1, 0]]\n    b: [1]\n")
                .find("outside"),
            std::string::npos);
  EXPECT_NE(load_error("regions:\n  - name: a\n    seed: [0, 0]\n    a: [[1, 0]]\n    b: [.nan]\n")
                .find("bad.yaml"),
            std::string::npos);
  EXPECT_NE(load_error("regions: [{name: a, seed: [0, 0], a: [[1, 0]], b: [1]}, "
                       "{name: a, seed: [0, 0], a: [[1, 0]], b: [1]}]\n")
                .find("duplicate"),
            std::string::npos);
  EXPECT_THROW(load_regions(tmp("does_not_exist.yaml")), ConfigError);
}

TEST(Regions, PandaRegionWithFclIsCollisionFree) {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  const RobotModel robot = RobotModel::load(o);
  Obstacle box;
  box.name = "table";
  box.shape.type = ShapeType::kBox;
  box.shape.size = {0.4, 0.8, 0.05};
  box.X_WO.p = {0.5, 0.0, 0.2};
  collision::FclChecker checker(robot, Scene({box}), {});
  Eigen::VectorXd seed(7);
  seed << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  std::mt19937_64 rng(11);
  GrowOptions g;
  g.epsilon = 0.05;
  g.delta = 0.05;
  GrowStats st;
  const Polytope p =
      grow_region(checker, robot.limits().lower(), robot.limits().upper(), seed, g, rng, &st);
  EXPECT_TRUE(p.contains(seed));
  // independent check: 500 hit-and-run samples, the collision fraction is small
  std::vector<Eigen::VectorXd> xs;
  std::mt19937_64 rng2(99);
  hit_and_run(p, seed, 500, 10, rng2, xs);
  int hits = 0;
  for (const auto& x : xs) hits += checker.in_collision(JointVector(x)) ? 1 : 0;
  EXPECT_LT(hits, 0.1 * 500) << hits << " of 500 samples collide, faces " << p.faces();
  if (st.certified) {
    EXPECT_DOUBLE_EQ(p.collision_fraction_bound, 0.05);
  }
}

}  // namespace
