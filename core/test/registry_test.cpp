#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/controller.hpp>
#include <recede/features.hpp>
#include <recede/planner.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace recede {
namespace {

const std::string kData = RECEDE_DATA_DIR;

class TestContext final : public Context {
 public:
  TestContext()
      : robot_(RobotModel::from_urdf_string(
            "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
            "<parent link='a'/><child link='b'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' "
            "velocity='1' effort='1'/>"
            "</joint></robot>",
            "<test>")) {}
  const RobotModel& robot() const override { return robot_; }
  const Scene& scene() const override { return scene_; }
  std::uint64_t seed() const override { return 1; }
  Logger& logger() override { return logger_; }

 private:
  struct NullLogger final : Logger {
    void log(LogLevel, std::string_view) override {}
  };
  RobotModel robot_;
  Scene scene_;
  NullLogger logger_;
};

TEST(Registry, DiscoversBuildTreePlugins) {
  Registry& r = Registry::instance();
  r.scan();
  const auto all = r.list();
  auto has = [&](Kind k, const std::string& name) {
    return std::any_of(all.begin(), all.end(),
                       [&](const PluginRecord& p) { return p.kind == k && p.name == name; });
  };
  EXPECT_TRUE(has(Kind::kPlanner, "direct"));
  EXPECT_TRUE(has(Kind::kCollision, "fcl"));
  EXPECT_TRUE(has(Kind::kSimulator, "kinematic"));
  EXPECT_TRUE(has(Kind::kController, "scurve"));
  EXPECT_TRUE(has(Kind::kScene, "scene_file"));
  for (const auto& p : all) {
    EXPECT_FALSE(p.version.empty()) << p.name;
    EXPECT_FALSE(p.description.empty()) << p.name;
    EXPECT_EQ(p.library.parent_path(), std::filesystem::path(RECEDE_BUILD_PLUGIN_DIR)) << p.name;
  }
  const std::size_t before = all.size();
  r.scan();  // re-scanning adds nothing and reports no duplicates
  EXPECT_EQ(r.list().size(), before);
}

// A checker that answers every query itself; `moving` adds the MovingObstacles feature.
class PlainChecker : public CollisionChecker {
 public:
  std::unique_ptr<CollisionChecker> clone() const override {
    return std::make_unique<PlainChecker>();
  }
  std::string body_name(int) const override { return "?"; }

