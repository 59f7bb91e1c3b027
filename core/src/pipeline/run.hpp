#pragma once
// Internal to the pipeline: one run's plugin instances and records, shared by the static run
// (plan, preflight, execute) and the online run (the online loop), and its conclusion.
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/controller.hpp>
#include <recede/pipeline.hpp>
#include <recede/planner.hpp>
#include <recede/plugin.hpp>
#include <recede/scene.hpp>
#include <recede/scene_stream.hpp>
#include <recede/simulator.hpp>
#include <recede/trajectory.hpp>

#include "setup.hpp"

namespace recede::pipeline {

/// The plugins a run executes with.
struct Instances {
  PluginPtr<CollisionChecker> checker;  ///< the planning collision backend
  PluginPtr<Planner> planner;
  PluginPtr<Controller> controller;
  PluginPtr<Simulator> simulator;
  bool dynamic_sim = false;  ///< the simulator integrates dynamics (its "dynamic" capability)
  PluginPtr<CollisionChecker> validator;  ///< the exact validator's checker
};

/// From t_s on (a streamed scene), the validator checker over `scene`.
struct StreamValidator {
  double t_s;
  PluginPtr<CollisionChecker> checker;
  const Scene* scene;
};

/// One run: its set-up, instances and what goes into its files.
struct Run {
  const ConfigNode& config;
  const Setup& setup;
  RunContext& context;
  Logger& logger;
  std::filesystem::path out_dir;  ///< empty: write nothing
  SceneUpdates* stream = nullptr;  ///< a scene that changes during the run (online loop)
  Instances plugins;
  ConfigNode resolved;  ///< config.resolved.yaml
  nlohmann::json metrics;
  Trajectory trajectory;
  std::string events_csv;                          ///< the online loop's events
  std::vector<StreamValidator> stream_validators;  ///< a streamed scene's validators, in time
};

/// How execution ended: what the conclusion needs.
struct Execution {
  ControlStatus status = ControlStatus::kRunning;
  long steps = 0;  ///< the control step the controller ended at
  long max_steps = 0;
  std::vector<double> step_times;
  double controller_time_s = 0.0;
  std::string running_message;  ///< why a run that still ran ended (empty: max_duration_s)
};

/// Control steps within max_duration_s.
long max_control_steps(const Setup& s);

/// The verdict into the run's metrics and, with an output folder, the run's files.
RunOutcome finish(Run& run, bool success, const std::string& message);

/// After execution: holds the goal while a dynamic simulator settles, validates what was executed
/// independently, records it and returns the verdict.
RunOutcome conclude(Run& run, const Execution& execution);

/// Plan, preflight, execute, conclude (a static scene).
RunOutcome run_static(Run& run);

/// The online loop (moving obstacles or a streamed scene), then conclude.
RunOutcome run_online(Run& run);

}  // namespace recede::pipeline
