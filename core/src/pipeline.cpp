// The pipeline runner behind `recede run` and `recede validate`.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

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
  if (n.is_scalar()) {
    for (const auto& [name, q] : robot.named_states())
      if (name == n.scalar()) return q;
    n.fail(std::string(what) + " '" + n.scalar() + "' is not a named state of the robot's SRDF");
  }
  const std::vector<double> v = n.as_double_vector();
  if (static_cast<int>(v.size()) != robot.dof())
    n.fail(std::string(what) + " has " + std::to_string(v.size()) + " values but the robot has " +
           std::to_string(robot.dof()) + " joints");
  JointVector q(robot.dof());
  for (int i = 0; i < robot.dof(); ++i) q[i] = v[static_cast<std::size_t>(i)];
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
  bool scene_from_plugin = false;
  online::Settings online;  ///< used when the scene has moving obstacles
};

Setup read_setup(const ConfigNode& config, const RunOptions* options) {
  if (!config.is_map()) config.fail("a pipeline config must be a map");
  config.require_keys_in(kTopKeys, "the pipeline config");
  Setup s;
  if (const ConfigNode* v = config.find("schema"))
    if (v->as_int() != 1)
      v->fail("unsupported config schema " + v->scalar() + " (this recede reads schema 1)");
  s.seed = config.has("seed") ? static_cast<std::uint64_t>(config.at("seed").as_int()) : 1;
  if (options != nullptr && options->seed) s.seed = *options->seed;

  std::vector<fs::path> plugin_paths;
  if (const ConfigNode* pp = config.find("plugin_paths"))
    for (const auto& e : pp->elements()) plugin_paths.push_back(e.as_path());
  Registry::instance().scan(plugin_paths);

  const ConfigNode& r = config.at("robot");
  r.require_keys_in({"urdf", "limits", "srdf", "package_paths"}, "'robot'");
  RobotLoadOptions ro;
  ro.urdf = r.at("urdf").as_path();
  if (!fs::exists(ro.urdf))
    r.at("urdf").fail("URDF file '" + ro.urdf.string() + "' does not exist");
  if (const ConfigNode* l = r.find("limits")) {
    ro.limits = l->as_path();
    if (!fs::exists(ro.limits)) l->fail("limits file '" + ro.limits.string() + "' does not exist");
  }
  if (const ConfigNode* l = r.find("srdf")) {
    ro.srdf = l->as_path();
    if (!fs::exists(ro.srdf)) l->fail("SRDF file '" + ro.srdf.string() + "' does not exist");
  }
  if (const ConfigNode* pp = r.find("package_paths"))
    for (const auto& e : pp->elements()) ro.package_paths.push_back(e.as_path());
  s.robot = RobotModel::load(ro);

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
    if (const ConfigNode* tl = s.planner.node->find("time_limit_s")) {
      s.planning_time_s = tl->as_double();
      if (!(s.planning_time_s > 0)) tl->fail("time_limit_s must be > 0");
    }
  s.controller = read_stage(config, "controller", "");
  s.simulator = read_stage(config, "simulator", "kinematic");

  if (const ConfigNode* e = config.find("execution")) {
    e->require_keys_in(
        {"control_period_s", "max_duration_s", "goal_tolerance_rad",
         "goal_velocity_tolerance_rad_s", "settle_time_s", "preflight_check", "preflight_replans"},
        "'execution'");
    auto positive = [&](const char* key, double& out) {
      if (const ConfigNode* v = e->find(key)) {
        out = v->as_double();
        if (!(out > 0)) v->fail(std::string(key) + " must be > 0");
      }
    };
    positive("control_period_s", s.control_period_s);
    positive("max_duration_s", s.max_duration_s);
    positive("goal_tolerance_rad", s.goal_tolerance_rad);
    positive("goal_velocity_tolerance_rad_s", s.goal_velocity_tolerance);
    if (const ConfigNode* v = e->find("settle_time_s")) {
      s.settle_time_s = v->as_double();
      if (!(s.settle_time_s >= 0)) v->fail("settle_time_s must be >= 0");
    }
    if (const ConfigNode* v = e->find("preflight_check")) s.preflight_check = v->as_bool();
    if (const ConfigNode* v = e->find("preflight_replans")) {
      const std::int64_t r = v->as_int();
      if (r < 0 || r > 100) v->fail("preflight_replans must be in [0, 100]");
      s.preflight_replans = static_cast<int>(r);
    }
  }
  s.validation_collision.plugin = "fcl";
  s.validation_collision.params =
      ConfigNode::make_map(config.mark(), "validation.collision.params");
  if (const ConfigNode* v = config.find("validation")) {
    v->require_keys_in({"collision", "resolution_rad", "clearance_stride"}, "'validation'");
    if (const ConfigNode* c = v->find("collision")) {
      c->require_keys_in({"plugin", "params"}, "'validation.collision'");
      if (const ConfigNode* p = c->find("plugin")) s.validation_collision.plugin = p->scalar();
      if (const ConfigNode* p = c->find("params")) s.validation_collision.params = *p;
    }
  }
  // The independent check must not share the planner's shortcuts: the default validator is `fcl`
  // with FCL's own primitive narrow phase (libccd), not the GJK/EPA the planning `fcl` uses.
  if (s.validation_collision.plugin == "fcl" &&
      !s.validation_collision.params.has("narrow_phase")) {
    const std::string path = s.validation_collision.params.path();
    s.validation_collision.params.set(
        "narrow_phase", ConfigNode::make_scalar("fcl", config.mark(), path + ".narrow_phase"));
  }
  if (const ConfigNode* o = config.find("online")) {
    o->require_keys_in({"lookahead_s", "check_period_s", "check_resolution_rad", "replan_budget_s",
                        "retry_period_s", "safety_margin_m", "stop_policy", "timing_margin",
                        "escape_budget_s", "moving_replan", "moving_replan_budget_s"},
                       "'online'");
    auto positive = [&](const char* key, double& out, double max) {
      if (const ConfigNode* v = o->find(key)) {
        out = v->as_double();
        if (!(out > 0) || out > max)
          v->fail(std::string(key) + " must be in (0, " + std::to_string(max) + "]");
      }
    };
    positive("lookahead_s", s.online.lookahead_s, 10.0);
    positive("check_period_s", s.online.check_period_s, 1.0);
    positive("check_resolution_rad", s.online.check_resolution_rad, 0.1);
    positive("replan_budget_s", s.online.replan_budget_s, 60.0);
    positive("retry_period_s", s.online.retry_period_s, 10.0);
    positive("escape_budget_s", s.online.escape_budget_s, 10.0);
    positive("moving_replan_budget_s", s.online.moving_replan_budget_s, 60.0);
    if (const ConfigNode* v = o->find("timing_margin")) {
      s.online.timing_margin = v->as_double();
      if (!(s.online.timing_margin >= 0) || s.online.timing_margin > 1)
        v->fail("timing_margin must be in [0, 1] (seconds of timing error per second ahead)");
    }
    if (const ConfigNode* v = o->find("safety_margin_m")) {
      s.online.safety_margin_m = v->as_double();
      if (!(s.online.safety_margin_m >= 0) || s.online.safety_margin_m > 0.5)
        v->fail("safety_margin_m must be in [0, 0.5]");
    }
    if (const ConfigNode* v = o->find("moving_replan")) {
      const std::string b = v->scalar();
      if (b != "true" && b != "false")
        v->fail(
            "moving_replan must be true or false (replan from the moving state, or only at "
            "rest)");
      s.online.moving_replan = b == "true";
    }
    if (const ConfigNode* v = o->find("stop_policy")) {
      s.online.stop_policy = v->scalar();
      if (s.online.stop_policy != "brake")
        v->fail("stop_policy '" + s.online.stop_policy +
                "' is not known (brake: decelerate to rest at the jerk/acceleration limits, then "
                "replan)");
    }
  }
  if (const ConfigNode* v = config.find("validation")) {
    if (const ConfigNode* x = v->find("resolution_rad")) {
      s.validation_resolution_rad = x->as_double();
      if (!(s.validation_resolution_rad > 0) || s.validation_resolution_rad > 0.1)
        x->fail("resolution_rad must be in (0, 0.1]");
    }
    if (const ConfigNode* x = v->find("clearance_stride")) {
      s.clearance_stride = static_cast<int>(x->as_int());
      if (s.clearance_stride < 1) x->fail("clearance_stride must be >= 1");
    }
  }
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

}  // namespace

