#pragma once
// Internal to the pipeline: the core's own config sections, each an options struct (fields named
// as the YAML keys, defaults as member values) declared once with a ParamBinding.
#include <cstdint>
#include <string>
#include <vector>

#include <recede/config.hpp>
#include <recede/param_binding.hpp>

#include "../online.hpp"

namespace recede::pipeline {

/// The top level's own values (its other keys are sections, `plugin_paths` and the robot).
struct TopSection {
  std::int64_t schema = 1;
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
};

/// `planner`: the plugin reference and the core's time limit of each plan.
struct PlannerSection {
  std::string plugin = "direct";
  ConfigNode params;
  double time_limit_s = 10.0;
};

struct ExecutionSection {
  double control_period_s = 1e-3;
  double max_duration_s = 60.0;
  double goal_tolerance_rad = 1e-3;
  double goal_velocity_tolerance_rad_s = 1e-3;
  double settle_time_s = 2.0;   ///< after the controller finishes, hold the goal this long at most
  bool preflight_check = true;  ///< check the controller's predicted motion before executing it
  int preflight_replans = 2;    ///< new plans (new seeds) after a predicted collision
};

/// `validation`'s numbers; its `collision` and `additional` plugin references are read apart.
struct ValidationSection {
  ConfigNode collision;
  ConfigNode additional;
  double resolution_rad = 0.005;
  int clearance_stride = 10;
};

ParamBinding<TopSection> top_binding();
ParamBinding<PlannerSection> planner_binding();
ParamBinding<ExecutionSection> execution_binding();
ParamBinding<ValidationSection> validation_binding();
ParamBinding<online::Settings> online_binding();
/// `robot` and `task`: their values are files, lists and joint configurations, checked where
/// they are read (read_robot_section, the pipeline's set-up); the schemas give their keys (the
/// unknown-key check) and their listing.
ParamSchema robot_schema();
ParamSchema task_schema();
/// The names a schema declares.
std::vector<std::string> keys_of(const ParamSchema& schema);

/// validate_params for a core section (`section` as in the config, "" for the top level):
/// the same checks and message form as a plugin's parameters, naming the section.
Params validate_section(const ParamSchema& schema, const ConfigNode& node,
                        const std::string& section);

}  // namespace recede::pipeline
