#pragma once
// The pipeline: config -> scene -> collision -> planner -> controller + simulator -> validation.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/validator.hpp>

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

// Ranges of the core numbers and ceilings on the work a config implies (docs/config_reference.md).
inline constexpr double kMinControlPeriodS = 1e-5;
inline constexpr double kMaxControlPeriodS = 1.0;
inline constexpr double kMaxDurationS = 3600.0;  ///< max_duration_s, planner.time_limit_s
inline constexpr std::uint64_t kMaxSeed = std::uint64_t{1} << 53;  ///< seeds are in [0, 2^53]
/// Control steps ((max_duration_s + settle_time_s) / control_period_s) x robot collision bodies.
inline constexpr double kMaxControlWork = 5e7;
/// Validated configurations (an upper bound from the velocity limits and validation.resolution_rad,
/// once for the validation and once per preflight plan) x robot collision bodies.
inline constexpr double kMaxValidationWork = 1e9;
/// Online loop: obstacle poses per window ((replan_budget_s + lookahead_s) / sample spacing).
inline constexpr double kMaxObstacleSamples = 1e4;

/// Runs a loaded config. Config and plugin problems throw (ConfigError, PluginError); a task that
/// fails returns success=false with exit code kTaskFailed and the reason. With an out_dir, its
/// metrics.json says "run in progress" from the start and, on every error, success false with
/// the error and its exit code.
RunOutcome run_pipeline(const ConfigNode& config, const RunOptions& options);

/// Checks a config fully (top-level keys, robot, scene, every plugin's parameters, the bounds and
/// the work estimate) without running anything. Throws the first error.
void validate_pipeline_config(const ConfigNode& config);

/// The collision plugins the validator may be: exact on the reference geometry (meshes,
/// primitives, octrees as given), not approximations of it. Today: fcl.
bool is_exact_collision_backend(std::string_view plugin);

/// Throws ConfigError at the offending parameter when `params` turn off what keeps `plugin` exact
/// (fcl: self_collision or use_meshes false).
void require_exact_params(const std::string& plugin, const ConfigNode& params);

// --- outputs ---

/// Writes `file` atomically: into a temporary file in the same folder, then renamed over it.
/// Every write is checked; on failure the old file stays and Error (exit 2) names the file.
void write_file_atomic(const std::filesystem::path& file,
                       const std::function<void(std::ostream&)>& write);
void write_file_atomic(const std::filesystem::path& file, std::string_view content);

/// A table written row by row into `<file>.partial` and renamed to `file` by commit(), so an
/// interrupted writer leaves the previous `file` as it was. Writes are checked (Error, exit 2,
/// naming the file) by check() and commit().
class PartialFile {
 public:
  explicit PartialFile(std::filesystem::path file);
  std::ostream& stream() { return out_; }
  const std::filesystem::path& file() const noexcept { return file_; }
  void check();
  void commit();

 private:
  std::filesystem::path file_, partial_;
  std::ofstream out_;
};

/// Creates the output folder `dir` if missing; Error (exit 2) when it cannot be a folder.
void create_output_folder(const std::filesystem::path& dir);

/// Creates `out_dir` (create_output_folder), replaces its metrics.json by
/// one that says `success: false, error: "run in progress"` and removes a previous run's
/// trajectory.csv, config.resolved.yaml and events.csv. Nothing when out_dir is empty.
void begin_run_output(const std::filesystem::path& out_dir);

/// metrics.json for a run that ended without one (an error, a crashed child process):
/// `{success: false, message, error: message, exit_code}`, written atomically. Throws like
/// write_file_atomic.
void write_failure_metrics(const std::filesystem::path& out_dir, const std::string& message,
                           int exit_code);

/// load_config for `recede run`: begin_run_output first, then on any error a failure
/// metrics.json before the error is rethrown.
ConfigNode load_run_config(const std::filesystem::path& file,
                           const std::vector<std::string>& overrides,
                           const std::filesystem::path& out_dir);

}  // namespace recede
