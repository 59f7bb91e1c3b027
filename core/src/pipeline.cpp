// The pipeline runner behind `recede run` and `recede validate`.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <system_error>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/controller.hpp>
#include <recede/pipeline.hpp>
#include <recede/planner.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/scene_source.hpp>
#include <recede/scene_stream.hpp>
#include <recede/simulator.hpp>
#include <recede/trajectory.hpp>
#include <recede/validator.hpp>

#include "online.hpp"
#include "preflight.hpp"

namespace recede {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kTopKeys = {"schema",       "name",       "description", "seed",
                                           "plugin_paths", "robot",      "scene",       "task",
                                           "planner",      "controller", "collision",   "simulator",
                                           "execution",    "validation", "online"};

class StderrLogger final : public Logger {
 public:
  explicit StderrLogger(bool quiet) : quiet_(quiet) {}
  void log(LogLevel level, std::string_view message) override {
    if (quiet_ && level < LogLevel::kWarning) return;
    static const char* names[] = {"debug", "info", "warning", "error"};
    std::cerr << "[recede " << names[static_cast<int>(level)] << "] " << message << "\n";
  }

 private:
  bool quiet_;
};

/// The plugins' window on the run.
class RunContext final : public Context {
 public:
  RunContext(const RobotModel& robot, const Scene& scene, std::uint64_t seed, Logger& logger)
      : robot_(robot), scene_(&scene), seed_(seed), logger_(logger) {}
  const RobotModel& robot() const override { return robot_; }
  const Scene& scene() const override { return *scene_; }
  void set_scene(const Scene& scene) { scene_ = &scene; }
  std::uint64_t seed() const override { return seed_; }
  Logger& logger() override { return logger_; }