void validate_pipeline_config(const ConfigNode& config) {
  Setup s = read_setup(config, nullptr);
  if (s.scene_from_plugin) {  // scene data is input too: load it (nothing runs)
    StderrLogger logger(true);
    RunContext context(*s.robot, s.scene, s.seed, logger);
    auto source = Registry::instance().create<SceneSource>(Kind::kScene, s.scene_stage.plugin,
                                                           s.scene_stage.params, context);
    (void)source->load();
  }
  check_stage(s.collision, Kind::kCollision);
  check_stage(s.planner, Kind::kPlanner);
  check_stage(s.controller, Kind::kController);
  check_stage(s.simulator, Kind::kSimulator);
  check_stage(s.validation_collision, Kind::kCollision);
}

RunOutcome run_pipeline(const ConfigNode& config, const RunOptions& options) {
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
    if (registry.find(Kind::kScene, s.scene_stage.plugin).has_capability("scene_updates"))
      stream = static_cast<SceneStream*>(source.get());
    record_params("scene", s.scene_stage, Kind::kScene);
  }
  context.set_scene(s.scene);
  record_params("collision", s.collision, Kind::kCollision);
  record_params("planner", s.planner, Kind::kPlanner);
  record_params("controller", s.controller, Kind::kController);
  record_params("simulator", s.simulator, Kind::kSimulator);
  {  // the validator's collision plugin, with every parameter (e.g. fcl's narrow_phase: fcl)
    const Params p =
        validate_params(registry.schema(Kind::kCollision, s.validation_collision.plugin),
                        s.validation_collision.params, s.validation_collision.plugin);
    ConfigNode val = ConfigNode::make_map({}, "");
    if (const ConfigNode* old = resolved.find("validation")) val = *old;
    ConfigNode c = ConfigNode::make_map({}, "");
    c.set("plugin", ConfigNode::make_scalar(s.validation_collision.plugin, {}, ""));
    c.set("params", p.to_node());
    val.set("collision", std::move(c));
    resolved.set("validation", std::move(val));
  }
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

  nlohmann::json m;
  m["success"] = false;
  m["seed"] = s.seed;
  m["plugins"] = {{"planner", s.planner.plugin},
                  {"controller", s.controller.plugin},
                  {"collision", s.collision.plugin},
                  {"simulator", s.simulator.plugin},
                  {"validation_collision", s.validation_collision.plugin}};
  m["planning_time_s"] = 0.0;
  m["controller_time_s"] = 0.0;
  m["execution_time_s"] = 0.0;
  m["final_error_rad"] = nullptr;
  m["max_limit_violation"] = 0.0;
  m["min_clearance_m"] = nullptr;
  m["collision_free"] = false;
  RunOutcome out;
  Trajectory trajectory;

  auto finish = [&](bool success, const std::string& message) {
    m["success"] = success;
    m["message"] = message;
    out.success = success;
    out.exit_code = success ? ExitCode::kSuccess : ExitCode::kTaskFailed;
    out.message = message;
    out.metrics_json = m.dump(2);
    if (!options.out_dir.empty()) {
      fs::create_directories(options.out_dir);
      std::ofstream(options.out_dir / "metrics.json") << out.metrics_json << "\n";
      std::ofstream(options.out_dir / "config.resolved.yaml") << resolved.to_yaml();
      write_trajectory_csv(options.out_dir / "trajectory.csv", trajectory, robot.joint_names());
    }
    return out;
  };

  if (s.scene.dynamic())
    for (const Stage* st : {&s.collision, &s.validation_collision})
      if (!registry.find(Kind::kCollision, st->plugin).has_capability("moving_obstacles"))
        throw PluginError("the scene has moving obstacles but collision plugin '" + st->plugin +
                              "' does not declare the 'moving_obstacles' capability",
                          st->plugin);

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
  // A streamed scene (online loop): from t_s on, the validator checker over `scene`.
  struct StreamValidator {
    double t_s;
    PluginPtr<CollisionChecker> checker;
    const Scene* scene;
  };
  std::vector<StreamValidator> stream_validators;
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
    ValidationReport report;
    if (stream_validators.empty()) {
      report = validate_trajectory(trajectory, robot.limits(), *validator_checker, vo);
    } else {  // a streamed scene: each part of the trajectory against the scene of its time
      report.min_clearance_m = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < stream_validators.size(); ++i) {
        const double t0 = stream_validators[i].t_s;
        const double t1 = i + 1 < stream_validators.size()
                              ? stream_validators[i + 1].t_s
                              : std::numeric_limits<double>::infinity();
        Trajectory part;
        for (const auto& smp : trajectory)
          if (smp.t_s >= t0 && smp.t_s < t1) part.push_back(smp);
        if (part.empty()) continue;
        ValidationOptions vp = vo;
        vp.scene = s.scene.dynamic() ? stream_validators[i].scene : nullptr;
        const ValidationReport r =
            validate_trajectory(part, robot.limits(), *stream_validators[i].checker, vp);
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
    }
    m["validation"] = {{"plugin", s.validation_collision.plugin},
                       {"resolution_rad", vo.resolution_rad},
                       {"configurations_checked", report.configurations_checked},
                       {"within_limits", report.within_limits},
                       {"first_violation", report.first_violation},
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
    // Obstacle samples close enough that the margin covers the motion between them.
    const double sample_dt = std::min(0.05, s.online.safety_margin_m > 0 && vmax > 0
                                                ? 2 * s.online.safety_margin_m / vmax
                                                : (vmax > 0 ? 0.01 : 10.0));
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
    if (!options.out_dir.empty()) {
      fs::create_directories(options.out_dir);
      std::ofstream csv(options.out_dir / "events.csv");
      csv << "t_s,kind,ok,duration_s,detail,reason,from_state,warm_start,handover_t_s,"
             "speed_at_handover_rad_s,handover_jump\n";
      auto opt = [](double v) {
        std::ostringstream o;
        if (std::isfinite(v)) o << v;
        return o.str();
      };
      for (const auto& e : lr.events)
        csv << e.t_s << "," << e.kind << "," << (e.ok ? 1 : 0) << "," << e.duration_s << ",\""
            << e.detail << "\",\"" << e.reason << "\"," << e.from_state << "," << e.warm_start
            << "," << opt(e.handover_t_s) << "," << opt(e.handover_speed_rad_s) << ","
            << opt(e.handover_jump) << "\n";
    }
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

}  // namespace recede
