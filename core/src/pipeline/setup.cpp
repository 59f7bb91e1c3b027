// Reading and checking a pipeline config once: the values, the robot, the scene (a scene plugin
// created and loaded here), every plugin's parameters, the bounds and the work estimate.
#include "setup.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string_view>

#include <recede/pipeline.hpp>

namespace recede {

namespace fs = std::filesystem;

namespace pipeline {

namespace {

Stage read_stage(const ConfigNode& config, const std::string& key,
                 const std::string& default_plugin) {
  Stage s;
  s.node = config.find(key);
  s.plugin = default_plugin;
  s.params = ConfigNode::make_map(config.mark(), key + ".params");
  if (s.node == nullptr || s.node->is_null()) {
    if (default_plugin.empty()) config.fail("missing required section '" + key + "'");
    return s;
  }
  s.node->require_keys_in({"plugin", "params"}, "'" + key + "'");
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
      n.fail(std::string(what) + " has " + std::to_string(v.size()) + " values but the robot has " +
             std::to_string(robot.dof()) + " joints");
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

std::string num_text(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

RobotModel read_robot(const ConfigNode& config) {
  return RobotModel::load(read_robot_section(config.at("robot")));
}

/// A core section's values: validated against its binding's schema, then bound.
template <class Section>
Section read_section(const ParamBinding<Section>& binding, const ConfigNode& node,
                     const std::string& name) {
  return binding.bind(validate_section(binding.schema(), node, name));
}

/// `node` without `key` (a value validate_params cannot type, read by hand).
ConfigNode without(const ConfigNode& node, std::string_view key) {
  ConfigNode out = node;
  if (out.is_map()) out.erase(key);
  return out;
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
  const ConfigNode* c = v != nullptr && v->is_map() ? v->find("collision") : nullptr;
  if (v != nullptr) {
    // `additional` is a list, which the schema's types cannot express: read_additional checks it.
    s.validation = read_section(validation_binding(), without(*v, "additional"), "validation");
    if (c != nullptr) {
      c->require_keys_in({"plugin", "params"}, "'validation.collision'");
      if (const ConfigNode* p = c->find("plugin")) s.validation_collision.plugin = p->scalar();
      if (const ConfigNode* p = c->find("params")) s.validation_collision.params = *p;
    }
    if (const ConfigNode* a = v->is_map() ? v->find("additional") : nullptr)
      s.validation_additional = read_additional(*a);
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

/// `online`; a moving replan's budget, when given, must be positive (unset: replan_budget_s).
online::Settings read_online(const ConfigNode& o) {
  const auto binding = online_binding();
  const Params p = validate_section(binding.schema(), o, "online");
  if (p.was_set("moving_replan_budget_s") && !(p.get_real("moving_replan_budget_s") > 0))
    throw ConfigError(
        "section 'online', parameter 'moving_replan_budget_s': when given it must be in (0, 60] "
        "s; leave it out to use replan_budget_s",
        p.mark("moving_replan_budget_s"), "online.moving_replan_budget_s");
  return binding.bind(p);
}

/// `planner`: its stage and the core's time limit of each plan.
void read_planner(const ConfigNode& config, Setup& s) {
  s.planner.node = config.find("planner");
  s.planner.params = ConfigNode::make_map(config.mark(), "planner.params");
  if (s.planner.node == nullptr || s.planner.node->is_null()) {
    s.planner.plugin = PlannerSection{}.plugin;
    return;
  }
  const auto binding = planner_binding();
  const Params p = validate_section(binding.schema(), *s.planner.node, "planner");
  const PlannerSection planner = binding.bind(p);
  s.planner.plugin = planner.plugin;
  if (p.was_set("params")) s.planner.params = planner.params;
  s.planning_time_s = planner.time_limit_s;
}

/// The top level: its keys, the format version (first, so a newer config says so), its values.
std::uint64_t read_top(const ConfigNode& config) {
  const auto binding = top_binding();
  std::vector<std::string> allowed;
  for (const ParamSpec& spec : binding.schema().specs()) allowed.push_back(spec.name);
  allowed.insert(allowed.end(), {"plugin_paths", "robot", "scene", "task", "planner", "controller",
                                 "collision", "simulator", "execution", "validation", "online"});
  config.require_keys_in(allowed, "the pipeline config");
  if (const ConfigNode* v = config.find("schema"))
    if (v->as_int() != 1)
      v->fail("unsupported config schema " + v->scalar() + " (this recede reads schema 1)");
  ConfigNode values = ConfigNode::make_map(config.mark(), "");
  for (const ParamSpec& spec : binding.schema().specs())
    if (const ConfigNode* v = config.find(spec.name)) values.set(spec.name, *v);
  return read_section(binding, values, "top").seed;
}

/// Refuses a config whose worst-case work (docs/config_reference.md, "Work ceilings") is above
/// kMaxControlWork or kMaxValidationWork, naming the parameter to change.
void check_work(const ConfigNode& config, const Setup& s) {
  const double bodies = std::max(1, s.robot->num_collision_bodies());
  const ExecutionSection& e = s.execution;
  const double duration_s = e.max_duration_s + e.settle_time_s;
  const double steps = std::ceil(duration_s / e.control_period_s);
  const double control = steps * bodies;
  if (control > kMaxControlWork)
    fail_at(config, "execution", "control_period_s",
            "the run may take " + num_text(steps) + " control steps ((max_duration_s + " +
                "settle_time_s) / control_period_s) x " + num_text(bodies) +
                " robot collision bodies = " + num_text(control) + ", above the ceiling of " +
                num_text(kMaxControlWork) +
                ": raise execution.control_period_s or lower execution.max_duration_s");
  const double vmax = s.robot->limits().velocity().maxCoeff();
  const double plans = 1.0 + (e.preflight_check ? 1.0 + e.preflight_replans : 0.0);
  const double configurations = 2 * steps + duration_s * vmax / s.validation.resolution_rad;
  const double validation = configurations * bodies * plans;
  if (validation > kMaxValidationWork)
    fail_at(config, "validation", "resolution_rad",
            "validating the run may take up to " + num_text(configurations) +
                " configurations (velocity limit " + num_text(vmax) + " rad/s over " +
                num_text(duration_s) + " s at " + num_text(s.validation.resolution_rad) +
                " rad) x " + num_text(bodies) + " bodies x " + num_text(plans) + " checks = " +
                num_text(validation) + ", above the ceiling of " + num_text(kMaxValidationWork) +
                ": raise validation.resolution_rad or lower execution.max_duration_s");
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

Setup read_setup(const ConfigNode& config, std::optional<std::uint64_t> seed_override) {
  if (!config.is_map()) config.fail("a pipeline config must be a map");
  Setup s;
  s.seed = read_top(config);
  if (seed_override) {
    if (*seed_override > kMaxSeed)
      throw Error("--seed must be in [0, 2^53 = 9007199254740992] (got " +
                  std::to_string(*seed_override) + ")");
    s.seed = *seed_override;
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
  t.require_keys_in(keys_of(task_schema()), "'task'");
  s.start = read_configuration(t.at("start"), *s.robot, "task.start");
  s.goal = read_configuration(t.at("goal"), *s.robot, "task.goal");

  s.collision = read_stage(config, "collision", "fcl");
  read_planner(config, s);
  s.controller = read_stage(config, "controller", "");
  s.simulator = read_stage(config, "simulator", "kinematic");
  if (const ConfigNode* e = config.find("execution"))
    s.execution = read_section(execution_binding(), *e, "execution");
  read_validation(config, s);
  if (const ConfigNode* o = config.find("online")) s.online = read_online(*o);
  check_work(config, s);
  return s;
}

void check_stage(const Stage& st, Kind kind) {
  const ParamSchema schema = Registry::instance().schema(kind, st.plugin);
  (void)validate_params(schema, st.params, st.plugin);
}

/// The scene plugin's instance, created over `context`, and its scene loaded into `s.scene` with
/// the bounds of a scene file. Null for a scene given in the config.
PluginPtr<SceneSource> load_scene(const ConfigNode& config, Setup& s, RunContext& context) {
  if (!s.scene_from_plugin) return {};
  auto source = Registry::instance().create<SceneSource>(Kind::kScene, s.scene_stage.plugin,
                                                         s.scene_stage.params, context);
  s.scene = source->load();
  check_plugin_scene(config, s.scene);
  context.set_scene(s.scene);
  return source;
}

}  // namespace

void StderrLogger::log(LogLevel level, std::string_view message) {
  if (quiet_ && level < LogLevel::kWarning) return;
  static const char* names[] = {"debug", "info", "warning", "error"};
  std::cerr << "[recede " << names[static_cast<int>(level)] << "] " << message << "\n";
}

PreparedRun::PreparedRun(const ConfigNode& config, std::optional<std::uint64_t> seed_override,
                         bool quiet)
    : setup_(read_setup(config, seed_override)),
      logger_(quiet),
      context_(*setup_.robot, setup_.scene, setup_.seed, logger_),
      source_(load_scene(config, setup_, context_)) {
  if (setup_.scene.dynamic()) check_online_samples(config, setup_, setup_.scene);
  // Every plugin's parameters, before anything but the scene plugin is constructed.
  check_stage(setup_.collision, Kind::kCollision);
  check_stage(setup_.planner, Kind::kPlanner);
  check_stage(setup_.controller, Kind::kController);
  check_stage(setup_.simulator, Kind::kSimulator);
  check_stage(setup_.validation_collision, Kind::kCollision);
  for (const Stage& st : setup_.validation_additional) check_stage(st, Kind::kCollision);
}

/// ConfigError at `section.key` (its position when the config has it, else the config's).
[[noreturn]] void fail_at(const ConfigNode& config, const char* section, const char* key,
                          const std::string& message) {
  const ConfigNode* sec = config.find(section);
  const ConfigNode* v = sec != nullptr && sec->is_map() ? sec->find(key) : nullptr;
  throw ConfigError(message, v != nullptr ? v->mark() : config.mark(),
                    std::string(section) + "." + key);
}

/// Spacing of the obstacle poses the online loop checks: close enough that the safety margin
/// covers the motion between them.
double obstacle_sample_dt(const online::Settings& settings, double vmax_m_s) {
  return std::min(0.05, settings.safety_margin_m > 0 && vmax_m_s > 0
                            ? 2 * settings.safety_margin_m / vmax_m_s
                            : (vmax_m_s > 0 ? 0.01 : 10.0));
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

}  // namespace pipeline

bool is_exact_collision_backend(std::string_view plugin) { return plugin == "fcl"; }

void require_exact_params(const std::string& plugin, const ConfigNode& params) {
  for (const auto& [key, value] : pipeline::exactness_flags(plugin))
    if (const ConfigNode* p = params.is_map() ? params.find(key) : nullptr)
      if (p->as_bool() != value)
        p->fail("the validator must check the reference geometry exactly: " + key + " must be " +
                (value ? "true" : "false") + " here");
}

}  // namespace recede
