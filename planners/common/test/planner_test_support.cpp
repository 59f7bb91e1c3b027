#include "planner_test_support.hpp"

#include <cmath>
#include <fstream>
#include <unistd.h>  // getpid: a folder per test process (ctest -j)

#include <gtest/gtest.h>

#include <recede/controller.hpp>
#include <recede/registry.hpp>

#include "fcl_backend.hpp"

namespace recede::planners::testing {

namespace fs = std::filesystem;

namespace {
const char* kPlanarUrdf = R"(<?xml version="1.0"?>
<robot name="planar3">
  <link name="base"/>
  <link name="link1"><collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.05 0.05"/></geometry></collision></link>
  <link name="link2"><collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision></link>
  <link name="link3"><collision><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" velocity="2" effort="10"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.8" upper="2.8" velocity="2" effort="10"/></joint>
  <joint name="j3" type="revolute"><parent link="link2"/><child link="link3"/><origin xyz="0.4 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.8" upper="2.8" velocity="2" effort="10"/></joint>
</robot>)";

const char* kPandaDir = RECEDE_DATA_DIR "/panda_reference";

const char* kPandaLimits = R"(joints:
  panda_joint1: {lower: -2.8973, upper: 2.8973, velocity: 2.175, acceleration: 15, jerk: 7500, torque: 87}
  panda_joint2: {lower: -1.7628, upper: 1.7628, velocity: 2.175, acceleration: 7.5, jerk: 3750, torque: 87}
  panda_joint3: {lower: -2.8973, upper: 2.8973, velocity: 2.175, acceleration: 10, jerk: 5000, torque: 87}
  panda_joint4: {lower: -3.0718, upper: -0.0698, velocity: 2.175, acceleration: 12.5, jerk: 6250, torque: 87}
  panda_joint5: {lower: -2.8973, upper: 2.8973, velocity: 2.61, acceleration: 15, jerk: 7500, torque: 12}
  panda_joint6: {lower: -0.0175, upper: 3.7525, velocity: 2.61, acceleration: 20, jerk: 10000, torque: 12}
  panda_joint7: {lower: -2.8973, upper: 2.8973, velocity: 2.61, acceleration: 20, jerk: 10000, torque: 12}
)";
}  // namespace

RobotModel planar_arm() { return RobotModel::from_urdf_string(kPlanarUrdf, "planar3.urdf"); }

RobotModel panda() {
  const fs::path dir =
      fs::temp_directory_path() / ("recede_planner_tests_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path limits = dir / "panda_limits.yaml";
  {
    std::ofstream out(limits);
    out << kPandaLimits;
  }
  RobotLoadOptions o;
  o.urdf = fs::path(kPandaDir) / "panda.urdf";
  o.limits = limits;
  o.srdf = fs::path(kPandaDir) / "panda.srdf";
  o.package_paths = {kPandaDir};
  return RobotModel::load(o);
}

Obstacle box(const std::string& name, double x, double y, double z, double sx, double sy, double sz,
             double yaw_rad) {
  Obstacle o;
  o.name = name;
  o.shape.type = ShapeType::kBox;
  o.shape.size = Eigen::Vector3d(sx, sy, sz);
  o.X_WO = Pose::from_xyz_rpy(Eigen::Vector3d(x, y, z), Eigen::Vector3d(0, 0, yaw_rad));
  return o;
}

Scene wall_scene() { return Scene({box("wall", 0.85, 0.0, 0.0, 0.3, 0.1, 0.2)}); }

Scene thin_wall_scene() { return Scene({box("thin", 0.85, 0.0, 0.0, 0.3, 0.01, 0.2)}); }

Scene narrow_scene() {
  const double gap = 0.11, top = 1.3;
  const double h = top - gap / 2;
  return Scene({box("upper", 0.8, gap / 2 + h / 2, 0.0, 0.1, h, 0.2),
                box("lower", 0.8, -(gap / 2 + h / 2), 0.0, 0.1, h, 0.2)});
}

Scene sealed_scene() {
  const double r0 = 0.15, r1 = 1.5, a = 2.0;
  const double rc = 0.5 * (r0 + r1);
  return Scene({box("seal", rc * std::cos(a), rc * std::sin(a), 0.0, r1 - r0, 0.04, 0.2, a)});
}

Scene panda_wall_scene() {
  return Scene(
      {box("wall", 0.55, 0.0, 0.45, 0.1, 0.5, 0.9), box("floor", 0.0, 0.0, -0.06, 2, 2, 0.1)});
}

JointVector q(std::initializer_list<double> values) {
  JointVector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

std::unique_ptr<CollisionChecker> make_checker(const RobotModel& robot, const Scene& scene) {
  return std::make_unique<collision::FclChecker>(robot, scene, collision::FclOptions{});
}

void scan_plugins() {
  static bool done = false;
  if (!done) Registry::instance().scan();
  done = true;
}

void TestLogger::log(LogLevel, std::string_view message) { lines.emplace_back(message); }

ConfigNode yaml(const std::string& text) {
  if (text.empty()) return ConfigNode::make_map(SourceMark{"<test>", 0, 0}, "params");
  return parse_yaml(text, "<test>");
}

PlanningProblem Setup::problem(const JointVector& start, const JointVector& goal,
                               std::uint64_t seed) {
  PlanningProblem p;
  p.start = start;
  p.goal = goal;
  p.checker = checker.get();
  p.limits = &robot.limits();
  p.seed = seed;
  return p;
}

Setup make_setup(RobotModel robot, Scene scene) {
  Setup s{std::move(robot), std::move(scene), nullptr};
  s.checker = make_checker(s.robot, s.scene);
  return s;
}

void expect_solution(const PlanResult& result, const PlanningProblem& problem,
                     const RobotModel& robot, const Scene& scene, double resolution_rad) {
  ASSERT_EQ(result.status, PlanStatus::kSolved) << result.message;
  ASSERT_GE(result.path.size(), 2u);
  EXPECT_TRUE(result.path.front() == problem.start) << "first waypoint is not the start exactly";
  EXPECT_TRUE(result.path.back() == problem.goal) << "last waypoint is not the goal exactly";
  const auto fresh = make_checker(robot, scene);
  for (std::size_t i = 0; i < result.path.size(); ++i) {
    EXPECT_TRUE(robot.limits().contains(result.path[i])) << "waypoint " << i << " outside limits";
    if (i > 0) {
      EXPECT_TRUE(fresh->motion_valid(result.path[i - 1], result.path[i], resolution_rad))
          << "edge " << i - 1 << " collides at " << resolution_rad << " rad";
    }
  }
}

}  // namespace recede::planners::testing