 private:
  const RobotModel& robot_;
  const Scene* scene_;
  std::uint64_t seed_;
  Logger& logger_;
};

struct Stage {
  std::string plugin;
  ConfigNode params;
  const ConfigNode* node = nullptr;
};

Stage read_stage(const ConfigNode& config, const std::string& key,
                 const std::string& default_plugin,
                 const std::vector<std::string>& extra_keys = {}) {
  Stage s;
  s.node = config.find(key);
  s.plugin = default_plugin;
  s.params = ConfigNode::make_map(config.mark(), key + ".params");
  if (s.node == nullptr || s.node->is_null()) {
    if (default_plugin.empty()) config.fail("missing required section '" + key + "'");
    return s;
  }
  std::vector<std::string> allowed = {"plugin", "params"};
  allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
  s.node->require_keys_in(allowed, "'" + key + "'");
  if (const ConfigNode* p = s.node->find("plugin")) {
    s.plugin = p->scalar();
  } else if (default_plugin.empty()) {
    s.node->fail("'" + key + "' needs 'plugin: NAME'");
  }
  if (const ConfigNode* p = s.node->find("params")) s.params = *p;
  return s;
}

JointVector read_configuration(const ConfigNode& n, const RobotModel& robot, const char* what) {
  JointVector q(robot.dof());
  if (n.is_scalar()) {  // a named state, checked against the limits in force like a vector
    const auto& states = robot.named_states();
    const auto it = std::find_if(states.begin(), states.end(),
                                 [&](const auto& state) { return state.first == n.scalar(); });
    if (it == states.end())
      n.fail(std::string(what) + " '" + n.scalar() + "' is not a named state of the robot's SRDF");
    q = it->second;
  } else {
    const std::vector<double> v = n.as_double_vector();
    if (static_cast<int>(v.size()) != robot.dof())
      n.fail(std::string(what) + " has " + std::to_string(v.size()) +
             " values but the robot has " + std::to_string(robot.dof()) + " joints");
    for (int i = 0; i < robot.dof(); ++i) q[i] = v[static_cast<std::size_t>(i)];
  }
  if (!robot.limits().contains(q, 1e-9)) {
    std::string detail;
    for (int i = 0; i < robot.dof(); ++i)
      if (q[i] < robot.limits().lower()[i] - 1e-9 || q[i] > robot.limits().upper()[i] + 1e-9)
        detail += " joint " + std::to_string(i + 1) + " = " + std::to_string(q[i]) + " not in [" +
                  std::to_string(robot.limits().lower()[i]) + ", " +
                  std::to_string(robot.limits().upper()[i]) + "];";
    n.fail(std::string(what) + " is outside the joint limits:" + detail);
  }
  return q;
}

/// Everything built from a config before anything runs.
struct Setup {
  std::optional<RobotModel> robot;
  Scene scene;
  std::uint64_t seed = 0;
  JointVector start, goal;
  double planning_time_s = 10.0;
  double control_period_s = 1e-3;
  double max_duration_s = 60.0;
  double goal_tolerance_rad = 1e-3;
  double goal_velocity_tolerance = 1e-3;
  double settle_time_s = 2.0;   ///< after the controller finishes, hold the goal this long at most
  bool preflight_check = true;  ///< check the controller's predicted motion before executing it
  int preflight_replans = 2;    ///< new plans (new seeds) after a predicted collision
  double validation_resolution_rad = 0.005;
  int clearance_stride = 10;
  Stage scene_stage, collision, planner, controller, simulator, validation_collision;
  std::vector<Stage> validation_additional;  ///< approximate checkers that only add verdicts
  bool scene_from_plugin = false;
  online::Settings online;  ///< used when the scene has moving obstacles
};

std::string num_text(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

/// A real in [lo, hi]; the message names the key, the range and the value.
double real_in(const ConfigNode& v, double lo, double hi, const std::string& key,
               const char* unit) {
  const double x = v.as_double();
  if (!(x >= lo && x <= hi))
    v.fail(key + " must be in [" + num_text(lo) + ", " + num_text(hi) + "] " + unit + " (got " +
           v.scalar() + ")");
  return x;
}

/// A real in (0, hi].
double positive_up_to(const ConfigNode& v, double hi, const std::string& key, const char* unit) {
  const double x = v.as_double();
  if (!(x > 0 && x <= hi))
    v.fail(key + " must be in (0, " + num_text(hi) + "] " + unit + " (got " + v.scalar() + ")");
  return x;
}

std::uint64_t read_seed(const ConfigNode& config) {
  const ConfigNode* v = config.find("seed");
  if (v == nullptr) return 1;
  const std::int64_t seed = v->as_int();
  if (seed < 0 || static_cast<std::uint64_t>(seed) > kMaxSeed)
    v->fail("seed must be in [0, 2^53 = 9007199254740992] (got " + v->scalar() + ")");
  return static_cast<std::uint64_t>(seed);
}

RobotModel read_robot(const ConfigNode& config) {
  return RobotModel::load(read_robot_section(config.at("robot")));
}

void read_execution(const ConfigNode& e, Setup& s) {
  e.require_keys_in(
      {"control_period_s", "max_duration_s", "goal_tolerance_rad", "goal_velocity_tolerance_rad_s",
       "settle_time_s", "preflight_check", "preflight_replans"},
      "'execution'");
  if (const ConfigNode* v = e.find("control_period_s"))
    s.control_period_s =
        real_in(*v, kMinControlPeriodS, kMaxControlPeriodS, "control_period_s", "s");
  if (const ConfigNode* v = e.find("max_duration_s"))
    s.max_duration_s = positive_up_to(*v, kMaxDurationS, "max_duration_s", "s");
  if (const ConfigNode* v = e.find("goal_tolerance_rad"))
    s.goal_tolerance_rad = positive_up_to(*v, 1.0, "goal_tolerance_rad", "rad");
  if (const ConfigNode* v = e.find("goal_velocity_tolerance_rad_s"))
    s.goal_velocity_tolerance = positive_up_to(*v, 10.0, "goal_velocity_tolerance_rad_s", "rad/s");
  if (const ConfigNode* v = e.find("settle_time_s"))
    s.settle_time_s = real_in(*v, 0.0, 600.0, "settle_time_s", "s");
  if (const ConfigNode* v = e.find("preflight_check")) s.preflight_check = v->as_bool();
  if (const ConfigNode* v = e.find("preflight_replans")) {
    const std::int64_t r = v->as_int();
    if (r < 0 || r > 100) v->fail("preflight_replans must be in [0, 100]");
    s.preflight_replans = static_cast<int>(r);
  }
}

/// Parameters that must keep their exact value for a backend to stay exact (e.g. fcl without
/// self-collision or without the robot's meshes is not the reference geometry).
std::vector<std::pair<std::string, bool>> exactness_flags(const std::string& plugin) {
  if (plugin == "fcl") return {{"self_collision", true}, {"use_meshes", true}};
  return {};
}

/// The validator must be exact: `validation.collision.plugin` one of is_exact_collision_backend
/// and none of its exactness flags turned off.
void require_exact_validator(const ConfigNode* collision_node, const Stage& st) {
  if (!is_exact_collision_backend(st.plugin)) {
    const std::string msg = "validation.collision.plugin '" + st.plugin +
                            "' is not an exact collision backend; the validator must be exact "
                            "(fcl); an approximate checker may run in addition under "
                            "validation.additional";
    if (collision_node != nullptr && collision_node->has("plugin"))
      collision_node->at("plugin").fail(msg);
    throw ConfigError(msg, {}, "validation.collision.plugin");
  }
  require_exact_params(st.plugin, st.params);
}

std::vector<Stage> read_additional(const ConfigNode& list) {
  std::vector<Stage> out;
  if (list.is_null()) return out;
  if (!list.is_sequence()) list.fail("validation.additional must be a list of {plugin, params}");
  for (const ConfigNode& e : list.elements()) {
    if (!e.is_map()) e.fail("each validation.additional entry must be a map {plugin, params}");
    e.require_keys_in({"plugin", "params"}, "'" + e.path() + "'");
    Stage st;
    st.node = &e;
    st.plugin = e.at("plugin").scalar();
    st.params = e.has("params") ? e.at("params") : ConfigNode::make_map(e.mark(), e.path());
    out.push_back(std::move(st));
  }
  return out;
}

void read_validation(const ConfigNode& config, Setup& s) {
  s.validation_collision.plugin = "fcl";
  s.validation_collision.params =
      ConfigNode::make_map(config.mark(), "validation.collision.params");
  const ConfigNode* v = config.find("validation");
  const ConfigNode* c = v != nullptr ? v->find("collision") : nullptr;
  if (v != nullptr) {
    v->require_keys_in({"collision", "additional", "resolution_rad", "clearance_stride"},
                       "'validation'");
    if (c != nullptr) {
      c->require_keys_in({"plugin", "params"}, "'validation.collision'");
      if (const ConfigNode* p = c->find("plugin")) s.validation_collision.plugin = p->scalar();
      if (const ConfigNode* p = c->find("params")) s.validation_collision.params = *p;
    }
    if (const ConfigNode* a = v->find("additional")) s.validation_additional = read_additional(*a);
    if (const ConfigNode* x = v->find("resolution_rad"))
      s.validation_resolution_rad =
          real_in(*x, kMinResolutionRad, kMaxResolutionRad, "resolution_rad", "rad");
    if (const ConfigNode* x = v->find("clearance_stride")) {
      const std::int64_t n = x->as_int();
      if (n < 1 || n > 1000000) x->fail("clearance_stride must be in [1, 1000000]");
      s.clearance_stride = static_cast<int>(n);
    }
  }
  require_exact_validator(c, s.validation_collision);
  // The independent check must not share the planner's shortcuts: the default validator is `fcl`
  // with FCL's own primitive narrow phase (libccd), not the GJK/EPA the planning `fcl` uses.
  if (s.validation_collision.plugin == "fcl" &&
      !s.validation_collision.params.has("narrow_phase")) {
    const std::string path = s.validation_collision.params.path();
    s.validation_collision.params.set(
        "narrow_phase", ConfigNode::make_scalar("fcl", config.mark(), path + ".narrow_phase"));
  }
}

void read_online(const ConfigNode& o, Setup& s) {
  o.require_keys_in({"lookahead_s", "check_period_s", "check_resolution_rad", "replan_budget_s",
                     "retry_period_s", "safety_margin_m", "stop_policy", "timing_margin",
                     "escape_budget_s", "moving_replan", "moving_replan_budget_s"},
                    "'online'");
  auto positive = [&](const char* key, double& out, double max) {
    if (const ConfigNode* v = o.find(key)) {
      out = v->as_double();
      if (!(out > 0) || out > max)
        v->fail(std::string(key) + " must be in (0, " + std::to_string(max) + "]");
    }
  };
  positive("lookahead_s", s.online.lookahead_s, 10.0);
  positive("replan_budget_s", s.online.replan_budget_s, 60.0);
  positive("escape_budget_s", s.online.escape_budget_s, 10.0);
  positive("moving_replan_budget_s", s.online.moving_replan_budget_s, 60.0);
  if (const ConfigNode* v = o.find("check_period_s"))
    s.online.check_period_s = real_in(*v, 1e-4, 1.0, "check_period_s", "s");
  if (const ConfigNode* v = o.find("check_resolution_rad"))
    s.online.check_resolution_rad =
        real_in(*v, kMinResolutionRad, kMaxResolutionRad, "check_resolution_rad", "rad");
  if (const ConfigNode* v = o.find("retry_period_s"))
    s.online.retry_period_s = real_in(*v, 1e-4, 10.0, "retry_period_s", "s");
  if (const ConfigNode* v = o.find("timing_margin")) {
    s.online.timing_margin = v->as_double();
    if (!(s.online.timing_margin >= 0) || s.online.timing_margin > 1)
      v->fail("timing_margin must be in [0, 1] (seconds of timing error per second ahead)");
  }
  if (const ConfigNode* v = o.find("safety_margin_m")) {
    s.online.safety_margin_m = v->as_double();
    if (!(s.online.safety_margin_m >= 0) || s.online.safety_margin_m > 0.5)
      v->fail("safety_margin_m must be in [0, 0.5]");
  }
  if (const ConfigNode* v = o.find("moving_replan")) {
    const std::string b = v->scalar();
    if (b != "true" && b != "false")
      v->fail(
          "moving_replan must be true or false (replan from the moving state, or only at "
          "rest)");
    s.online.moving_replan = b == "true";
  }
  if (const ConfigNode* v = o.find("stop_policy")) {
    s.online.stop_policy = v->scalar();
    if (s.online.stop_policy != "brake")
      v->fail("stop_policy '" + s.online.stop_policy +
              "' is not known (brake: decelerate to rest at the jerk/acceleration limits, then "
              "replan)");
  }
}

/// The robot's collision bodies (every link's collision geometries).
int collision_bodies(const RobotModel& robot) { return robot.num_collision_bodies(); }

/// ConfigError at `section.key` (its position when the config has it, else the config's).
[[noreturn]] void fail_at(const ConfigNode& config, const char* section, const char* key,
                          const std::string& message) {
  const ConfigNode* sec = config.find(section);
  const ConfigNode* v = sec != nullptr && sec->is_map() ? sec->find(key) : nullptr;
  throw ConfigError(message, v != nullptr ? v->mark() : config.mark(),
                    std::string(section) + "." + key);
}

/// Refuses a config whose worst-case work (docs/config_reference.md, "Work ceilings") is above
/// kMaxControlWork or kMaxValidationWork, naming the parameter to change.
void check_work(const ConfigNode& config, const Setup& s) {
  const double bodies = std::max(1, collision_bodies(*s.robot));
  const double duration_s = s.max_duration_s + s.settle_time_s;
  const double steps = std::ceil(duration_s / s.control_period_s);
  const double control = steps * bodies;
  if (control > kMaxControlWork)
    fail_at(config, "execution", "control_period_s",
            "the run may take " + num_text(steps) + " control steps ((max_duration_s + " +
                "settle_time_s) / control_period_s) x " + num_text(bodies) +
                " robot collision bodies = " + num_text(control) + ", above the ceiling of " +
                num_text(kMaxControlWork) +
                ": raise execution.control_period_s or lower execution.max_duration_s");
  const double vmax = s.robot->limits().velocity().maxCoeff();
  const double plans = 1.0 + (s.preflight_check ? 1.0 + s.preflight_replans : 0.0);
  const double configurations = 2 * steps + duration_s * vmax / s.validation_resolution_rad;
  const double validation = configurations * bodies * plans;
  if (validation > kMaxValidationWork)
    fail_at(config, "validation", "resolution_rad",
            "validating the run may take up to " + num_text(configurations) +
                " configurations (velocity limit " + num_text(vmax) + " rad/s over " +
                num_text(duration_s) + " s at " + num_text(s.validation_resolution_rad) +
                " rad) x " + num_text(bodies) + " bodies x " + num_text(plans) + " checks = " +
                num_text(validation) + ", above the ceiling of " + num_text(kMaxValidationWork) +
                ": raise validation.resolution_rad or lower execution.max_duration_s");
}

/// Spacing of the obstacle poses the online loop checks: close enough that the safety margin
/// covers the motion between them.
double obstacle_sample_dt(const online::Settings& settings, double vmax_m_s) {
  return std::min(0.05, settings.safety_margin_m > 0 && vmax_m_s > 0
                            ? 2 * settings.safety_margin_m / vmax_m_s
                            : (vmax_m_s > 0 ? 0.01 : 10.0));
}

/// The online loop keeps one checker per obstacle sample of a look-ahead window: bounded.
void check_online_samples(const ConfigNode& config, const Setup& s, const Scene& scene) {
  double vmax = 0;
  for (const auto& o : scene.obstacles()) vmax = std::max(vmax, o.max_speed_m_s());
  // The longest window: a replan's budget plus the look-ahead (core/src/online.cpp).
  const double window_s =
      std::max(s.online.replan_budget_s, s.online.moving_budget_s()) + s.online.lookahead_s;
  const double samples = std::ceil(window_s / obstacle_sample_dt(s.online, vmax));
  if (samples > kMaxObstacleSamples)
    fail_at(config, "online", "safety_margin_m",
            "obstacles moving at " + num_text(vmax) + " m/s with safety_margin_m " +
                num_text(s.online.safety_margin_m) + " need " + num_text(samples) +
                " obstacle samples per window (replan_budget_s + lookahead_s), above the "
                "ceiling of " +
                num_text(kMaxObstacleSamples) +
                ": raise online.safety_margin_m or lower online.lookahead_s");
}

/// A scene from a scene plugin gets the bounds of a scene file (ConfigError at scene.params).
void check_plugin_scene(const ConfigNode& config, const Scene& scene) {
  for (const Obstacle& o : scene.obstacles()) {
    const std::string e = obstacle_bounds_error(o);
    if (!e.empty()) fail_at(config, "scene", "params", "the scene plugin's " + e);
  }
}

Setup read_setup(const ConfigNode& config, const RunOptions* options) {
  if (!config.is_map()) config.fail("a pipeline config must be a map");
  config.require_keys_in(kTopKeys, "the pipeline config");
  Setup s;
  if (const ConfigNode* v = config.find("schema"))
    if (v->as_int() != 1)
      v->fail("unsupported config schema " + v->scalar() + " (this recede reads schema 1)");
  s.seed = read_seed(config);
  if (options != nullptr && options->seed) {
    if (*options->seed > kMaxSeed)
      throw Error("--seed must be in [0, 2^53 = 9007199254740992] (got " +
                  std::to_string(*options->seed) + ")");
    s.seed = *options->seed;
  }

  std::vector<fs::path> plugin_paths;
  if (const ConfigNode* pp = config.find("plugin_paths"))
    for (const auto& e : pp->elements()) plugin_paths.push_back(e.as_path());
  Registry::instance().scan(plugin_paths);
  s.robot = read_robot(config);

  // Scene: inline obstacles, or a scene plugin.
  if (const ConfigNode* sc = config.find("scene"); sc != nullptr && !sc->is_null()) {
    if (sc->has("obstacles")) {
      sc->require_keys_in({"obstacles"}, "'scene'");
      s.scene = Scene(parse_obstacles(sc->at("obstacles")));
    } else {
      s.scene_stage = read_stage(config, "scene", "");
      s.scene_from_plugin = true;
    }
  }

  const ConfigNode& t = config.at("task");
  t.require_keys_in({"start", "goal"}, "'task'");
  s.start = read_configuration(t.at("start"), *s.robot, "task.start");
  s.goal = read_configuration(t.at("goal"), *s.robot, "task.goal");

  s.collision = read_stage(config, "collision", "fcl");
  s.planner = read_stage(config, "planner", "direct", {"time_limit_s"});
  if (s.planner.node != nullptr)
    if (const ConfigNode* tl = s.planner.node->find("time_limit_s"))
      s.planning_time_s = positive_up_to(*tl, kMaxDurationS, "time_limit_s", "s");
  s.controller = read_stage(config, "controller", "");
  s.simulator = read_stage(config, "simulator", "kinematic");
  if (const ConfigNode* e = config.find("execution")) read_execution(*e, s);
  read_validation(config, s);
  if (const ConfigNode* o = config.find("online")) read_online(*o, s);
  check_work(config, s);
  return s;
}

/// The planning collision plugin's parameters for checking a controller's predicted motion:
/// without padding (padding is the planner's margin for that motion's deviation, the validator
/// has none) and, when the validator uses the same plugin, with its narrow phase (with fcl:
/// GJK/EPA and libccd disagree on grazes).
ConfigNode exact_collision_params(const Setup& s, const ParamSchema& schema) {
  ConfigNode exact = s.collision.params;
  for (const auto& spec : schema.specs()) {
    if (spec.name == "padding_m") exact.set("padding_m", ConfigNode::make_scalar("0", {}, ""));
    if (spec.name == "narrow_phase" && s.collision.plugin == s.validation_collision.plugin &&
        s.validation_collision.params.has("narrow_phase"))
      exact.set("narrow_phase", s.validation_collision.params.at("narrow_phase"));
  }
  return exact;
}

void check_stage(const Stage& st, Kind kind) {
  const ParamSchema schema = Registry::instance().schema(kind, st.plugin);
  (void)validate_params(schema, st.params, st.plugin);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto idx =
      static_cast<std::size_t>(std::min<double>(v.size() - 1, std::ceil(p * v.size()) - 1));
  return v[std::max<std::size_t>(idx, 0)];
}

nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// A ConfigNode as JSON: maps and lists as such, numbers and booleans typed, other scalars as
/// strings.
nlohmann::json node_json(const ConfigNode& n) {
  if (n.is_null()) return nullptr;
  if (n.is_map()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : n.items()) j[k] = node_json(v);
    return j;
  }
  if (n.is_sequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : n.elements()) j.push_back(node_json(e));
    return j;
  }
  const std::string& t = n.scalar();
  if (t == "true" || t == "false") return t == "true";
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (!t.empty() && end == t.c_str() + t.size() && std::isfinite(v)) return v;
  return t;
}

