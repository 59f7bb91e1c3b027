#pragma once
// Internal to the pipeline: a config read and checked once into what a run (or `recede validate`)
// needs before any plugin but the scene plugin exists.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/scene_source.hpp>

#include "../online.hpp"
#include "sections.hpp"

namespace recede::pipeline {

/// Log lines on stderr; quiet keeps warnings and errors only.
class StderrLogger final : public Logger {
 public:
  explicit StderrLogger(bool quiet) : quiet_(quiet) {}
  void log(LogLevel level, std::string_view message) override;

 private:
  bool quiet_;
};

/// A plugin section of the config: the plugin's name and its parameters.
struct Stage {
  std::string plugin;
  ConfigNode params;
  const ConfigNode* node = nullptr;
};

/// Everything built from a config before anything runs.
struct Setup {
  std::optional<RobotModel> robot;
  Scene scene;
  std::uint64_t seed = 0;  ///< the config's, or the command line's
  JointVector start, goal;
  double planning_time_s = 10.0;  ///< planner.time_limit_s
  ExecutionSection execution;
  ValidationSection validation;  ///< its numbers; the validator's stages are below
  Stage scene_stage, collision, planner, controller, simulator, validation_collision;
  std::vector<Stage> validation_additional;  ///< approximate checkers that only add verdicts
  bool scene_from_plugin = false;
  online::Settings online;  ///< used when the scene has moving obstacles
};

/// The config read and fully checked, once: the Setup, the plugins' context over it and the scene
/// plugin that made its scene (kept: a streamed scene updates it during the run). Not movable:
/// the context refers to the Setup's robot and scene.
class PreparedRun {
 public:
  /// Throws the first config or plugin error, in the order `recede validate` reports them.
  PreparedRun(const ConfigNode& config, std::optional<std::uint64_t> seed_override, bool quiet);
  PreparedRun(const PreparedRun&) = delete;
  PreparedRun& operator=(const PreparedRun&) = delete;

  const Setup& setup() const { return setup_; }
  RunContext& context() { return context_; }
  Logger& logger() { return logger_; }
  /// The scene plugin's instance, null for a scene given in the config.
  SceneSource* scene_source() const { return source_.get(); }

 private:
  Setup setup_;
  StderrLogger logger_;
  RunContext context_;
  PluginPtr<SceneSource> source_;
};

/// ConfigError at `section.key` (its position when the config has it, else the config's).
[[noreturn]] void fail_at(const ConfigNode& config, const char* section, const char* key,
                          const std::string& message);

/// Spacing of the obstacle poses the online loop checks: close enough that the safety margin
/// covers the motion between them.
double obstacle_sample_dt(const online::Settings& settings, double vmax_m_s);

/// The planning collision plugin's parameters for checking a controller's predicted motion:
/// without padding and, when the validator uses the same plugin, with its narrow phase.
ConfigNode exact_collision_params(const Setup& s, const ParamSchema& schema);

}  // namespace recede::pipeline
