// mpc.convex_regions on a 2-joint toy: an L-shaped union of two boxes, start and goal at its
// ends; the straight line start -> goal leaves the union. The closed loop (exact kinematic
// integration here) must stay in the union at every 1 kHz sample, keep the limits and reach the
// goal. Bad inputs: start in no region, regions of the wrong dimension, disconnected regions.
#include "convex_mpc.hpp"

#include <iostream>

#include <gtest/gtest.h>

#include <recede/collision.hpp>
#include <recede/error.hpp>
#include <recede/joint_limits.hpp>
#include <recede/triple_integrator.hpp>

#include "disc_world.hpp"

namespace {

using namespace recede;
using namespace recede::regions;

Eigen::VectorXd v2(double x, double y) {
  Eigen::VectorXd v(2);
  v << x, y;
  return v;
}

JointLimits toy_limits() {
  JointVector lo(2), hi(2), v(2), a(2), j(2);
  lo << -1, -1;
  hi << 1, 1;
  v << 1.0, 1.0;
  a << 4.0, 4.0;
  j << 40.0, 40.0;
  return JointLimits(lo, hi, v, a, j);
}

RegionSet l_shape() {
  RegionSet s;
  s.regions.push_back(box_polytope(v2(-1, -1), v2(1, -0.5), "bottom"));
  s.regions.push_back(box_polytope(v2(0.5, -1), v2(1, 1), "right"));
  // a cut face, so the regions are not only boxes
  s.regions[1].add_face(v2(-1, 1), 0.9);  // -x + y <= 0.9
  s.regions[0].seed = v2(0, -0.75);
  s.regions[1].seed = v2(0.75, 0);
  return s;
}

ControlTask task(const JointLimits& l, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  ControlTask t;
  t.start = JointState::at_rest(JointVector(a));
  t.path = {JointVector(a), JointVector(b)};
  t.limits = &l;
  t.control_period_s = 1e-3;
  return t;
}

// Both QP solvers (interior point, the default, and ADMM) take the same task around the corner.
class ConvexMpcSolver : public ::testing::TestWithParam<const char*> {};

TEST_P(ConvexMpcSolver, GoesAroundTheCornerInsideTheRegions) {
  const JointLimits l = toy_limits();
  ConvexMpcOptions o;
  o.qp_solver = GetParam();
  o.interior_margin_rad = 0.02;
  o.recalc_period_s = 0.05;
  ConvexRegionMpc c(o, l_shape(), "mpc.convex_regions");
  const ControlTask t = task(l, v2(-0.8, -0.8), v2(0.8, 0.8));
  ASSERT_NO_THROW(c.start(t)) << c.message();
  ASSERT_EQ(c.chain().size(), 2u);
  const RegionSet s = l_shape();
  JointState x = t.start;
  Command cmd;
  ControlStatus st = ControlStatus::kRunning;
  int outside = 0;
  double worst = 0;
  long k = 0;
  for (; k < 20000 && st == ControlStatus::kRunning; ++k) {
    st = c.step(k * 1e-3, x, cmd);
    if (st != ControlStatus::kRunning) break;
    integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, 1e-3);
    const Eigen::VectorXd q = x.q;
    if (!s.regions[0].contains(q, 1e-9) && !s.regions[1].contains(q, 1e-9)) ++outside;
    worst = std::max(worst, l.worst_violation(x));
  }
  EXPECT_EQ(st, ControlStatus::kFinished) << c.message();
  EXPECT_EQ(outside, 0) << c.message();
  EXPECT_LE(worst, 1e-9);
  EXPECT_LT((x.q - JointVector(v2(0.8, 0.8))).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_FALSE(c.solve_times_s().empty());
  std::cerr << c.message() << "\n";
  EXPECT_NE(c.message().find("solve_time_median_s="), std::string::npos);
  EXPECT_NE(c.message().find(std::string("qp_solver ") + GetParam()), std::string::npos);
}
INSTANTIATE_TEST_SUITE_P(Solvers, ConvexMpcSolver, ::testing::Values("ipm", "admm"));

using recede::regions::testing::DiscWorld;

PluginPtr<CollisionChecker> discs(std::vector<Eigen::Vector3d> d) {
  return PluginPtr<CollisionChecker>(std::make_unique<DiscWorld>(std::move(d)), nullptr, "discs");
}

// A disc inside the bottom region, near the inner corner the motion cuts: the region "contains
// an obstacle". With refinement the controller cuts it out (chain segments, the first plan, the
// closed loop) and the executed closed loop is collision-free, in the refined regions, at the
// goal; the refined regions still contain their seeds, the start and the goal.
TEST(ConvexMpc, RefinementCutsTheObstacleOutOfTheMotion) {
  const JointLimits l = toy_limits();
  const std::vector<Eigen::Vector3d> d{Eigen::Vector3d(0.3, -0.6, 0.08)};
  ConvexMpcOptions o;
  o.interior_margin_rad = 0.02;
  o.recalc_period_s = 0.05;
  RegionSet set = l_shape();
  set.margin_rad = 0.01;
  set.regions[0].seed = v2(0.25, -0.95);
  ConvexRegionMpc c(o, set, "mpc.convex_regions");
  c.set_collision_check(discs(d));
  const ControlTask t = task(l, v2(-0.8, -0.8), v2(0.8, 0.8));
  ASSERT_NO_THROW(c.start(t)) << c.message();
  const std::string msg = c.message();
  std::cerr << msg << "\n";
  ASSERT_NE(msg.find("refine_cuts="), std::string::npos) << msg;
  EXPECT_GE(std::atoi(msg.c_str() + msg.find("refine_cuts=") + 12), 1) << msg;
  const RegionSet& r = c.regions();
  EXPECT_GT(r.regions[0].faces(), 4);
  for (const Polytope& p : r.regions) EXPECT_TRUE(p.contains(p.seed)) << p.name;
  EXPECT_TRUE(r.regions[0].contains(v2(-0.8, -0.8)));
  EXPECT_TRUE(r.regions[1].contains(v2(0.8, 0.8)));
  DiscWorld w(d);
  JointState x = t.start;
  Command cmd;
  ControlStatus st = ControlStatus::kRunning;
  int collisions = 0;
  double worst = 0;
  for (long k = 0; k < 20000 && st == ControlStatus::kRunning; ++k) {
    st = c.step(k * 1e-3, x, cmd);
    if (st != ControlStatus::kRunning) break;
    integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, 1e-3);
    if (w.in_collision(x.q)) ++collisions;
    worst = std::max(worst, l.worst_violation(x));
  }
  EXPECT_EQ(st, ControlStatus::kFinished) << c.message();
  EXPECT_EQ(collisions, 0) << c.message();
  EXPECT_LE(worst, 1e-9);
  EXPECT_LT((x.q - JointVector(v2(0.8, 0.8))).cwiseAbs().maxCoeff(), 1e-4);
}