/// The validator's collision stage with every parameter into the resolved config (e.g. fcl's
/// narrow_phase: fcl); returns metrics.json's `validated_by`.
nlohmann::json record_validator(ConfigNode& resolved, const Setup& s) {
  const Stage& st = s.validation_collision;
  const Params p = validate_params(Registry::instance().schema(Kind::kCollision, st.plugin),
                                   st.params, st.plugin);
  ConfigNode val = ConfigNode::make_map({}, "");
  if (const ConfigNode* old = resolved.find("validation")) val = *old;
  ConfigNode c = ConfigNode::make_map({}, "");
  c.set("plugin", ConfigNode::make_scalar(st.plugin, {}, ""));
  c.set("params", p.to_node());
  const nlohmann::json params = node_json(c.at("params"));
  val.set("collision", std::move(c));
  resolved.set("validation", std::move(val));
  return {{"plugin", st.plugin},
          {"params", params},
          {"exact", is_exact_collision_backend(st.plugin)},
          {"resolution_rad", s.validation_resolution_rad}};
}

/// metrics.json before anything ran: what will validate the run, success false.
nlohmann::json initial_metrics(const Setup& s, nlohmann::json validated_by) {
  nlohmann::json m;
  m["success"] = false;
  m["seed"] = s.seed;
  m["plugins"] = {{"planner", s.planner.plugin},
                  {"controller", s.controller.plugin},
                  {"collision", s.collision.plugin},
                  {"simulator", s.simulator.plugin},
                  {"validation_collision", s.validation_collision.plugin}};
  m["validated_by"] = std::move(validated_by);
  m["robot_collision_bodies"] = collision_bodies(*s.robot);
  m["planning_time_s"] = 0.0;
  m["controller_time_s"] = 0.0;
  m["execution_time_s"] = 0.0;
  m["final_error_rad"] = nullptr;
  m["max_limit_violation"] = 0.0;
  m["min_clearance_m"] = nullptr;
  m["collision_free"] = false;
  return m;
}