 private:
  bool do_in_collision(const JointVector& q) override { return q[0] > 0.5; }
  DistanceResult do_distance(const JointVector& q) override { return {0.5 - q[0], 0, 1}; }
};
class MovingChecker final : public PlainChecker, public MovingObstacles {
 public:
  void set_obstacle_poses(const std::vector<Pose>& X_WO) override { poses = X_WO.size(); }
  std::size_t poses = 0;
};
// Answers motion checks without a single in_collision call.
class SilentMotionChecker final : public PlainChecker {
  bool do_motion_valid(const JointVector&, const JointVector&, double) override { return true; }
};

TEST(Features, AreDerivedFromTheClassAndAskedForByType) {
  static_assert(features_of<PlainChecker>() == FeatureSet());
  static_assert(features_of<MovingChecker>().has(Feature::kMovingObstacles));
  static_assert(!features_of<MovingChecker>().has(Feature::kPathCost));
  MovingChecker moving;
  PlainChecker plain;
  CollisionChecker& as_checker = moving;
  EXPECT_EQ(features_in(as_checker), features_of<MovingChecker>());
  EXPECT_EQ(features_in(plain), FeatureSet());
  ASSERT_NE(feature<MovingObstacles>(as_checker), nullptr);
  feature<MovingObstacles>(as_checker)->set_obstacle_poses(std::vector<Pose>(3));
  EXPECT_EQ(moving.poses, 3u);
  EXPECT_EQ(feature<MovingObstacles>(plain), nullptr);
  EXPECT_THROW(require_feature<MovingObstacles>(plain, "checker 'x'"), PluginError);
  EXPECT_EQ(capability_list(features_of<MovingChecker>(),
                            Property::kSelfCollision | Property::kDeterministic),
            "moving_obstacles,deterministic,self_collision");
  EXPECT_EQ(capability_list(FeatureSet(), Properties()), "");
}

TEST(Features, BuiltInDescriptorsNameTheirClassesFeatures) {
  Registry& r = Registry::instance();
  r.scan();
  const PluginRecord& fcl = r.find(Kind::kCollision, "fcl");
  EXPECT_TRUE(fcl.has(Feature::kMovingObstacles));
  EXPECT_TRUE(fcl.has(Property::kSelfCollision));
  EXPECT_FALSE(fcl.has(Property::kThreadSafe));
  EXPECT_EQ(fcl.capabilities(), "moving_obstacles,self_collision,meshes,octree,padding");
  EXPECT_TRUE(r.find(Kind::kController, "mpc.point_to_point").has(Feature::kPathCost));
  EXPECT_FALSE(r.find(Kind::kController, "scurve").has(Feature::kPathCost));
  EXPECT_TRUE(r.find(Kind::kSimulator, "simbody").has(Property::kDynamic));
  TestContext ctx;
  auto checker =
      r.create<CollisionChecker>(Kind::kCollision, "fcl", parse_yaml("{}\n", "p.yaml"), ctx);
  EXPECT_EQ(features_in(*checker), fcl.features);
}

TEST(CollisionChecker, CountsEveryQueryWhateverTheBackendDoes) {
  PlainChecker c;
  JointVector q0(1), q1(1);
  q0 << 0.0;
  q1 << 0.4;
  EXPECT_FALSE(c.in_collision(q0));
  EXPECT_EQ(c.checks(), 1u);
  (void)c.distance(q0);  // not a check
  EXPECT_EQ(c.checks(), 1u);
  // The default motion check: endpoints and 3 interior samples at 0.1 rad, each counted.
  EXPECT_TRUE(c.motion_valid(q0, q1, 0.1));
  EXPECT_EQ(c.checks(), 1u + 5u);
  SilentMotionChecker silent;
  EXPECT_TRUE(silent.motion_valid(q0, q1, 0.1));
  EXPECT_EQ(silent.checks(), 1u);  // at least one
}

TEST(Command, NamedConstruction) {
  JointVector q(2);
  q << 0.5, -0.25;
  const Command hold = Command::hold(q);
  EXPECT_EQ(hold.q_ref, q);
  EXPECT_EQ(hold.jerk_begin, JointVector::Zero(2));
  EXPECT_EQ(hold.jerk_end, JointVector::Zero(2));
  EXPECT_EQ(hold.qd_ref, JointVector::Zero(2));
  EXPECT_EQ(hold.qdd_ref, JointVector::Zero(2));
  EXPECT_EQ(hold.torque_Nm.size(), 0);
  const Command zeros = Command::zeros(3);
  EXPECT_EQ(zeros.q_ref, JointVector::Zero(3));
  EXPECT_EQ(zeros.torque_Nm.size(), 0);
  const Command none = Command::none();
  EXPECT_EQ(none.jerk_begin.size() + none.q_ref.size() + none.torque_Nm.size(), 0);
  const Command jerk{.jerk_begin = q, .jerk_end = -q};
  EXPECT_EQ(jerk.jerk_end, -q);
  EXPECT_EQ(jerk.q_ref.size(), 0);
}

TEST(Registry, UnknownNameListsAvailableAndClosest) {
  Registry::instance().scan();
  try {
    (void)Registry::instance().find(Kind::kPlanner, "dirct");
    FAIL();
  } catch (const PluginError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown planner 'dirct'"), std::string::npos) << m;
    EXPECT_NE(m.find("available: "), std::string::npos) << m;
    EXPECT_NE(m.find("direct"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'direct'"), std::string::npos) << m;
    EXPECT_EQ(e.exit_code(), ExitCode::kPlugin);
  }
}

TEST(Registry, CreatesWithValidatedParamsAndKeepsLibraryAlive) {
  Registry::instance().scan();
  TestContext ctx;
  const ConfigNode params = parse_yaml("resolution_rad: 0.02\n", "p.yaml");
  PluginPtr<Planner> p =
      Registry::instance().create<Planner>(Kind::kPlanner, "direct", params, ctx);
  ASSERT_TRUE(p);
  EXPECT_EQ(p.name(), "direct");
  EXPECT_TRUE(p.library());
  const ConfigNode bad = parse_yaml("resolution: 0.02\n", "bad.yaml");
  try {
    (void)Registry::instance().create<Planner>(Kind::kPlanner, "direct", bad, ctx);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'resolution_rad'"), std::string::npos)
        << e.what();
  }
  // The object keeps working after the registry forgets its libraries.
  Registry::instance().reset();
  PlanningProblem problem;
  EXPECT_THROW((void)p->plan(problem, Termination(1.0)), std::invalid_argument);
  p = PluginPtr<Planner>();
  Registry::instance().scan();
}

TEST(Registry, RefusesFilesThatAreNotPluginLibraries) {
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "/fake.so") << "not an ELF file";
  try {
    (void)Registry::instance().load_library(dir + "/fake.so");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("fake.so"), std::string::npos) << e.what();
  }
  // A real shared library without recede plugins.
  try {
    (void)Registry::instance().load_library("/usr/lib/x86_64-linux-gnu/libyaml-cpp.so.0.7");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("exports no recede plugins"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)Registry::instance().load_library("/nonexistent/lib.so"), PluginError);
}

TEST(Registry, ScanSkipsAnUnloadableLibraryWithAWarningAndNamesIt) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "recede_registry_broken";
  fs::create_directories(dir);
  std::ofstream(dir / "libnot_elf.so") << "not an ELF file";
  Registry& r = Registry::instance();
  ::testing::internal::CaptureStderr();
  EXPECT_NO_THROW(r.scan({dir}));
  EXPECT_NO_THROW(r.scan({dir}));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("warning: skipped plugin library"), std::string::npos) << err;
  EXPECT_EQ(err.find("skipped plugin library"), err.rfind("skipped plugin library")) << err;
  const auto broken = r.broken();
  const auto it = std::find_if(broken.begin(), broken.end(), [](const BrokenLibrary& b) {
    return b.library.filename() == "libnot_elf.so";
  });
  ASSERT_NE(it, broken.end());
  EXPECT_NE(it->reason.find("not an ELF file"), std::string::npos) << it->reason;
  EXPECT_NO_THROW((void)r.find(Kind::kPlanner, "direct"));  // the others are still there
  try {
    (void)r.find(Kind::kPlanner, "not_there");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("libnot_elf.so (not a loadable shared library"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)r.load_library(dir / "libnot_elf.so"), PluginError);
  r.reset();
  r.scan();
}