// A small disc inside the bottom region that the chain's segments miss (5.5 cm) but the MPC's
// motion (which bows below the chain there) would clip: the first plan / closed-loop check finds
// it, the cut takes it out, the executed motion is collision-free.
TEST(ConvexMpc, RefinementCutsWhereTheMotionRuns) {
  const JointLimits l = toy_limits();
  const std::vector<Eigen::Vector3d> d{Eigen::Vector3d(0.1, -0.665, 0.035)};
  ConvexMpcOptions o;
  o.interior_margin_rad = 0.02;
  o.recalc_period_s = 0.05;
  RegionSet set = l_shape();
  set.margin_rad = 0.01;
  ConvexRegionMpc c(o, set, "mpc.convex_regions");
  c.set_collision_check(discs(d));
  const ControlTask t = task(l, v2(-0.8, -0.8), v2(0.8, 0.8));
  ASSERT_NO_THROW(c.start(t)) << c.message();
  const std::string msg = c.message();
  std::cerr << msg << "\n";
  DiscWorld w(d);
  JointState x = t.start;
  Command cmd;
  ControlStatus st = ControlStatus::kRunning;
  int collisions = 0;
  for (long k = 0; k < 20000 && st == ControlStatus::kRunning; ++k) {
    st = c.step(k * 1e-3, x, cmd);
    if (st != ControlStatus::kRunning) break;
    integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, 1e-3);
    if (w.in_collision(x.q)) ++collisions;
  }
  EXPECT_EQ(st, ControlStatus::kFinished) << c.message();
  EXPECT_EQ(collisions, 0) << c.message();
  ASSERT_NE(msg.find("refine_cuts="), std::string::npos) << msg;
  EXPECT_GE(std::atoi(msg.c_str() + msg.find("refine_cuts=") + 12), 1) << msg;
  EXPECT_NE(msg.find("motion collides"), std::string::npos) << msg;  // plan or closed loop
  for (const Polytope& p : c.regions().regions) EXPECT_TRUE(p.contains(p.seed)) << p.name;
}