/// Every collision stage that sees moving obstacles needs the `moving_obstacles` capability.
void require_moving_obstacles(const Setup& s) {
  std::vector<const Stage*> stages = {&s.collision, &s.validation_collision};
  for (const Stage& st : s.validation_additional) stages.push_back(&st);
  for (const Stage* st : stages)
    if (!Registry::instance().find(Kind::kCollision, st->plugin).has_capability("moving_obstacles"))
      throw PluginError("the scene has moving obstacles but collision plugin '" + st->plugin +
                            "' does not declare the 'moving_obstacles' capability",
                        st->plugin);
}

/// From t_s on (a streamed scene), the validator checker over `scene`.
struct StreamValidator {
  double t_s;
  PluginPtr<CollisionChecker> checker;
  const Scene* scene;
};

/// A streamed scene: each part of the trajectory against the scene of its time.
ValidationReport validate_streamed(const Trajectory& trajectory, const JointLimits& limits,
                                   std::vector<StreamValidator>& validators,
                                   const ValidationOptions& vo, bool dynamic) {
  ValidationReport report;
  report.min_clearance_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < validators.size(); ++i) {
    const double t0 = validators[i].t_s;
    const double t1 =
        i + 1 < validators.size() ? validators[i + 1].t_s : std::numeric_limits<double>::infinity();
    Trajectory part;
    for (const auto& smp : trajectory)
      if (smp.t_s >= t0 && smp.t_s < t1) part.push_back(smp);
    if (part.empty()) continue;
    ValidationOptions vp = vo;
    vp.scene = dynamic ? validators[i].scene : nullptr;
    const ValidationReport r = validate_trajectory(part, limits, *validators[i].checker, vp);
    if (report.first_violation.empty()) report.first_violation = r.first_violation;
    report.collision_free = report.collision_free && r.collision_free;
    report.within_limits = report.within_limits && r.within_limits;
    if (r.min_clearance_m < report.min_clearance_m) {
      report.min_clearance_m = r.min_clearance_m;
      report.min_clearance_t_s = r.min_clearance_t_s;
      report.min_clearance_between = r.min_clearance_between;
    }
    report.max_limit_violation = std::max(report.max_limit_violation, r.max_limit_violation);
    report.configurations_checked += r.configurations_checked;
  }
  return report;
}

/// The approximate checkers of validation.additional on the executed trajectory: verdicts for
/// metrics.json only (the run's success is the exact validator's).
nlohmann::json additional_verdicts(const Setup& s, Context& context, const Trajectory& trajectory,
                                   const ValidationOptions& vo) {
  nlohmann::json out = nlohmann::json::array();
  for (const Stage& st : s.validation_additional) {
    auto checker = Registry::instance().create<CollisionChecker>(Kind::kCollision, st.plugin,
                                                                 st.params, context);
    const ValidationReport r = validate_trajectory(trajectory, s.robot->limits(), *checker, vo);
    out.push_back({{"plugin", st.plugin},
                   {"params", node_json(st.params)},
                   {"collision_free", r.collision_free},
                   {"within_limits", r.within_limits},
                   {"first_violation", r.first_violation},
                   {"configurations_checked", r.configurations_checked}});
  }
  return out;
}

/// events.csv of the online loop.
std::string online_events_csv(const std::vector<online::Event>& events) {
  std::ostringstream csv;
  csv << "t_s,kind,ok,duration_s,detail,reason,from_state,warm_start,handover_t_s,"
         "speed_at_handover_rad_s,handover_jump\n";
  auto opt = [](double v) {
    std::ostringstream o;
    if (std::isfinite(v)) o << v;
    return o.str();
  };
  for (const auto& e : events)
    csv << e.t_s << "," << e.kind << "," << (e.ok ? 1 : 0) << "," << e.duration_s << ",\""
        << e.detail << "\",\"" << e.reason << "\"," << e.from_state << "," << e.warm_start << ","
        << opt(e.handover_t_s) << "," << opt(e.handover_speed_rad_s) << "," << opt(e.handover_jump)
        << "\n";
  return csv.str();
}

/// The verdict into metrics.json and the outcome.
RunOutcome verdict(nlohmann::json& m, bool success, const std::string& message) {
  m["success"] = success;
  m["message"] = message;
  m["error"] = success ? nlohmann::json(nullptr) : nlohmann::json(message);
  const ExitCode code = success ? ExitCode::kSuccess : ExitCode::kTaskFailed;
  m["exit_code"] = static_cast<int>(code);
  RunOutcome out;
  out.success = success;
  out.exit_code = code;
  out.message = message;
  out.metrics_json = m.dump(2);
  return out;
}

/// A run's files, each atomically, metrics.json last (until then it says "run in progress").
void write_run_outputs(const fs::path& dir, const RunOutcome& out, const ConfigNode& resolved,
                       const Trajectory& trajectory, const RobotModel& robot,
                       const std::string& events_csv) {
  write_file_atomic(dir / "config.resolved.yaml", resolved.to_yaml());
  write_trajectory_csv(dir / "trajectory.csv", trajectory, robot.joint_names());
  if (!events_csv.empty()) write_file_atomic(dir / "events.csv", events_csv);
  write_file_atomic(dir / "metrics.json", out.metrics_json + "\n");
}

