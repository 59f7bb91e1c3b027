#pragma once
// Conformance harness: the result of one case, the reference robot (the project's Panda), the
// reference scenes, a Context for the plugin under test, and factories for the reference
// implementations (`fcl` checker, `kinematic` simulator), which are made through the Registry so
// that this header needs only the recede::core API. Header-only: out-of-tree plugins reuse it.
// Units: SI, radians; frames: W = robot base.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/controller.hpp>
#include <recede/planner.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/scene_source.hpp>
#include <recede/simulator.hpp>

namespace recede::conformance {

enum class Outcome { kPass, kFail, kSkip };
inline const char* to_string(Outcome o) noexcept {
  return o == Outcome::kPass ? "PASS" : o == Outcome::kFail ? "FAIL" : "SKIP";
}

struct CaseResult {
  Outcome outcome = Outcome::kPass;
  std::string message;
};
inline CaseResult pass(std::string message = {}) { return {Outcome::kPass, std::move(message)}; }
inline CaseResult fail(std::string message) { return {Outcome::kFail, std::move(message)}; }
inline CaseResult skip(std::string message) { return {Outcome::kSkip, std::move(message)}; }

/// Thrown inside a case body to end it with a result (e.g. a skip from a helper).
struct CaseEnd {
  CaseResult result;
};

/// Suite sizes and budgets (kept small, so that one plugin's suite stays quick).
struct SuiteOptions {
  int configurations_per_scene = 2000;  ///< collision agreement
  /// Obstacle clearance (by the reference) beyond which a configuration free of collisions
  /// (self-collision included) is free by a wide margin [m]: a checker reporting a collision
  /// there is wrong, not conservative ...
  double wide_margin_m = 0.05;
  /// ... beyond this share of those configurations (a conservative model may cover some).
  double max_false_collision_share = 0.10;
  int distance_configurations = 200;
  double fine_resolution_rad = 0.001;  ///< independent edge check of planner paths
  double planner_time_limit_s = 2.0;   ///< for the reference problems
  /// For the wall and narrow-passage problems of a planner that declares
  /// probabilistically_complete (it must solve them within this limit).
  double complete_time_limit_s = 5.0;
  double time_limit_rel_slack = 0.10;    ///< respects its time limit within 10 % ...
  double time_limit_abs_slack_s = 0.05;  ///< ... plus this
  double rss_growth_limit_mb = 8.0;      ///< construct/destroy 100 times
  std::uint64_t seed = 7;
  /// Values for parameters without a default (key -> YAML text), from `--set`.
  std::map<std::string, std::string> set_params;
  std::filesystem::path scratch_dir;  ///< for scene files written by the suite
  /// Scene fixtures (`--scene-fixtures DIR`): DIR/<plugin name>/fixtures.yaml, or
  /// DIR/fixtures.yaml, lists the reference and malformed files of a scene plugin's own format
  /// (see scene_suite.hpp). Empty or no manifest: the suite writes recede scene YAML files.
  std::filesystem::path scene_fixtures;
};

/// The files of a robot description folder: *.urdf (not *spherized*), limits.yaml, *.srdf.
inline RobotLoadOptions robot_files(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  RobotLoadOptions o;
  std::error_code ec;
  if (fs::exists(dir / "panda.urdf")) o.urdf = dir / "panda.urdf";
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir, ec)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (const auto& p : entries) {
    const std::string n = p.filename().string();
    if (o.urdf.empty() && p.extension() == ".urdf" && n.find("spher") == std::string::npos)
      o.urdf = p;
    if (o.srdf.empty() && p.extension() == ".srdf") o.srdf = p;
  }
  if (fs::exists(dir / "limits.yaml")) o.limits = dir / "limits.yaml";
  o.package_paths = {dir};
  if (o.urdf.empty())
    throw ConfigError("no URDF in the reference robot folder '" + dir.string() + "'", {});
  return o;
}

/// Captures plugin log lines (the suite prints them only when a case fails).
class CaptureLogger final : public Logger {
 public:
  void log(LogLevel level, std::string_view message) override {
    if (level >= LogLevel::kWarning) lines_.emplace_back(message);
  }
  const std::vector<std::string>& lines() const noexcept { return lines_; }

 private:
  std::vector<std::string> lines_;
};

