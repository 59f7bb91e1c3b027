#pragma once
// `recede bench EXPERIMENT.yaml --out DIR [--shard I/N]`: the sweep runner. The experiment file
// (configs/experiments/bench_*.yaml, documented in docs/benchmarks.md) lists problem sets,
// pipelines (planner x collision x optional controller, with parameters), runs per problem, a
// seed and a planning time limit. Every error in the file or its plugins is reported (file:line,
// key) before the first run. Results: DIR/results.db (SQLite, one committed row per run; a rerun
// resumes, skipping finished run keys), DIR/ompl_logs/*.log (OMPL benchmark log format),
// DIR/summary.csv. `recede bench merge OUT.db IN.db...` combines shard databases.
#include <string>
#include <vector>

namespace recede::cli {

struct SweepArgs {
  std::string experiment;  ///< YAML file
  std::string out_dir;
  std::string shard;  ///< "I/N" with 1 <= I <= N; "" = everything
  int max_runs = 0;   ///< > 0: stop after this many new runs (a planned interruption)
  std::vector<std::string> plugin_paths;
};

int bench_sweep(const SweepArgs& args);

struct MergeArgs {
  std::string out_db;
  std::vector<std::string> inputs;
  std::string ompl_logs_dir;  ///< "" = none
};

int bench_merge(const MergeArgs& args);

/// True when `path` is a regular file (an experiment YAML), false for a folder.
bool is_experiment_file(const std::string& path);

/// Parses "I/N" (1 <= I <= N); throws Error(kUsage) otherwise.
std::pair<int, int> parse_shard(const std::string& spec);

}  // namespace recede::cli