/// A temporary name beside `file` (hidden, unique to this process and moment).
fs::path temporary_name(const fs::path& file) {
  const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  return file.parent_path() / ("." + file.filename().string() + "." + std::to_string(::getpid()) +
                               "." + std::to_string(ticks) + ".tmp");
}

[[noreturn]] void write_failed(const fs::path& file, const std::string& why) {
  throw Error("cannot write '" + file.string() + "': " + why, ExitCode::kUsage);
}

std::string errno_text() { return errno != 0 ? std::strerror(errno) : "I/O error"; }

/// metrics.json after an error, when it can be written (a failure to write it must not hide the
/// error that is being reported).
void record_failure(const fs::path& out_dir, const std::string& message, ExitCode code) noexcept {
  if (out_dir.empty()) return;
  try {
    write_failure_metrics(out_dir, message, static_cast<int>(code));
  } catch (...) {  // NOLINT(bugprone-empty-catch): the original error is rethrown by the caller
  }
}

}  // namespace

bool is_exact_collision_backend(std::string_view plugin) { return plugin == "fcl"; }

void require_exact_params(const std::string& plugin, const ConfigNode& params) {
  for (const auto& [key, value] : exactness_flags(plugin))
    if (const ConfigNode* p = params.is_map() ? params.find(key) : nullptr)
      if (p->as_bool() != value)
        p->fail("the validator must check the reference geometry exactly: " + key + " must be " +
                (value ? "true" : "false") + " here");
}

void validate_pipeline_config(const ConfigNode& config) {
  Setup s = read_setup(config, nullptr);
  Scene scene = s.scene;
  if (s.scene_from_plugin) {  // scene data is input too: load it (nothing runs)
    StderrLogger logger(true);
    RunContext context(*s.robot, s.scene, s.seed, logger);
    auto source = Registry::instance().create<SceneSource>(Kind::kScene, s.scene_stage.plugin,
                                                           s.scene_stage.params, context);
    scene = source->load();
    check_plugin_scene(config, scene);
  }
  if (scene.dynamic()) check_online_samples(config, s, scene);
  check_stage(s.collision, Kind::kCollision);
  check_stage(s.planner, Kind::kPlanner);
  check_stage(s.controller, Kind::kController);
  check_stage(s.simulator, Kind::kSimulator);
  check_stage(s.validation_collision, Kind::kCollision);
  for (const Stage& st : s.validation_additional) check_stage(st, Kind::kCollision);
}

