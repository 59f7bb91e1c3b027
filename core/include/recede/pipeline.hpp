#pragma once
// The pipeline: config -> scene -> collision -> planner -> controller + simulator -> validation.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <recede/config.hpp>
#include <recede/error.hpp>

namespace recede {

struct RunOptions {
  std::filesystem::path out_dir;      ///< created if missing; empty = write nothing
  std::optional<std::uint64_t> seed;  ///< overrides the config's seed
  bool quiet = false;
};

struct RunOutcome {
  bool success = false;
  ExitCode exit_code = ExitCode::kSuccess;
  std::string message;
  std::string metrics_json;  ///< the metrics.json text
};

/// Runs a loaded config. Config and plugin problems throw (ConfigError, PluginError); a task that
/// fails returns success=false with exit code kTaskFailed and the reason.
RunOutcome run_pipeline(const ConfigNode& config, const RunOptions& options);

/// Checks a config fully (top-level keys, robot, scene, every plugin's parameters) without
/// running anything. Throws the first error.
void validate_pipeline_config(const ConfigNode& config);

}  // namespace recede