/// The plugin's window on the suite: one per created object (scene and seed fixed at creation).
class TestContext final : public Context {
 public:
  TestContext(const RobotModel& robot, const Scene& scene, std::uint64_t seed)
      : robot_(robot), scene_(scene), seed_(seed) {}
  const RobotModel& robot() const override { return robot_; }
  const Scene& scene() const override { return scene_; }
  std::uint64_t seed() const override { return seed_; }
  Logger& logger() override { return logger_; }

 private:
  const RobotModel& robot_;
  Scene scene_;
  std::uint64_t seed_;
  CaptureLogger logger_;
};

inline JointVector jv(std::initializer_list<double> values) {
  JointVector q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double v : values) q[i++] = v;
  return q;
}

inline Obstacle box(std::string name, Eigen::Vector3d size, Eigen::Vector3d p_W) {
  Obstacle o;
  o.name = std::move(name);
  o.shape.type = ShapeType::kBox;
  o.shape.size = size;
  o.X_WO.p = p_W;
  return o;
}
inline Obstacle sphere(std::string name, double radius, Eigen::Vector3d p_W) {
  Obstacle o;
  o.name = std::move(name);
  o.shape.type = ShapeType::kSphere;
  o.shape.radius = radius;
  o.X_WO.p = p_W;
  return o;
}
inline Obstacle cylinder(std::string name, double radius, double length, Eigen::Vector3d p_W) {
  Obstacle o;
  o.name = std::move(name);
  o.shape.type = ShapeType::kCylinder;
  o.shape.radius = radius;
  o.shape.length = length;
  o.X_WO.p = p_W;
  return o;
}

/// The reference scenes (Panda base frame; the base stands on the floor at the origin).
enum class SceneId { kEmpty, kBoxes, kShelf, kWall, kNarrow, kClosed };
inline const char* to_string(SceneId id) noexcept {
  static const char* names[] = {"empty", "boxes", "shelf", "wall", "narrow", "closed"};
  return names[static_cast<int>(id)];
}

/// The reference scenes' support surfaces: the base stands on them, about 1 cm away.
inline bool is_support(const Obstacle& o) { return o.name == "table" || o.name == "floor"; }

inline Scene reference_scene(SceneId id) {
  using V = Eigen::Vector3d;
  Scene s;
  switch (id) {
    case SceneId::kEmpty:
      break;
    case SceneId::kBoxes:  // boxes near the arm
      s.add(box("table", V(1.2, 1.2, 0.04), V(0.3, 0.0, -0.03)));
      s.add(box("box_front", V(0.15, 0.15, 0.15), V(0.5, 0.2, 0.3)));
      s.add(box("post_right", V(0.1, 0.1, 0.5), V(0.3, -0.45, 0.45)));
      s.add(sphere("ball", 0.1, V(-0.3, 0.4, 0.6)));
      s.add(cylinder("can", 0.05, 0.3, V(0.45, -0.1, 0.8)));
      break;
    case SceneId::kShelf: {  // a cluttered shelf in front of the arm
      const double x0 = 0.75;
      s.add(box("shelf_back", V(0.02, 0.9, 1.2), V(x0 + 0.2, 0.0, 0.6)));
      s.add(box("shelf_left", V(0.4, 0.02, 1.2), V(x0, 0.45, 0.6)));
      s.add(box("shelf_right", V(0.4, 0.02, 1.2), V(x0, -0.45, 0.6)));
      for (int k = 0; k < 4; ++k)
        s.add(
            box("shelf_board" + std::to_string(k), V(0.4, 0.9, 0.02), V(x0, 0.0, 0.1 + 0.33 * k)));
      s.add(cylinder("bottle0", 0.03, 0.2, V(x0 - 0.1, 0.2, 0.21)));
      s.add(cylinder("bottle1", 0.03, 0.2, V(x0 - 0.05, -0.15, 0.54)));
      s.add(box("carton0", V(0.1, 0.15, 0.12), V(x0 - 0.08, -0.25, 0.17)));
      s.add(box("carton1", V(0.12, 0.1, 0.15), V(x0 - 0.1, 0.1, 0.505)));
      s.add(sphere("apple", 0.04, V(x0 - 0.12, 0.0, 0.86)));
      s.add(box("floor", V(2.0, 2.0, 0.02), V(0.0, 0.0, -0.02)));
      break;
    }
    case SceneId::kWall:  // a post in front: the straight joint-space path sweeps through it
      s.add(box("wall", V(0.3, 0.05, 0.7), V(0.55, 0.0, 0.35)));
      break;
    case SceneId::kNarrow:  // a wall with a 0.25 m slot
      s.add(box("wall_low", V(0.6, 0.05, 0.3), V(0.6, 0.0, 0.15)));
      s.add(box("wall_high", V(0.6, 0.05, 0.8), V(0.6, 0.0, 0.95)));
      break;
    case SceneId::kClosed: {
      // The elbow (panda_joint4's origin) always lies on the sphere of radius 0.3266 m about
      // the shoulder (0, 0, 0.333). Cubes cover that sphere except a window at the start's elbow
      // (-y side) and one at the goal's elbow (+y side): the elbow cannot get from one window
      // to the other without passing through an obstacle, so no path exists.
      const V shoulder(0.0, 0.0, 0.333);
      const double r = 0.3266, cube = 0.09, kWindow = 0.25;
      int k = 0;
      for (double el = -0.55; el <= 1.5708 + 1e-9; el += 0.2) {
        const double ring = r * std::cos(el);
        const int n = std::max(1, static_cast<int>(std::ceil(2 * M_PI * ring / (cube * 0.8))));
        for (int i = 0; i < n; ++i) {
          const double az = 2 * M_PI * i / n;
          const V p = shoulder + V(ring * std::cos(az), ring * std::sin(az), r * std::sin(el));
          const V win_a = shoulder + r * V(0.0, -1.0, 0.0).normalized();
          const V win_b = shoulder + r * V(0.0, 1.0, 0.0).normalized();
          if ((p - win_a).norm() < kWindow || (p - win_b).norm() < kWindow) continue;
          s.add(box("cage" + std::to_string(k++), V(cube, cube, cube), p));
        }
      }
      break;
    }
  }
  return s;
}