TEST(Registry, SchemaDefectsAreFound) {
  ParamSchema good;
  good.real("a", 0.5, "m", 0.0, 1.0, "a real").choice("b", "x", {"x", "y"}, "a choice");
  good.string("c", "a: b", "a string that reads as YAML").path("d", "", "no path");
  EXPECT_TRUE(schema_defects(good, "p").empty());
  ParamSchema bad;
  bad.real("range", 5.0, "rad", 0.0, 1.0, "out of range");
  bad.choice("pick", "z", {"x", "y"}, "not a choice");
  bad.real("inverted", 0.0, "", 1.0, -1.0, "min > max");
  bad.integer("whole", 1, 0, 10, "fine");
  const std::vector<std::string> d = schema_defects(bad, "p");
  ASSERT_EQ(d.size(), 4u);  // inverted: both "min > max" and its default
  EXPECT_NE(d[0].find("parameter 'range': default '5' is invalid"), std::string::npos) << d[0];
  EXPECT_NE(d[0].find("out of range"), std::string::npos) << d[0];
  EXPECT_NE(d[1].find("parameter 'pick': default 'z' is invalid"), std::string::npos) << d[1];
  EXPECT_NE(d[2].find("parameter 'inverted': min > max"), std::string::npos) << d[2];
}

TEST(Registry, StagesNestAndPlannersMarkTheirPlanCalls) {
  Registry& r = Registry::instance();
  r.scan();
  std::vector<std::string> seen;
  r.set_stage_listener([&](std::string_view stage, double budget_s, double elapsed_s) {
    EXPECT_GE(elapsed_s, 0.0);
    seen.push_back(std::string(stage) + "|" + std::to_string(static_cast<int>(budget_s)));
  });
  {
    const Registry::Stage outer = r.begin_stage("outer", 5.0);
    { const Registry::Stage inner = r.begin_stage("inner", 1.0); }
  }
  const std::vector<std::string> nested = {"outer|5", "inner|1", "outer|5", "|0"};
  EXPECT_EQ(seen, nested);
  seen.clear();
  TestContext ctx;
  PluginPtr<Planner> p = r.create<Planner>(Kind::kPlanner, "direct", ConfigNode(), ctx);
  EXPECT_THROW((void)p->plan(PlanningProblem{}, Termination(2.0)), std::invalid_argument);
  const std::vector<std::string> marked = {"constructing planner 'direct'|0", "|0",
                                           "planner 'direct' plan()|2", "|0"};
  EXPECT_EQ(seen, marked);
  r.set_stage_listener({});
}

}  // namespace
}  // namespace recede
