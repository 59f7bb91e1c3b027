#pragma once
// `recede regions generate CONFIG --out FILE`: convex regions (IRIS-ZO-style growth + coverage)
// for a pipeline config's robot and scene, seeded at its start and goal, saved as YAML.
// `recede regions experiment EXPERIMENT --out DIR`: per problem, regions + mpc.convex_regions
// (planner none) and the RRT + MPC baseline; writes results.csv and results.md (tables).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace recede::cli {

struct RegionsArgs {
  std::string action;  ///< generate | experiment
  std::string config;
  std::string out;
  std::string options;                 ///< generate: YAML file with region options (optional)
  std::vector<std::string> overrides;  ///< generate: --set on the pipeline config
  std::optional<std::uint64_t> seed;
  int max_problems = -1;  ///< experiment: first N problems only
  bool no_baseline = false;
};

int regions(const RegionsArgs& args);

}  // namespace recede::cli