/// Writes a scene as a recede scene file (the format of load_scene_file).
inline void write_scene_file(const Scene& scene, const std::filesystem::path& file) {
  std::ofstream out(file);
  out << "frame: base\nobstacles:\n";
  if (scene.empty()) out << "  []\n";
  for (const auto& o : scene.obstacles()) {
    const Eigen::Quaterniond q(o.X_WO.R);
    out << "  - {name: " << o.name << ", type: " << to_string(o.shape.type);
    if (o.shape.type == ShapeType::kBox)
      out << ", size: [" << o.shape.size.x() << ", " << o.shape.size.y() << ", " << o.shape.size.z()
          << "]";
    if (o.shape.type != ShapeType::kBox) out << ", radius: " << o.shape.radius;
    if (o.shape.type == ShapeType::kCylinder || o.shape.type == ShapeType::kCapsule)
      out << ", length: " << o.shape.length;
    out << ", position: [" << o.X_WO.p.x() << ", " << o.X_WO.p.y() << ", " << o.X_WO.p.z() << "]"
        << ", orientation_xyzw: [" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w()
        << "]}\n";
  }
}

/// Everything a case needs. One Harness per case (each case runs in its own child process).
class Harness final {
 public:
  Harness(PluginRecord subject, const RobotModel& robot, SuiteOptions options)
      : subject_(std::move(subject)), robot_(robot), options_(std::move(options)) {}

  const PluginRecord& subject() const noexcept { return subject_; }
  const RobotModel& robot() const noexcept { return robot_; }
  const SuiteOptions& options() const noexcept { return options_; }
  int dof() const noexcept { return robot_.dof(); }
  const JointLimits& limits() const noexcept { return robot_.limits(); }

  ParamSchema schema() const { return Registry::instance().schema(subject_.kind, subject_.name); }

  /// The params map for the subject: defaults, plus --set values and suite-provided values for
  /// required parameters (a scene plugin's required path gets `scene_file`). Ends the case with
  /// SKIP when a required parameter has no value.
  ConfigNode default_params(const std::filesystem::path& scene_file = {}) const {
    ConfigNode m = ConfigNode::make_map({"<conformance>", 0, 0}, "params");
    const ParamSchema sch = schema();
    for (const auto& spec : sch.specs()) {
      auto it = options_.set_params.find(spec.name);
      if (it != options_.set_params.end()) {
        ConfigNode v = parse_yaml(it->second, "<--set " + spec.name + ">");
        m.set(spec.name, v);
      } else if (spec.required && spec.type == ParamType::kPath && !scene_file.empty()) {
        m.set(spec.name,
              ConfigNode::make_scalar(scene_file.string(), {"<conformance>", 0, 0}, spec.name));
      } else if (spec.required) {
        throw CaseEnd{skip("required parameter '" + spec.name + "' has no default: pass --set " +
                           spec.name + "=VALUE")};
      }
    }
    return m;
  }

