// Bounded inputs and outputs that never lie: file and YAML limits, obstacle bounds, the
// trajectory consistency check, atomic and checked writes, the failure metrics.json.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/pipeline.hpp>
#include <recede/scene.hpp>
#include <recede/triple_integrator.hpp>
#include <recede/validator.hpp>

namespace recede {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("recede_bounds_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(InputFiles, DevicesAndFoldersAreRefusedBeforeReading) {
  EXPECT_NE(error_of([] { (void)load_yaml_file("/dev/zero"); }).find("not a regular file"),
            std::string::npos);
  const fs::path d = temp_dir("devices");
  EXPECT_NE(error_of([&] { (void)load_config(d); }).find("not a regular file"), std::string::npos);
  std::ofstream(d / "base.yaml") << "extends: /dev/zero\n";
  const std::string e = error_of([&] { (void)load_config(d / "base.yaml"); });
  EXPECT_NE(e.find("base.yaml:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("key 'extends'"), std::string::npos) << e;
  EXPECT_NE(e.find("'/dev/zero' is not a regular file"), std::string::npos) << e;
}

TEST(InputFiles, OversizedFilesAreRefused) {
  const fs::path f = temp_dir("big") / "big.yaml";
  {
    std::ofstream out(f);
    out << "a: 1\n";
  }
  fs::resize_file(f, kMaxInputFileBytes + 1);  // sparse: no real disk use
  const std::string e = error_of([&] { (void)load_yaml_file(f); });
  EXPECT_NE(e.find("larger than 64 MiB"), std::string::npos) << e;
}

TEST(Yaml, AnAliasBombIsRefusedNamingTheFile) {
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *a" : "*a") + std::to_string(i - 1);
    text += "]\n";
  }
  const std::string e = error_of([&] { (void)parse_yaml(text, "bomb.yaml"); });
  EXPECT_NE(e.find("bomb.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("more than 1000000 nodes"), std::string::npos) << e;
  // A few aliases are fine: each use is a copy.
  const ConfigNode ok = parse_yaml("a: &x [1, 2]\nb: *x\n", "ok.yaml");
  EXPECT_EQ(ok.at("b").as_double_vector(), (std::vector<double>{1, 2}));
}

TEST(Yaml, DeepNestingIsRefused) {
  const std::string text = std::string(300, '[') + std::string(300, ']');
  EXPECT_NE(error_of([&] { (void)parse_yaml(text, "deep.yaml"); }).find("nested deeper"),
            std::string::npos);
}

TEST(Yaml, ManyKeysParseAndDuplicatesAreStillFound) {
  std::string text;
  for (int i = 0; i < 100000; ++i) text.append("k").append(std::to_string(i)).append(": 1\n");
  const ConfigNode n = parse_yaml(text, "many.yaml");
  EXPECT_EQ(n.size(), 100000u);
  ConfigNode merged = ConfigNode::make_map({}, "");
  merged.merge_from(n);
  merged.merge_from(n);
  EXPECT_EQ(merged.size(), 100000u);
  const std::string e = error_of([&] { (void)parse_yaml(text + "k7: 2\n", "dup.yaml"); });
  EXPECT_NE(e.find("dup.yaml:100001:1"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate key 'k7' (first at line 8)"), std::string::npos) << e;
}

std::string obstacle_error(const std::string& yaml) {
  return error_of([&] { (void)parse_obstacles(parse_yaml(yaml, "scene.yaml")); });
}

TEST(SceneBounds, HugeSmallFastAndFarObstaclesAreRefusedAtTheirKey) {
  std::string e = obstacle_error("- {type: box, size: [1e10, 1, 1]}\n");
  EXPECT_NE(e.find("key '[0].size'"), std::string::npos) << e;
  EXPECT_NE(e.find("at most 1000 m"), std::string::npos) << e;
  e = obstacle_error("- {type: sphere, radius: 2e3}\n");
  EXPECT_NE(e.find("key '[0].radius'"), std::string::npos) << e;
  e = obstacle_error("- {type: box, size: [1, 1, 1], position: [0, 2e4, 0]}\n");
  EXPECT_NE(e.find("key '[0].position'"), std::string::npos) << e;
  e = obstacle_error("- {type: box, size: [1, 1, 1], velocity_m_s: [1e6, 0, 0]}\n");
  EXPECT_NE(e.find("key '[0].velocity_m_s'"), std::string::npos) << e;
  EXPECT_NE(e.find("at most 100 m/s"), std::string::npos) << e;
  e = obstacle_error(
      "- {type: box, size: [1, 1, 1], waypoints: [{t_s: 0, position: [0, 0, 0]}, "
      "{t_s: 0.001, position: [10, 0, 0]}]}\n");
  EXPECT_NE(e.find("key '[0].waypoints'"), std::string::npos) << e;
  EXPECT_NE(e.find("10000 m/s"), std::string::npos) << e;
  const auto ok = parse_obstacles(
      parse_yaml("- {type: box, size: [1e3, 1, 1], velocity_m_s: [100, 0, 0]}\n", "ok.yaml"));
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(obstacle_bounds_error(ok.front()), "");
  Obstacle far = ok.front();
  far.X_WO.p.x() = 1e5;
  EXPECT_NE(obstacle_bounds_error(far).find("position"), std::string::npos);
}

JointLimits limits1() {
  JointVector lo(1), hi(1), v(1), a(1), j(1), e(1);
  lo << -3;
  hi << 3;
  v << 2;
  a << 10;
  j << 5000;
  e << 80;
  return JointLimits(lo, hi, v, a, j, e);
}

/// An honest trajectory: the triple integrator with a jerk that changes linearly in each period.
Trajectory honest(double dt, int steps) {
  Trajectory t;
  JointState x = JointState::at_rest(JointVector::Zero(1));
  for (int k = 0; k <= steps; ++k) {
    JointVector j0(1), j1(1);
    j0 << 4000 * std::sin(0.05 * k);
    j1 << 4000 * std::sin(0.05 * (k + 1));
    t.push_back({k * dt, x.q, x.qd, x.qdd, j0});
    integrate_linear_jerk(x, j0, j1, dt);
  }
  t.back().jerk.setZero();
  return t;
}

TEST(Consistency, AnHonestTrajectoryIsConsistent) {
  const ConsistencyReport r = check_consistency(honest(1e-3, 300), limits1());
  EXPECT_TRUE(r.consistent) << r.first;
}

TEST(Consistency, APositionJumpWithZeroVelocityIsFound) {
  Trajectory t = honest(1e-3, 50);
  for (std::size_t k = 30; k < t.size(); ++k) t[k].q[0] += 1.6;
  const ConsistencyReport r = check_consistency(t, limits1());
  EXPECT_FALSE(r.consistent);
  ASSERT_TRUE(r.first_t_s.has_value());
  EXPECT_NEAR(*r.first_t_s, 0.029, 1e-9);
  EXPECT_NE(r.first.find("positions and velocities disagree"), std::string::npos) << r.first;
}

TEST(Consistency, AccelerationsThatLieAboutJerkAreFound) {
  Trajectory t = honest(1e-3, 50);
  for (auto& s : t) s.jerk.setZero();
  for (std::size_t k = 20; k < t.size(); ++k) t[k].qdd[0] += 8.0;  // a step of 8000 rad/s^3
  const ConsistencyReport r = check_consistency(t, limits1());
  EXPECT_FALSE(r.consistent);
  EXPECT_NE(r.first.find("disagree"), std::string::npos) << r.first;
}

TEST(Consistency, TimeMustStartAtZeroAndIncrease) {
  Trajectory t = honest(1e-3, 10);
  for (auto& s : t) s.t_s += 1.0;
  EXPECT_NE(check_consistency(t, limits1()).first.find("not at t = 0"), std::string::npos);
}

class NeverCollides final : public CollisionChecker {
 public:
  bool do_in_collision(const JointVector&) override { return false; }
  DistanceResult do_distance(const JointVector&) override { return {}; }
  std::unique_ptr<CollisionChecker> clone() const override {
    return std::make_unique<NeverCollides>();
  }
  std::string body_name(int) const override { return "none"; }
};

TEST(Validator, ResolutionAndWorkAreBounded) {
  const Trajectory t = honest(1e-3, 10);
  NeverCollides c;
  ValidationOptions vo;
  vo.resolution_rad = 1e-12;
  EXPECT_THROW((void)validate_trajectory(t, limits1(), c, vo), std::invalid_argument);
  Trajectory jump = t;
  jump.back().q[0] = 1e300;
  EXPECT_GT(validation_configurations(jump, 1e-5), kMaxValidationConfigurations);
  vo.resolution_rad = 1e-5;
  EXPECT_NE(error_of([&] {
              (void)validate_trajectory(jump, limits1(), c, vo);
            }).find("above the ceiling"),
            std::string::npos);
}

TEST(Outputs, AtomicWritesReplaceOrKeepTheOldFile) {
  const fs::path d = temp_dir("atomic");
  write_file_atomic(d / "a.txt", "old\n");
  write_file_atomic(d / "a.txt", "new\n");
  EXPECT_EQ(read(d / "a.txt"), "new\n");
  const std::string e = error_of([&] {
    write_file_atomic(d / "a.txt", [](std::ostream& os) {
      os << "half";
      os.setstate(std::ios::badbit);  // as a full disk would
    });
  });
  EXPECT_NE(e.find("cannot write '" + (d / "a.txt").string() + "'"), std::string::npos) << e;
  EXPECT_EQ(read(d / "a.txt"), "new\n");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(d)) ++files;
  EXPECT_EQ(files, 1u);  // no temporary file left behind
}

TEST(Outputs, APartialFileOnAFullDeviceFailsNamingTheFile) {
  const fs::path d = temp_dir("full");
  std::ofstream(d / "runs.csv") << "old\n";
  fs::create_symlink("/dev/full", d / "runs.csv.partial");  // writes through it fail: ENOSPC
  PartialFile f(d / "runs.csv");
  f.stream() << "row\n";
  try {
    f.commit();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), ExitCode::kUsage);
    EXPECT_NE(std::string(e.what()).find("runs.csv.partial"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(d / "runs.csv"), "old\n");
}

TEST(Outputs, ARunFolderSaysInProgressThenTheFailure) {
  const fs::path d = temp_dir("run");
  std::ofstream(d / "metrics.json") << "{\"success\": true}\n";
  std::ofstream(d / "trajectory.csv") << "t\n";
  begin_run_output(d);
  EXPECT_NE(read(d / "metrics.json").find("\"error\": \"run in progress\""), std::string::npos);
  EXPECT_NE(read(d / "metrics.json").find("\"success\": false"), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "trajectory.csv"));
  write_failure_metrics(d, "it broke", 3);
  const std::string m = read(d / "metrics.json");
  EXPECT_NE(m.find("\"exit_code\": 3"), std::string::npos) << m;
  EXPECT_NE(m.find("\"error\": \"it broke\""), std::string::npos) << m;
}

TEST(Outputs, AnOutputFolderUnderARegularFileIsAUsageError) {
  const fs::path d = temp_dir("under_file");
  std::ofstream(d / "file") << "x";
  try {
    begin_run_output(d / "file" / "out");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), ExitCode::kUsage);
    EXPECT_NE(std::string(e.what()).find("cannot be created"), std::string::npos) << e.what();
  }
}

TEST(Validator, OnlyExactBackendsMayValidate) {
  EXPECT_TRUE(is_exact_collision_backend("fcl"));
  EXPECT_FALSE(is_exact_collision_backend("spheres"));
  const ConfigNode p = parse_yaml("{self_collision: false}", "p.yaml");
  EXPECT_NE(error_of([&] { require_exact_params("fcl", p); }).find("self_collision must be true"),
            std::string::npos);
}

}  // namespace
}  // namespace recede
