#pragma once
// `recede experiment p2p CONFIG --out DIR`: the paper's point-to-point experiment (issue 4).
#include <cstdint>
#include <optional>
#include <string>

namespace recede::cli {

struct ExperimentArgs {
  std::string kind;    ///< "p2p"
  std::string config;  ///< experiment YAML (configs/experiments/p2p_200.yaml)
  std::string out_dir = "out/p2p";
  int pairs = -1;  ///< overrides experiment.pairs when > 0
  std::optional<std::uint64_t> seed;
};

/// Runs the experiment; writes trials.csv and summary.json to out_dir. Returns 0 when every pair
/// converged without a limit violation, 4 otherwise.
int experiment(const ExperimentArgs& args);

}  // namespace recede::cli