  /// Creates the subject (or any plugin of kind T) with `params`, `scene` and `seed`.
  template <class T>
  PluginPtr<T> make(const ConfigNode& params, const Scene& scene = {}, std::uint64_t seed = 1) {
    return make_named<T>(subject_.kind, subject_.name, params, scene, seed);
  }
  template <class T>
  PluginPtr<T> make_named(Kind kind, const std::string& name, const ConfigNode& params,
                          const Scene& scene, std::uint64_t seed) {
    contexts_.push_back(std::make_unique<TestContext>(robot_, scene, seed));
    return Registry::instance().create<T>(kind, name, params, *contexts_.back());
  }
  /// The subject with default parameters.
  template <class T>
  PluginPtr<T> make_default(const Scene& scene = {}, std::uint64_t seed = 1) {
    return make<T>(default_params(), scene, seed);
  }

  /// An independent FCL checker (the reference; default parameters, self-collision on).
  PluginPtr<CollisionChecker> reference_checker(const Scene& scene) {
    return make_named<CollisionChecker>(Kind::kCollision, "fcl", ConfigNode::make_map({}, "params"),
                                        scene, 1);
  }
  /// The reference without self-collision and without the surface the robot stands on: its
  /// distance() is the clearance to the other obstacles (infinite when there are none).
  PluginPtr<CollisionChecker> reference_obstacle_checker(const Scene& scene) {
    ConfigNode params = ConfigNode::make_map({}, "params");
    params.set("self_collision", ConfigNode::make_scalar("false", {}, "params.self_collision"));
    std::vector<Obstacle> others;
    for (const auto& o : scene.obstacles())
      if (!is_support(o)) others.push_back(o);
    return make_named<CollisionChecker>(Kind::kCollision, "fcl", params, Scene(others), 1);
  }
  /// The reference kinematic simulator.
  PluginPtr<Simulator> reference_simulator() {
    return make_named<Simulator>(Kind::kSimulator, "kinematic", ConfigNode::make_map({}, "params"),
                                 Scene{}, 1);
  }

  /// Uniformly random configurations within the limits.
  std::vector<JointVector> random_configurations(int count, std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::vector<JointVector> out;
    out.reserve(static_cast<std::size_t>(count));
    for (int k = 0; k < count; ++k) {
      JointVector q(dof());
      for (int i = 0; i < dof(); ++i)
        q[i] =
            std::uniform_real_distribution<double>(limits().lower()[i], limits().upper()[i])(rng);
      out.push_back(q);
    }
    return out;
  }

  /// Position of a link's origin in W at q.
  Eigen::Vector3d link_position(const JointVector& q, const std::string& link) const {
    std::vector<Pose> X(static_cast<std::size_t>(robot_.num_links()));
    robot_.forward_kinematics(q, X);
    const int i = robot_.link_index(link);
    return i < 0 ? Eigen::Vector3d::Zero() : X[static_cast<std::size_t>(i)].p;
  }

  std::filesystem::path scratch(const std::string& name) const {
    std::filesystem::create_directories(options_.scratch_dir);
    return options_.scratch_dir / name;
  }

 private:
  PluginRecord subject_;
  const RobotModel& robot_;
  SuiteOptions options_;
  std::deque<std::unique_ptr<TestContext>> contexts_;
};

/// One conformance case: applies to `kind` (all kinds when any_kind), runs in its own process.
struct Case {
  std::string name;  ///< "<group>.<case>", e.g. "planner.wall"
  bool any_kind = false;
  Kind kind = Kind::kPlanner;
  CaseResult (*run)(Harness& h) = nullptr;
  bool applies_to(Kind k) const noexcept { return any_kind || kind == k; }
};

/// Formats a joint vector for messages.
inline std::string str(const JointVector& q) {
  std::string s = "[";
  char buf[32];
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.4g", i ? ", " : "", q[i]);
    s += buf;
  }
  return s + "]";
}

}  // namespace recede::conformance