namespace {

RunOutcome run_pipeline_unguarded(const ConfigNode& config, const RunOptions& options) {
  using Clock = std::chrono::steady_clock;
  Setup s = read_setup(config, &options);
  // Fail fast on every plugin's parameters before constructing anything.
  validate_pipeline_config(config);
  StderrLogger logger(options.quiet);
  const RobotModel& robot = *s.robot;
  RunContext context(robot, s.scene, s.seed, logger);
  Registry& registry = Registry::instance();

  ConfigNode resolved = config;
  auto record_params = [&](const std::string& section, const Stage& st, Kind kind) {
    const Params p = validate_params(registry.schema(kind, st.plugin), st.params, st.plugin);
    ConfigNode sec = ConfigNode::make_map({}, "");
    sec.set("plugin", ConfigNode::make_scalar(st.plugin, {}, ""));
    sec.set("params", p.to_node());
    if (const ConfigNode* old = resolved.find(section))
      for (const auto& [k, v] : old->items())
        if (k != "plugin" && k != "params") sec.set(k, v);
    resolved.set(section, std::move(sec));
  };

  PluginPtr<SceneSource> source;
  SceneStream* stream = nullptr;  // a scene that changes during the run (online loop)
  if (s.scene_from_plugin) {
    source = registry.create<SceneSource>(Kind::kScene, s.scene_stage.plugin, s.scene_stage.params,
                                          context);
    s.scene = source->load();
    check_plugin_scene(config, s.scene);
    if (registry.find(Kind::kScene, s.scene_stage.plugin).has_capability("scene_updates"))
      stream = static_cast<SceneStream*>(source.get());
    if (stream != nullptr && !s.validation_additional.empty())
      fail_at(config, "validation", "additional",
              "validation.additional is not supported with a streamed scene (scene_updates)");
    record_params("scene", s.scene_stage, Kind::kScene);
  }
  context.set_scene(s.scene);
  record_params("collision", s.collision, Kind::kCollision);
  record_params("planner", s.planner, Kind::kPlanner);
  record_params("controller", s.controller, Kind::kController);
  record_params("simulator", s.simulator, Kind::kSimulator);
  nlohmann::json m = initial_metrics(s, record_validator(resolved, s));
  resolved.set("seed", ConfigNode::make_scalar(std::to_string(s.seed), {}, ""));
  {  // absolute paths, so the resolved config runs from anywhere
    ConfigNode r = config.at("robot");
    for (const char* key : {"urdf", "limits", "srdf"})
      if (const ConfigNode* v = r.find(key))
        r.set(key, ConfigNode::make_scalar(v->as_path().string(), {}, ""));
    auto absolute_list = [](const ConfigNode& list) {
      ConfigNode out = ConfigNode::make_sequence({}, "");
      for (const auto& e : list.elements())
        out.push_back(ConfigNode::make_scalar(e.as_path().string(), {}, ""));
      return out;
    };
    if (const ConfigNode* v = r.find("package_paths")) r.set("package_paths", absolute_list(*v));
    resolved.set("robot", std::move(r));
    if (const ConfigNode* v = config.find("plugin_paths"))
      resolved.set("plugin_paths", absolute_list(*v));
  }

  auto checker = registry.create<CollisionChecker>(Kind::kCollision, s.collision.plugin,
                                                   s.collision.params, context);
  auto planner =
      registry.create<Planner>(Kind::kPlanner, s.planner.plugin, s.planner.params, context);
  auto controller = registry.create<Controller>(Kind::kController, s.controller.plugin,
                                                s.controller.params, context);
  auto simulator =
      registry.create<Simulator>(Kind::kSimulator, s.simulator.plugin, s.simulator.params, context);
  const bool dynamic_sim =
      registry.find(Kind::kSimulator, s.simulator.plugin).has_capability("dynamic");
  auto validator_checker = registry.create<CollisionChecker>(
      Kind::kCollision, s.validation_collision.plugin, s.validation_collision.params, context);

  Trajectory trajectory;
  std::string events_csv;  // the online loop's events
  auto finish = [&](bool success, const std::string& message) {
    const RunOutcome out = verdict(m, success, message);
    if (!options.out_dir.empty())
      write_run_outputs(options.out_dir, out, resolved, trajectory, robot, events_csv);
    return out;
  };
  if (s.scene.dynamic()) require_moving_obstacles(s);

  // Start and goal must be collision-free (checked by the validator's independent checker too).
  auto colliding_pair = [&](CollisionChecker& c, const JointVector& q) {
    const DistanceResult d = c.distance(q);
    return " (" + c.body_name(d.body_a) + " and " + c.body_name(d.body_b) + ")";
  };
  if (validator_checker->in_collision(s.start))
    return finish(false, "the start configuration is in collision" +
                             colliding_pair(*validator_checker, s.start));
  if (checker->in_collision(s.start))
    return finish(false,
                  "the start configuration is in collision" + colliding_pair(*checker, s.start));
  if (validator_checker->in_collision(s.goal))
    return finish(false, "the goal configuration is in collision" +
                             colliding_pair(*validator_checker, s.goal));
  if (checker->in_collision(s.goal))
    return finish(false,
                  "the goal configuration is in collision" + colliding_pair(*checker, s.goal));

  // Everything after execution: metrics, the independent validation, the verdict.
  std::vector<StreamValidator> stream_validators;  // a streamed scene (online loop)
  auto conclude = [&](ControlStatus status, long k, long max_steps, long settle_steps,
                      const std::vector<double>& step_times, double controller_time,
                      const std::string& running_message) -> RunOutcome {
    const int n = robot.dof();
    if (status == ControlStatus::kRunning && k == max_steps) {
      const JointState& x = simulator->state();
      trajectory.push_back(
          {static_cast<double>(k) * s.control_period_s, x.q, x.qd, x.qdd, JointVector::Zero(n)});
    }
    if (!trajectory.empty()) trajectory.back().jerk.setZero();
    const JointState& xf = simulator->state();
    const double final_error = (xf.q - s.goal).cwiseAbs().maxCoeff();
    const double final_speed = xf.qd.cwiseAbs().maxCoeff();
    m["controller_time_s"] = controller_time;
    m["execution_time_s"] = trajectory.empty() ? 0.0 : trajectory.back().t_s;
    m["final_error_rad"] = final_error;
    m["final_speed_rad_s"] = final_speed;
    m["settle_time_s"] = static_cast<double>(settle_steps) * s.control_period_s;
    m["controller"] = {{"status", to_string(status)},
                       {"message", controller->message()},
                       {"steps", step_times.size()},
                       {"step_time_median_s", percentile(step_times, 0.5)},
                       {"step_time_p99_s", percentile(step_times, 0.99)},
                       {"step_time_max_s", percentile(step_times, 1.0)}};
    nlohmann::json events = nlohmann::json::array();
    for (const auto& e : simulator->events())
      events.push_back({{"t_s", e.t_s},
                        {"kind", e.kind},
                        {"joint", e.joint},
                        {"value", e.value},
                        {"limit", e.limit}});
    m["simulator_events"] = events;

    // 3. Independent validation of what was executed.
    ValidationOptions vo;
    vo.resolution_rad = s.validation_resolution_rad;
    vo.clearance_stride = s.clearance_stride;
    if (s.scene.dynamic()) vo.scene = &s.scene;  // obstacles where they were at each time
    const auto t_val = Clock::now();
    const ValidationReport report =
        stream_validators.empty()
            ? validate_trajectory(trajectory, robot.limits(), *validator_checker, vo)
            : validate_streamed(trajectory, robot.limits(), stream_validators, vo,
                                s.scene.dynamic());
    const ConsistencyReport consistency = check_consistency(trajectory, robot.limits());
    m["validation"] = {{"plugin", s.validation_collision.plugin},
                       {"resolution_rad", vo.resolution_rad},
                       {"configurations_checked", report.configurations_checked},
                       {"within_limits", report.within_limits},
                       {"consistent", consistency.consistent},
                       {"first_violation", report.first_violation},
                       {"additional", additional_verdicts(s, context, trajectory, vo)},
                       {"time_s", std::chrono::duration<double>(Clock::now() - t_val).count()}};
    m["collision_free"] = report.collision_free;
    m["max_limit_violation"] = report.max_limit_violation;
    m["min_clearance_m"] = json_number(report.min_clearance_m);
    if (std::isfinite(report.min_clearance_m)) {  // where: a task's own endpoint, or the path
      m["min_clearance_t_s"] = report.min_clearance_t_s;
      m["min_clearance_between"] = report.min_clearance_between;
    }

    if (status == ControlStatus::kFailed)
      return finish(false,
                    "controller '" + s.controller.plugin + "' failed: " + controller->message());
    if (status == ControlStatus::kRunning)
      return finish(false, running_message.empty()
                               ? "the goal was not reached within max_duration_s = " +
                                     std::to_string(s.max_duration_s)
                               : running_message);
    if (final_error > s.goal_tolerance_rad || final_speed > s.goal_velocity_tolerance)
      return finish(false, "not converged: final error " + std::to_string(final_error) +
                               " rad, speed " + std::to_string(final_speed) + " rad/s");
    if (!report.collision_free)
      return finish(false, "the executed trajectory collides: " + report.first_violation);
    if (!report.within_limits)
      return finish(false, "the executed trajectory violates limits: " + report.first_violation);
    if (!consistency.consistent)
      return finish(false, "the executed trajectory is inconsistent: " + consistency.first);
    return finish(true, "goal reached");
  };

  // A dynamic simulator may still be moving when the controller is done: hold the goal (zero
  // jerk, goal references at rest) until the arm settles within tolerance or settle_time_s passes.
  // `k` is the step the controller finished at; returns the number of settle steps.
  auto settle = [&](long k) {
    const int n = robot.dof();
    const Command hold{JointVector::Zero(n), JointVector::Zero(n), s.goal, JointVector::Zero(n),
                       JointVector::Zero(n)};
    const auto max_settle = static_cast<long>(std::ceil(s.settle_time_s / s.control_period_s));
    auto settled = [&] {
      const JointState& x = simulator->state();
      return (x.q - s.goal).cwiseAbs().maxCoeff() <= s.goal_tolerance_rad &&
             x.qd.cwiseAbs().maxCoeff() <= s.goal_velocity_tolerance;
    };
    long steps = 0;
    while (!settled() && steps < max_settle) {
      simulator->step(hold, s.control_period_s);
      ++steps;
      const JointState& x = simulator->state();
      trajectory.push_back({static_cast<double>(k + steps) * s.control_period_s, x.q, x.qd, x.qdd,
                            simulator->applied_jerk()});
    }
    return steps;
  };

  if (s.scene.dynamic() || stream) {
    // Moving obstacles or a streamed scene: the online loop (core/src/online.cpp, docs/online.md).
    // Static obstacles and self-collision: the planning backend as configured (checked once per
    // query). Moving obstacles: the same backend over them alone, with padding_m +
    // safety_margin_m, at sample times over a window (online::SweptChecker).
    std::vector<Obstacle> moving, fixed;
    for (const auto& o : s.scene.obstacles())
      (o.motion.type != ObstacleMotion::Type::kStatic ? moving : fixed).push_back(o);
    const Scene moving_scene(moving), static_scene(fixed);
    RunContext moving_context(robot, moving_scene, s.seed, logger);
    RunContext static_context(robot, static_scene, s.seed, logger);
    const ParamSchema schema = registry.schema(Kind::kCollision, s.collision.plugin);
    ConfigNode watch_params = s.collision.params;
    bool has_padding = false;
    for (const auto& spec : schema.specs()) {
      has_padding = has_padding || spec.name == "padding_m";
      if (spec.name == "self_collision")
        watch_params.set("self_collision", ConfigNode::make_scalar("false", {}, ""));
    }
    if (s.online.safety_margin_m > 0) {
      if (!has_padding)
        throw PluginError(
            "online.safety_margin_m needs a 'padding_m' parameter in collision "
            "plugin '" +
                s.collision.plugin + "' (set safety_margin_m: 0 to run without)",
            s.collision.plugin);
      const Params p = validate_params(schema, s.collision.params, s.collision.plugin);
      std::ostringstream v;
      v.precision(17);
      v << p.get_real("padding_m") + s.online.safety_margin_m;
      watch_params.set("padding_m",
                       ConfigNode::make_scalar(v.str(), config.mark(), "online.safety_margin_m"));
    }
    auto watch_checker = registry.create<CollisionChecker>(Kind::kCollision, s.collision.plugin,
                                                           watch_params, moving_context);
    double vmax = 0;
    for (const auto& o : moving) vmax = std::max(vmax, o.max_speed_m_s());
    const double sample_dt = obstacle_sample_dt(s.online, vmax);
    online::SweptChecker watch(*watch_checker, moving_scene, sample_dt);
    online::TimedChecker timed(*watch_checker, moving_scene, sample_dt, s.online.timing_margin);
    // A second controller instance predicts the arm's motion (rolled out on the triple integrator).
    auto shadow = registry.create<Controller>(Kind::kController, s.controller.plugin,
                                              s.controller.params, context);
    // Swappable: a streamed scene replaces them when it changes (pointers stay valid).
    online::SwappableChecker static_checker(registry.create<CollisionChecker>(
        Kind::kCollision, s.collision.plugin, s.collision.params, static_context));
    online::SwappableChecker plan_checker(PluginPtr<CollisionChecker>(
        std::make_unique<online::CombinedChecker>(static_checker.inner().clone(), watch),
        watch_checker.library(), "combined"));
    // The controller's predicted motion is checked as the validator would check it.
    const ConfigNode exact_params = exact_collision_params(s, schema);
    online::SwappableChecker exact_checker(registry.create<CollisionChecker>(
        Kind::kCollision, s.collision.plugin, exact_params, static_context));
    std::deque<Scene> stream_scenes;  // the contexts below refer to them
    std::deque<RunContext> stream_contexts;
    if (stream) {
      stream_validators.push_back({0.0, std::move(validator_checker), &s.scene});
      validator_checker =
          stream_validators.front().checker.adopt(stream_validators.front().checker->clone());
    }
    auto update_scene = [&](double t) {
      std::optional<Scene> next = stream->update(t);  // TaskError when the stream broke
      if (!next) return false;
      // The stream's scene replaces the static part (moving obstacles are the scene file's).
      stream_scenes.push_back(std::move(*next));
      const Scene& fixed_now = stream_scenes.back();
      RunContext& ctx = stream_contexts.emplace_back(robot, fixed_now, s.seed, logger);
      static_checker.reset(registry.create<CollisionChecker>(Kind::kCollision, s.collision.plugin,
                                                             s.collision.params, ctx));
      exact_checker.reset(registry.create<CollisionChecker>(Kind::kCollision, s.collision.plugin,
                                                            exact_params, ctx));
      plan_checker.reset(PluginPtr<CollisionChecker>(
          std::make_unique<online::CombinedChecker>(static_checker.inner().clone(), watch),
          watch_checker.library(), "combined"));
      Scene with_moving = fixed_now;
      for (const auto& o : moving) with_moving.add(o);
      stream_scenes.push_back(std::move(with_moving));
      RunContext& vctx = stream_contexts.emplace_back(robot, stream_scenes.back(), s.seed, logger);
      stream_validators.push_back(
          {t,
           registry.create<CollisionChecker>(Kind::kCollision, s.validation_collision.plugin,
                                             s.validation_collision.params, vctx),
           &stream_scenes.back()});
      return true;
    };
    simulator->reset(JointState::at_rest(s.start), 0.0);
    online::LoopInput in;
    in.planner = planner.get();
    in.controller = controller.get();
    in.simulator = simulator.get();
    in.shadow = shadow.get();
    in.plan_checker = &plan_checker;
    in.static_checker = &static_checker;
    in.exact_checker = &exact_checker;
    if (stream) in.update_scene = update_scene;
    in.watch = &watch;
    in.timed = &timed;
    in.limits = &robot.limits();
    in.start = s.start;
    in.goal = s.goal;
    in.control_period_s = s.control_period_s;
    in.max_steps = static_cast<long>(std::ceil(s.max_duration_s / s.control_period_s));
    in.seed = s.seed;
    in.first_plan_budget_s = s.planning_time_s;
    in.record_applied_jerk = dynamic_sim;
    in.settings = s.online;
    const online::LoopResult lr = online::run(in, trajectory);
    nlohmann::json ev = nlohmann::json::array();
    std::vector<double> replan_times;
    for (const auto& e : lr.events) {
      nlohmann::json j = {{"t_s", e.t_s},
                          {"kind", e.kind},
                          {"detail", e.detail},
                          {"duration_s", e.duration_s},
                          {"ok", e.ok}};
      if (!e.reason.empty()) j["reason"] = e.reason;
      if (!e.from_state.empty()) j["from_state"] = e.from_state;
      if (!e.warm_start.empty()) j["warm_start"] = e.warm_start;
      if (std::isfinite(e.handover_t_s)) j["handover_t_s"] = e.handover_t_s;
      if (std::isfinite(e.handover_speed_rad_s))
        j["speed_at_handover_rad_s"] = e.handover_speed_rad_s;
      if (std::isfinite(e.handover_jump)) j["handover_jump"] = e.handover_jump;
      ev.push_back(std::move(j));
      if (e.kind == "replan") replan_times.push_back(e.duration_s);
    }
    const int replans_rest = lr.replans - lr.replans_moving;
    m["planning_time_s"] = lr.first_plan_time_s;
    m["online"] = {{"replans", lr.replans},
                   {"replans_moving", lr.replans_moving},
                   {"replans_rest", replans_rest},
                   {"handovers_moving", lr.handovers_moving},
                   {"moving_replan", s.online.moving_replan},
                   {"moving_replan_budget_s", s.online.moving_budget_s()},
                   {"escapes", lr.escapes},
                   {"blocked", std::count_if(lr.events.begin(), lr.events.end(),
                                             [](const auto& e) { return e.kind == "blocked"; })},
                   {"replan_time_median_s", json_number(percentile(replan_times, 0.5))},
                   {"replan_time_p99_s", json_number(percentile(replan_times, 0.99))},
                   {"safe_stop", lr.safe_stop},
                   {"lookahead_s", s.online.lookahead_s},
                   {"replan_budget_s", s.online.replan_budget_s},
                   {"safety_margin_m", s.online.safety_margin_m},
                   {"timing_margin", s.online.timing_margin},
                   {"obstacle_sample_dt_s", sample_dt},
                   {"events", ev}};
    events_csv = online_events_csv(lr.events);
    const ControlStatus status = lr.status;
    const long settle_steps = status == ControlStatus::kFinished ? settle(lr.steps) : 0;
    return conclude(status, lr.steps, in.max_steps, settle_steps, lr.step_times_s,
                    lr.controller_time_s, lr.message);
  }

  // 1. Plan.
  PlanningProblem problem{s.start, s.goal, checker.get(), &robot.limits(), s.seed};
  PlanResult plan;
  double planning_time = 0.0;
  // Plans with problem.seed; returns an error message when the plan cannot be executed.
  auto make_plan = [&]() -> std::optional<std::string> {
    const auto t_plan = Clock::now();
    plan = planner->plan(problem, Termination(s.planning_time_s));
    planning_time += std::chrono::duration<double>(Clock::now() - t_plan).count();
    m["planning_time_s"] = planning_time;
    m["plan"] = {{"status", to_string(plan.status)},
                 {"waypoints", plan.path.size()},
                 {"collision_checks", plan.collision_checks},
                 {"message", plan.message}};
    for (const auto& [k, v] : plan.stats) m["plan"]["stats"][k] = json_number(v);
    if (plan.status != PlanStatus::kSolved)
      return std::string("planner '") + s.planner.plugin + "' returned " + to_string(plan.status) +
             (plan.message.empty() ? "" : ": " + plan.message);
    if (plan.path.size() < 2 || (plan.path.front() - s.start).cwiseAbs().maxCoeff() > 1e-9 ||
        (plan.path.back() - s.goal).cwiseAbs().maxCoeff() > 1e-9)
      return "planner '" + s.planner.plugin +
             "' returned a path that does not start at the start and end at the goal";
    double path_length = 0;
    for (std::size_t i = 1; i < plan.path.size(); ++i)
      path_length += (plan.path[i] - plan.path[i - 1]).norm();
    m["plan"]["path_length_rad"] = path_length;
    return std::nullopt;
  };
  if (auto error = make_plan()) return finish(false, *error);

  // 1b. Preflight (docs/architecture.md): a second controller instance rolled out on the triple
  // integrator, its motion checked against the scene without the planner's padding at the
  // validator's resolution. A predicted collision means a new plan (new seed), never execution.
  if (s.preflight_check) {
    const auto t_pre = Clock::now();
    auto exact = registry.create<CollisionChecker>(
        Kind::kCollision, s.collision.plugin,
        exact_collision_params(s, registry.schema(Kind::kCollision, s.collision.plugin)), context);
    auto shadow = registry.create<Controller>(Kind::kController, s.controller.plugin,
                                              s.controller.params, context);
    const auto max_steps = static_cast<long>(std::ceil(s.max_duration_s / s.control_period_s));
    nlohmann::json rejected = nlohmann::json::array();
    for (int attempt = 0;; ++attempt) {
      const ControlTask pre{JointState::at_rest(s.start), plan.path, &robot.limits(),
                            s.control_period_s};
      preflight::Hit hit;
      try {
        hit = preflight::check_predicted_motion(*shadow, pre, *exact, s.validation_resolution_rad,
                                                max_steps);
      } catch (const TaskError&) {
        break;  // the executing controller refuses the same task below, with the reason
      }
      if (!hit.collides) break;
      rejected.push_back({{"seed", problem.seed}, {"t_s", hit.t_s}, {"bodies", hit.bodies}});
      m["preflight"] = {{"rejected_plans", rejected},
                        {"time_s", std::chrono::duration<double>(Clock::now() - t_pre).count()}};
      if (attempt >= s.preflight_replans) {
        std::ostringstream msg;
        msg << "not executed: the controller's predicted motion collides for every one of "
            << attempt + 1 << " plan(s) (first at t=" << rejected.front()["t_s"].get<double>()
            << " s, " << hit.bodies << "); see execution.preflight_replans";
        return finish(false, msg.str());
      }
      problem.seed = s.seed + static_cast<std::uint64_t>(attempt) + 1;
      planner->clear();
      if (auto error = make_plan()) return finish(false, *error + " (re-plan after preflight)");
    }
    m["preflight"] = {{"rejected_plans", rejected},
                      {"time_s", std::chrono::duration<double>(Clock::now() - t_pre).count()}};
  }

  // 2. Control + simulate.
  ControlTask task{JointState::at_rest(s.start), plan.path, &robot.limits(), s.control_period_s};
  const auto t_ctrl0 = Clock::now();
  try {
    controller->start(task);
  } catch (const TaskError& e) {
    m["controller_time_s"] = std::chrono::duration<double>(Clock::now() - t_ctrl0).count();
    return finish(false, std::string("controller '") + s.controller.plugin +
                             "' refused the task: " + e.what());
  }
  double controller_time = std::chrono::duration<double>(Clock::now() - t_ctrl0).count();
  simulator->reset(task.start, 0.0);
  const int n = robot.dof();
  Command cmd{JointVector::Zero(n), JointVector::Zero(n), s.start, JointVector::Zero(n),
              JointVector::Zero(n)};
  std::vector<double> step_times;
  const auto max_steps = static_cast<long>(std::ceil(s.max_duration_s / s.control_period_s));
  step_times.reserve(static_cast<std::size_t>(std::min<long>(max_steps, 1000000)));
  ControlStatus status = ControlStatus::kRunning;
  long k = 0;
  for (; k < max_steps; ++k) {
    const double t = static_cast<double>(k) * s.control_period_s;
    const JointState& x = simulator->state();
    const auto t0 = Clock::now();
    status = controller->step(t, x, cmd);
    const double dt_step = std::chrono::duration<double>(Clock::now() - t0).count();
    step_times.push_back(dt_step);
    controller_time += dt_step;
    trajectory.push_back({t, x.q, x.qd, x.qdd, cmd.jerk_begin});
    if (status != ControlStatus::kRunning) break;
    simulator->step(cmd, s.control_period_s);
    // A dynamic simulator's jerk is what the arm did (finite difference), not what was asked.
    if (dynamic_sim) trajectory.back().jerk = simulator->applied_jerk();
  }
  const long settle_steps = status == ControlStatus::kFinished ? settle(k) : 0;
  return conclude(status, k, max_steps, settle_steps, step_times, controller_time, "");
}

}  // namespace

