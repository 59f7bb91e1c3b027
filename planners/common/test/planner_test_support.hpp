#pragma once
// Test helpers for the planner plugins: a planar 3R arm (links 0.5, 0.4, 0.3 m along x, joints
// about z, box links 0.05 m thick), scenes built for it, the Panda reference model, a Context
// that creates plugins through the registry, and a solution checker that re-checks every edge
// with a separate FclChecker (at 0.001 rad unless told otherwise).
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/planner.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace recede {
inline void PrintTo(PlanStatus s, std::ostream* os) { *os << to_string(s); }
}  // namespace recede

namespace recede::planners::testing {

RobotModel planar_arm();
/// The Panda reference model (data/panda_reference) with the current Franka limits
/// written to a temporary limits file, and its SRDF. Skips nothing: throws if the files are gone.
RobotModel panda();

Obstacle box(const std::string& name, double x, double y, double z, double sx, double sy, double sz,
             double yaw_rad = 0.0);

/// A wall on the x axis at x in [0.7, 1.0]: swinging the extended arm from q1 = +1.2 to -1.2 hits
/// it; the arm must bend joints 2/3 to pass.
Scene wall_scene();
/// A box 1 cm thick (in y) centred at x = 0.85 m: thinner than a coarse check's sample spacing
/// (lazy checks step over it).
Scene thin_wall_scene();
/// A wall at x in [0.75, 0.85] with a slot |y| < 0.055 (30 mm clearance per side for the 0.05 m
/// link); the start (0,0,0) reaches through the slot, the goal (1.2,0,0) is outside: the arm must
/// withdraw through the slot.
Scene narrow_scene();
/// A wall from the base along the 2.0 rad direction: together with the joint-1 limit (2.9 rad)
/// it seals off every configuration with q1 > 2.0, so (2.5, 0, 0) is unreachable from (0,0,0).
Scene sealed_scene();
/// A wall in front of the Panda (for Panda tests).
Scene panda_wall_scene();

JointVector q(std::initializer_list<double> values);

std::unique_ptr<CollisionChecker> make_checker(const RobotModel& robot, const Scene& scene);

/// Scans the build tree's plugin folder (found automatically by the core) once.
void scan_plugins();

class TestLogger final : public Logger {
 public:
  void log(LogLevel level, std::string_view message) override;
  std::vector<std::string> lines;
};

/// A Context over a robot and scene; plugins are created through Registry::instance().
class TestContext final : public Context {
 public:
  TestContext(const RobotModel& robot, const Scene& scene, std::uint64_t seed = 1)
      : robot_(robot), scene_(scene), seed_(seed) {}
  const RobotModel& robot() const override { return robot_; }
  const Scene& scene() const override { return scene_; }
  std::uint64_t seed() const override { return seed_; }
  Logger& logger() override { return logger_; }
  TestLogger logger_;

 private:
  const RobotModel& robot_;
  const Scene& scene_;
  std::uint64_t seed_;
};

/// Parses a YAML map of parameters ("" = empty map).
ConfigNode yaml(const std::string& text);

/// Everything one planning test needs.
struct Setup {
  RobotModel robot;
  Scene scene;
  std::unique_ptr<CollisionChecker> checker;
  PlanningProblem problem(const JointVector& start, const JointVector& goal,
                          std::uint64_t seed = 7);
};
Setup make_setup(RobotModel robot, Scene scene);

/// gtest assertions: solved, endpoints bit-exact, waypoints inside the limits, every edge valid
/// for a separate FclChecker at resolution_rad (default 0.001 rad, the planners' default final
/// re-check resolution).
void expect_solution(const PlanResult& result, const PlanningProblem& problem,
                     const RobotModel& robot, const Scene& scene, double resolution_rad = 0.001);

}  // namespace recede::planners::testing
