#include "validate_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/pipeline.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/scene_source.hpp>
#include <recede/trajectory.hpp>
#include <recede/validator.hpp>

namespace recede::cli {

namespace fs = std::filesystem;

namespace {

class CheckContext final : public Context {
 public:
  explicit CheckContext(const RobotModel& robot) : robot_(robot) {}
  const RobotModel& robot() const override { return robot_; }
  const Scene& scene() const override { return scene_; }
  void set_scene(Scene scene) { scene_ = std::move(scene); }
  std::uint64_t seed() const override { return 1; }
  Logger& logger() override { return logger_; }
  PluginPtr<Planner> make_planner(std::string_view name, const ConfigNode&) override {
    throw PluginError("validate-trajectory creates no planners", std::string(name));
  }
  PluginPtr<Controller> make_controller(std::string_view name, const ConfigNode&) override {
    throw PluginError("validate-trajectory creates no controllers", std::string(name));
  }
  PluginPtr<CollisionChecker> make_collision(std::string_view name,
                                             const ConfigNode& params) override {
    return Registry::instance().create<CollisionChecker>(Kind::kCollision, name, params, *this);
  }

 private:
  struct Err final : Logger {
    void log(LogLevel level, std::string_view m) override {
      if (level >= LogLevel::kWarning) std::cerr << "recede: " << m << "\n";
    }
  };
  const RobotModel& robot_;
  Scene scene_;
  Err logger_;
};


std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void scan_config_plugins(const ConfigNode& config) {
  std::vector<fs::path> plugin_paths;
  if (const ConfigNode* pp = config.find("plugin_paths"))
    for (const auto& e : pp->elements()) plugin_paths.push_back(e.as_path());
  Registry::instance().scan(plugin_paths);
}

/// The link a body name ("link/geometry") belongs to.
std::string link_of(const std::string& body) { return body.substr(0, body.find('/')); }

}  // namespace

int self_collision(const SelfCollisionArgs& args) {
  if (args.samples < 1 || args.samples > 10000000)
    throw Error("self-collision: --samples must be in [1, 10000000] (got " +
                    std::to_string(args.samples) + ")",
                ExitCode::kUsage);
  const ConfigNode config = load_config(args.config, args.overrides);
  scan_config_plugins(config);
  const RobotModel robot = RobotModel::load(read_robot_section(config.at("robot")));
  CheckContext context(robot);  // empty scene: the robot alone
  ConfigNode fcl_params = ConfigNode::make_map(config.mark(), "self-collision fcl params");
  fcl_params.set("narrow_phase", ConfigNode::make_scalar("fcl", {}, ""));
  auto checker =
      Registry::instance().create<CollisionChecker>(Kind::kCollision, "fcl", fcl_params, context);
  const JointLimits& limits = robot.limits();
  std::mt19937_64 rng(args.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JointVector q(limits.dof());
  long colliding = 0;
  std::map<std::string, long> pairs;  // "link_a / link_b" -> samples reporting that pair
  for (long k = 0; k < args.samples; ++k) {
    for (int i = 0; i < q.size(); ++i)
      q[i] = limits.lower()[i] + (limits.upper()[i] - limits.lower()[i]) * unit(rng);
    if (!checker->in_collision(q)) continue;
    ++colliding;
    const DistanceResult d = checker->distance(q);
    std::string a = link_of(checker->body_name(d.body_a));
    std::string b = link_of(checker->body_name(d.body_b));
    if (b < a) std::swap(a, b);
    ++pairs[a + " / " + b];
  }
  const auto pct = [&args](long n) { return fmt(100.0 * static_cast<double>(n) / args.samples); };
  std::cout << "self-collision: " << colliding << " / " << args.samples
            << " uniform configurations within the position limits collide (" << pct(colliding)
            << " %); robot " << config.at("robot").at("urdf").as_path().string()
            << ", fresh fcl, seed " << args.seed << "\n";
  std::vector<std::pair<long, std::string>> sorted;
  for (const auto& [name, n] : pairs) sorted.emplace_back(n, name);
  std::sort(sorted.begin(), sorted.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first > y.first : x.second < y.second;
  });
  if (!sorted.empty()) std::cout << "colliding link pairs (the pair fcl reports per sample):\n";
  for (const auto& [n, name] : sorted)
    std::cout << "  " << name << ": " << n << " (" << pct(n) << " % of the samples)\n";
  return 0;
}

namespace {

/// The scene: inline obstacles or the config's scene plugin (its data are loaded here, and get
/// the bounds of a scene file).
void load_scene(const ConfigNode& config, CheckContext& context) {
  const ConfigNode* sc = config.find("scene");
  if (sc == nullptr || sc->is_null()) return;
  if (sc->has("obstacles")) {
    context.set_scene(Scene(parse_obstacles(sc->at("obstacles"))));
    return;
  }
  sc->require_keys_in({"plugin", "params"}, "'scene'");
  const ConfigNode params = sc->has("params") ? sc->at("params") : ConfigNode();
  auto source = Registry::instance().create<SceneSource>(Kind::kScene, sc->at("plugin").scalar(),
                                                         params, context);
  Scene scene = source->load();
  for (const Obstacle& o : scene.obstacles())
    if (const std::string e = obstacle_bounds_error(o); !e.empty())
      sc->fail("the scene plugin's " + e);
  context.set_scene(std::move(scene));
}

struct CheckSettings {
  ValidationOptions vo;
  ConfigNode fcl_params;
};

/// Resolution, stride and the fcl parameters: the options win over the config; both in range.
CheckSettings read_settings(const ConfigNode& config, const ValidateTrajectoryArgs& args) {
  CheckSettings s;
  s.vo.clearance_stride = 1;
  s.fcl_params = ConfigNode::make_map(config.mark(), "validation.collision.params");
  if (const ConfigNode* v = config.find("validation")) {
    if (const ConfigNode* x = v->find("resolution_rad")) {
      s.vo.resolution_rad = x->as_double();
      if (!(s.vo.resolution_rad >= kMinResolutionRad && s.vo.resolution_rad <= kMaxResolutionRad))
        x->fail("resolution_rad must be in [1e-05, 0.1] rad");
    }
    if (const ConfigNode* x = v->find("clearance_stride")) {
      const std::int64_t n = x->as_int();
      if (n < 1 || n > 1000000) x->fail("clearance_stride must be in [1, 1000000]");
      s.vo.clearance_stride = static_cast<int>(n);
    }
    if (const ConfigNode* c = v->find("collision"))  // its fcl parameters (padding...) if fcl
      if (c->has("params") && (!c->has("plugin") || c->at("plugin").scalar() == "fcl"))
        s.fcl_params = c->at("params");
  }
  if (args.resolution_rad) {
    const double r = *args.resolution_rad;
    if (!(r >= kMinResolutionRad && r <= kMaxResolutionRad))
      throw Error(
          "validate-trajectory: --resolution-rad must be in [1e-05, 0.1] rad (got " + fmt(r) + ")",
          ExitCode::kUsage);
    s.vo.resolution_rad = r;
  }
  if (args.clearance_stride) {
    const long n = *args.clearance_stride;
    if (n < 1 || n > 1000000)
      throw Error("validate-trajectory: --clearance-stride must be in [1, 1000000] (got " +
                      std::to_string(n) + ")",
                  ExitCode::kUsage);
    s.vo.clearance_stride = static_cast<int>(n);
  }
  require_exact_params("fcl", s.fcl_params);
  if (!s.fcl_params.has("narrow_phase"))  // independent of the planners' GJK: FCL's own
    s.fcl_params.set("narrow_phase", ConfigNode::make_scalar("fcl", {}, ""));
  return s;
}

/// The header row must be `t`, then q_, qd_, qdd_, jerk_ for the robot's joints in order.
void check_header(const fs::path& file, const std::vector<std::string>& joints) {
  check_input_file(file);
  std::ifstream in(file);
  std::string line;
  if (!in || !std::getline(in, line))
    throw ConfigError("cannot read the header row", {file.string(), 1, 1});
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> expected = {"t"};
  for (const char* prefix : {"q_", "qd_", "qdd_", "jerk_"})
    for (const auto& j : joints) expected.push_back(prefix + j);
  std::stringstream ss(line);
  std::string cell;
  std::size_t i = 0;
  int column = 1;
  for (; std::getline(ss, cell, ','); ++i) {
    if (i >= expected.size() || cell != expected[i])
      throw ConfigError("header column " + std::to_string(i + 1) + " is '" + cell +
                            "', expected '" + (i < expected.size() ? expected[i] : "") +
                            "' (t, then q_, qd_, qdd_, jerk_ for the robot's joints in order)",
                        {file.string(), 1, column});
    column += static_cast<int>(cell.size()) + 1;
  }
  if (i != expected.size())
    throw ConfigError("the header has " + std::to_string(i) + " columns, expected " +
                          std::to_string(expected.size()) + " (t, then q_, qd_, qdd_, jerk_ for " +
                          "the robot's joints in order)",
                      {file.string(), 1, 1});
}

/// The earliest problem of a report, with its time and what it is.
std::string first_problem(const Trajectory& traj, const ValidationReport& r,
                          const ConsistencyReport& c, const JointLimits& limits,
                          CollisionChecker& checker) {
  const double inf = std::numeric_limits<double>::infinity();
  const double tc = r.first_collision_t_s.value_or(inf);
  const double tl = r.first_limit_violation_t_s.value_or(inf);
  const double ti = c.first_t_s.value_or(inf);
  if (ti <= tc && ti <= tl) return c.first;
  if (tc <= tl) {
    std::size_t k = 0;
    while (k + 1 < traj.size() && traj[k + 1].t_s <= tc) ++k;
    JointVector q = traj[k].q;
    if (k + 1 < traj.size()) {
      const double a = (tc - traj[k].t_s) / (traj[k + 1].t_s - traj[k].t_s);
      q = traj[k].q + a * (traj[k + 1].q - traj[k].q);
    }
    const DistanceResult d = checker.distance(q);
    return "t=" + fmt(tc) + " s: collision between " + checker.body_name(d.body_a) + " and " +
           checker.body_name(d.body_b);
  }
  for (const auto& s : traj) {
    if (s.t_s != tl) continue;
    std::string what;
    (void)limit_violation(s, limits, &what);
    return "t=" + fmt(tl) + " s: " + what;
  }
  return {};
}

}  // namespace

int validate_trajectory(const ValidateTrajectoryArgs& args) {
  const ConfigNode config = load_config(args.config, args.overrides);
  scan_config_plugins(config);
  const RobotModel robot = RobotModel::load(read_robot_section(config.at("robot")));
  CheckContext context(robot);
  load_scene(config, context);
  CheckSettings settings = read_settings(config, args);
  ValidationOptions& vo = settings.vo;
  auto checker = Registry::instance().create<CollisionChecker>(Kind::kCollision, "fcl",
                                                               settings.fcl_params, context);
  if (context.scene().dynamic()) vo.scene = &context.scene();  // moving obstacles: at each time

  check_header(args.trajectory, robot.joint_names());
  const Trajectory traj = read_trajectory_csv(args.trajectory, robot.dof());
  if (traj.empty()) throw ConfigError("trajectory has no samples", {args.trajectory, 0, 0});
  if (!(std::abs(traj.front().t_s) <= 1e-6))
    throw ConfigError("the first sample must be at t = 0 (got " + fmt(traj.front().t_s) + ")",
                      {args.trajectory, 2, 1});
  const double work = validation_configurations(traj, vo.resolution_rad);
  if (work > kMaxValidationConfigurations)
    throw Error("validate-trajectory: the trajectory needs " + fmt(work) +
                    " collision checks at --resolution-rad " + fmt(vo.resolution_rad) +
                    ", above the ceiling of " + fmt(kMaxValidationConfigurations) +
                    ": raise --resolution-rad",
                ExitCode::kUsage);
  const ConsistencyReport c = check_consistency(traj, robot.limits());
  const ValidationReport r = validate_trajectory(traj, robot.limits(), *checker, vo);

  std::cout << "trajectory: " << traj.size() << " samples, t = " << fmt(traj.front().t_s) << " .. "
            << fmt(traj.back().t_s) << " s, " << r.configurations_checked
            << " configurations checked (resolution " << fmt(vo.resolution_rad)
            << " rad, fresh fcl, " << context.scene().obstacles().size() << " obstacles)\n";
  std::cout << "consistent: " << (c.consistent ? "yes" : "NO")
            << " (positions, velocities, accelerations and jerk by finite differences)\n";
  std::cout << "collision-free: " << (r.collision_free ? "yes" : "NO") << "\n";
  std::cout << "min clearance: "
            << (std::isfinite(r.min_clearance_m)
                    ? fmt(r.min_clearance_m) + " m at t = " + fmt(r.min_clearance_t_s) + " s (" +
                          r.min_clearance_between + ")"
                    : "none (nothing to hit)")
            << " (every " << vo.clearance_stride << " samples)\n";
  std::cout << "within limits: " << (r.within_limits ? "yes" : "NO") << " (max relative violation "
            << fmt(r.max_limit_violation) << ")\n";
  if (r.ok() && c.consistent) {
    std::cout << "valid\n";
    return 0;
  }
  std::cout << "first violation: " << first_problem(traj, r, c, robot.limits(), *checker) << "\n";
  return static_cast<int>(ExitCode::kTaskFailed);
}

}  // namespace recede::cli