// An obstacle no cut can take out (it covers the only way from the start's region to the goal's)
// and a cut cap of 0: a TaskError naming the refinement status, never a crash or a motion.
TEST(ConvexMpc, RefinementThatCannotSucceedIsAClearError) {
  const JointLimits l = toy_limits();
  ConvexMpcOptions o;
  o.interior_margin_rad = 0.02;
  {
    ConvexRegionMpc c(o, l_shape(), "mpc.convex_regions");
    // covers the whole overlap of the two regions
    c.set_collision_check(discs({Eigen::Vector3d(0.75, -0.75, 0.4)}));
    try {
      c.start(task(l, v2(-0.8, -0.8), v2(0.8, 0.8)));
      FAIL() << c.message();
    } catch (const TaskError& e) {
      EXPECT_NE(std::string(e.what()).find("refinement failed"), std::string::npos) << e.what();
    }
  }
  {
    o.refine_max_cuts = 0;
    ConvexRegionMpc c(o, l_shape(), "mpc.convex_regions");
    c.set_collision_check(discs({Eigen::Vector3d(0.3, -0.6, 0.08)}));
    try {
      c.start(task(l, v2(-0.8, -0.8), v2(0.8, 0.8)));
      FAIL() << c.message();
    } catch (const TaskError& e) {
      EXPECT_NE(std::string(e.what()).find("refinement failed (cut_limit"), std::string::npos)
          << e.what();
    }
  }
}

TEST(ConvexMpc, BadInputIsAClearError) {
  const JointLimits l = toy_limits();
  {
    ConvexRegionMpc c({}, l_shape(), "mpc.convex_regions");
    try {
      c.start(task(l, v2(-0.8, 0.8), v2(0.8, 0.8)));  // top-left: in no region
      FAIL();
    } catch (const TaskError& e) {
      EXPECT_NE(std::string(e.what()).find("start is in no region"), std::string::npos) << e.what();
    }
  }
  {
    RegionSet three;
    Eigen::VectorXd lo = Eigen::VectorXd::Constant(3, -1), hi = Eigen::VectorXd::Constant(3, 1);
    three.regions.push_back(box_polytope(lo, hi, "cube"));
    ConvexRegionMpc c({}, three, "mpc.convex_regions");
    try {
      c.start(task(l, v2(-0.8, -0.8), v2(0.8, -0.8)));
      FAIL();
    } catch (const TaskError& e) {
      EXPECT_NE(std::string(e.what()).find("dimension 3"), std::string::npos) << e.what();
    }
  }
  {
    RegionSet apart;
    apart.regions.push_back(box_polytope(v2(-1, -1), v2(-0.5, 1), "left"));
    apart.regions.push_back(box_polytope(v2(0.5, -1), v2(1, 1), "right"));
    ConvexRegionMpc c({}, apart, "mpc.convex_regions");
    try {
      c.start(task(l, v2(-0.8, 0), v2(0.8, 0)));
      FAIL();
    } catch (const TaskError& e) {
      EXPECT_NE(std::string(e.what()).find("no chain"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
