#pragma once
// `recede experiment p2p CONFIG --out DIR`: the paper's point-to-point experiment.
#include <cstdint>
#include <optional>
#include <string>

namespace recede::cli {

struct ExperimentArgs {
  std::string kind;    ///< "p2p"
  std::string config;  ///< experiment YAML (configs/experiments/p2p_200.yaml)
  std::string out_dir = "out/p2p";
  /// Overrides experiment.pairs (p2p) or experiment.runs (dynamic); in [1, kMaxPairs].
  std::optional<int> pairs;
  std::optional<std::uint64_t> seed;
};

/// Range of --pairs, experiment.pairs and experiment.runs.
inline constexpr int kMaxPairs = 100000;
/// p2p: pairs x ceil(max_duration_s / control_period_s) control steps at most.
inline constexpr double kMaxExperimentSteps = 1e9;

/// Runs the experiment; writes trials.csv and summary.json to out_dir. Returns 0 when every pair
/// converged without a limit violation, 4 otherwise.
int experiment(const ExperimentArgs& args);

}  // namespace recede::cli
