// The core's own config sections declared once: key, unit, default, range and a line of doc.
#include "sections.hpp"

#include <limits>
#include <utility>

#include <recede/core_sections.hpp>
#include <recede/pipeline.hpp>
#include <recede/validator.hpp>

namespace recede {

namespace pipeline {

namespace {

/// The smallest positive double: a schema range is closed, so "(0, max]" is [kPositive, max].
constexpr double kPositive = std::numeric_limits<double>::denorm_min();

/// A list-valued key (default empty), checked by the code that reads it.
ParamSpec list_spec(std::string name, std::string doc) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::kNode;
  s.default_value = "[]";
  s.doc = std::move(doc);
  return s;
}

}  // namespace

ParamBinding<TopSection> top_binding() {
  return ParamBinding<TopSection>()
      .integer("schema", &TopSection::schema, 1, 1,
               "config format version; this recede reads schema 1")
      .string("name", &TopSection::name, "free text, not read by the pipeline")
      .string("description", &TopSection::description, "free text, not read by the pipeline")
      .integer("seed", &TopSection::seed, 0, static_cast<double>(kMaxSeed),
               "seed of the run, passed to every plugin and the planning problem "
               "(`recede run --seed N` overrides it); preflight re-plans use seed + 1, + 2, ...");
}

ParamBinding<PlannerSection> planner_binding() {
  return ParamBinding<PlannerSection>()
      .string("plugin", &PlannerSection::plugin, "the planner plugin")
      .node("params", &PlannerSection::params, "the planner's parameters (its schema)")
      .real("time_limit_s", &PlannerSection::time_limit_s, "s", kPositive, kMaxDurationS,
            "time limit of each plan (each preflight re-plan too; online: of the first plan)");
}

ParamBinding<ExecutionSection> execution_binding() {
  using E = ExecutionSection;
  return ParamBinding<E>()
      .real("control_period_s", &E::control_period_s, "s", kMinControlPeriodS, kMaxControlPeriodS,
            "controller and simulator step; one trajectory row per step")
      .real("max_duration_s", &E::max_duration_s, "s", kPositive, kMaxDurationS,
            "at most ceil(max_duration_s / control_period_s) control steps; a controller still "
            "running then fails the run")
      .real("goal_tolerance_rad", &E::goal_tolerance_rad, "rad", kPositive, 1.0,
            "success needs the final largest joint error max |q - goal| at most this")
      .real("goal_velocity_tolerance_rad_s", &E::goal_velocity_tolerance_rad_s, "rad/s", kPositive,
            10.0, "success needs the final largest joint speed max |qd| at most this")
      .real("settle_time_s", &E::settle_time_s, "s", 0.0, 600.0,
            "after the controller finishes, the goal is held until both tolerances hold, at most "
            "this long")
      .boolean("preflight_check", &E::preflight_check,
               "check the controller's predicted motion before executing a plan; a predicted "
               "collision means a new plan (static runs only)")
      .integer("preflight_replans", &E::preflight_replans, 0, 100,
               "new plans after a predicted collision, with seeds seed + 1, seed + 2, ...");
}

ParamBinding<ValidationSection> validation_binding() {
  using V = ValidationSection;
  return ParamBinding<V>()
      .node("collision", &V::collision,
            "the validator's collision plugin {plugin, params}: an exact backend (default "
            "{plugin: fcl})")
      .node("additional", &V::additional,
            "a list of {plugin, params}: further checkers whose verdicts are only recorded")
      .real("resolution_rad", &V::resolution_rad, "rad", kMinResolutionRad, kMaxResolutionRad,
            "largest joint step between checked configurations (the preflight check's too)")
      .integer("clearance_stride", &V::clearance_stride, 1, 1e6,
               "minimum clearance is computed at every Nth sample");
}

ParamBinding<online::Settings> online_binding() {
  using O = online::Settings;
  return ParamBinding<O>()
      .real("lookahead_s", &O::lookahead_s, "s", kPositive, 10.0,
            "the remaining motion is checked against the obstacles over [t, t + lookahead_s]")
      .real("check_period_s", &O::check_period_s, "s", 1e-4, 1.0,
            "how often the predicted motion is re-checked")
      .real("check_resolution_rad", &O::check_resolution_rad, "rad", kMinResolutionRad,
            kMaxResolutionRad, "joint-space resolution of those checks")
      .real("replan_budget_s", &O::replan_budget_s, "s", kPositive, 60.0,
            "time limit of each replan; the new plan takes over this much later")
      .real("retry_period_s", &O::retry_period_s, "s", 1e-4, 10.0,
            "wait after a failed replan before the next")
      .real("safety_margin_m", &O::safety_margin_m, "m", 0.0, 0.5,
            "added to the planning collision plugin's padding_m for the moving obstacles")
      .choice("stop_policy", &O::stop_policy, {"brake"},
              "brake: decelerate to rest at the jerk and acceleration limits, then replan")
      .real("timing_margin", &O::timing_margin, "s/s", 0.0, 1.0,
            "time-indexed checks widen a sample predicted tau ahead by +- timing_margin * tau")
      .real("escape_budget_s", &O::escape_budget_s, "s", kPositive, 10.0,
            "search time for an escape motion; the arm holds meanwhile")
      .boolean("moving_replan", &O::moving_replan,
               "replan from the state the arm will have moving_replan_budget_s later, while "
               "moving; false: brake to rest first")
      .real("moving_replan_budget_s", &O::moving_replan_budget_s, "s", 0.0, 60.0,
            "time limit of a replan from the moving state; when given in (0, 60]; unset: "
            "replan_budget_s");
}

ParamSchema robot_schema() {
  ParamSchema s;
  s.path("urdf", "",
         "the robot's URDF; must exist. Collision geometry: primitives and meshes; visual meshes "
         "are never read",
         true);
  s.path("limits", "",
         "joint limits file (velocity, acceleration, jerk per joint); must exist. Required in "
         "practice: without it loading fails (a URDF has no acceleration or jerk limits)");
  s.path("srdf", "",
         "optional SRDF; must exist when given. Read: <disable_collisions> (self-collision pairs "
         "never checked), <group>, <group_state> (named states for task.start / task.goal)");
  s.add(list_spec("package_paths",
                   "a list of folders: roots for package://NAME/... and relative mesh URIs, tried "
                   "after the URDF's own folder and before RECEDE_PACKAGE_PATH's"));
  s.add(list_spec("allow_links_without_collision",
                   "a list of link names that may have <visual> but no <collision> geometry "
                   "(model integrity); each must be a link of the URDF without collision "
                   "geometry, listed once; listing every link allows a robot without any "
                   "collision geometry"));
  return s;
}

ParamSchema task_schema() {
  ParamSchema s;
  const double inf = std::numeric_limits<double>::infinity();
  s.add({"start", ParamType::kNode, "", "rad", -inf, inf, {},
         "a named state of the SRDF (e.g. ready), or one angle per actuated joint; must lie "
         "within the position limits (tolerance 1e-9 rad)",
         true});
  s.add({"goal", ParamType::kNode, "", "rad", -inf, inf, {},
         "the same, for the goal (reached at rest)", true});
  return s;
}

std::vector<std::string> keys_of(const ParamSchema& schema) {
  std::vector<std::string> keys;
  for (const ParamSpec& spec : schema.specs()) keys.push_back(spec.name);
  return keys;
}

Params validate_section(const ParamSchema& schema, const ConfigNode& node,
                        const std::string& section) {
  try {
    return validate_params(schema, node, section);
  } catch (const ConfigError& e) {
    // validate_params names its owner a plugin; here the owner is a core section.
    const std::string plugin = "plugin '" + section + "'";
    const std::string map = "parameters of " + plugin;
    std::string detail = e.detail();
    if (detail.rfind(plugin, 0) == 0) {
      detail.replace(0, plugin.size(), "section '" + section + "'");
    } else if (detail.rfind(map, 0) == 0) {
      detail.replace(0, map.size(), "section '" + section + "'");
    }
    throw ConfigError(detail, e.mark(), e.key_path());
  }
}

}  // namespace pipeline

std::vector<CoreSection> core_sections() {
  return {
      {"top", "the config's top level: format version, free text, the run's seed",
       pipeline::top_binding().schema()},
      {"robot", "the robot: URDF, joint limits, SRDF, mesh folders", pipeline::robot_schema()},
      {"task", "the motion asked for: start and goal configurations", pipeline::task_schema()},
      {"planner", "the planner stage: its plugin and the core's time limit of each plan",
       pipeline::planner_binding().schema()},
      {"execution", "the control loop: period, duration, goal tolerances, preflight check",
       pipeline::execution_binding().schema()},
      {"validation", "the independent re-check of the executed trajectory",
       pipeline::validation_binding().schema()},
      {"online", "the online loop, used with moving obstacles or a streamed scene",
       pipeline::online_binding().schema()},
  };
}

}  // namespace recede