RunOutcome run_pipeline(const ConfigNode& config, const RunOptions& options) {
  begin_run_output(options.out_dir);
  try {
    return run_pipeline_unguarded(config, options);
  } catch (const Error& e) {
    record_failure(options.out_dir, e.what(), e.exit_code());
    throw;
  } catch (const std::exception& e) {
    record_failure(options.out_dir, std::string("internal error: ") + e.what(), ExitCode::kError);
    throw;
  }
}

void write_file_atomic(const fs::path& file, const std::function<void(std::ostream&)>& write) {
  const fs::path tmp = temporary_name(file);
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    errno = 0;
    if (!out) write_failed(file, "cannot create a temporary file beside it: " + errno_text());
    write(out);
    out.flush();
    if (!out) write_failed(file, errno_text());
    out.close();
    if (!out) write_failed(file, errno_text());
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec) write_failed(file, "cannot rename the temporary file into place: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void write_file_atomic(const fs::path& file, std::string_view content) {
  write_file_atomic(file, [content](std::ostream& os) {
    os.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

PartialFile::PartialFile(fs::path file)
    : file_(std::move(file)), partial_(file_.string() + ".partial") {
  errno = 0;
  out_.open(partial_, std::ios::binary | std::ios::trunc);
  if (!out_) write_failed(partial_, errno_text());
}

void PartialFile::check() {
  if (!out_) write_failed(partial_, errno_text());
}

void PartialFile::commit() {
  out_.flush();
  check();
  out_.close();
  check();
  std::error_code ec;
  fs::rename(partial_, file_, ec);
  if (ec)
    write_failed(file_, "cannot rename " + partial_.string() + " into place: " + ec.message());
}

void create_output_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw Error("output folder '" + dir.string() + "' (--out) cannot be created" +
                    (ec ? ": " + ec.message() : ": a file of that name is in the way"),
                ExitCode::kUsage);
}

void begin_run_output(const fs::path& out_dir) {
  if (out_dir.empty()) return;
  create_output_folder(out_dir);
  std::error_code ec;
  const nlohmann::json m = {{"success", false},
                            {"message", "run in progress"},
                            {"error", "run in progress"},
                            {"exit_code", nullptr}};
  write_file_atomic(out_dir / "metrics.json", m.dump(2) + "\n");
  for (const char* stale : {"trajectory.csv", "config.resolved.yaml", "events.csv"})
    fs::remove(out_dir / stale, ec);  // a previous run's: they would not match this metrics.json
}

void write_failure_metrics(const fs::path& out_dir, const std::string& message, int exit_code) {
  const nlohmann::json m = {
      {"success", false}, {"message", message}, {"error", message}, {"exit_code", exit_code}};
  write_file_atomic(out_dir / "metrics.json", m.dump(2) + "\n");
}

ConfigNode load_run_config(const fs::path& file, const std::vector<std::string>& overrides,
                           const fs::path& out_dir) {
  begin_run_output(out_dir);
  try {
    return load_config(file, overrides);
  } catch (const Error& e) {
    record_failure(out_dir, e.what(), e.exit_code());
    throw;
  }
}

}  // namespace recede
