#pragma once
// `recede bench`: runs one planner on every MotionBenchMaker problem file of a folder
// (recursively), R seeded runs each, and re-checks every returned path with an independent fcl
// checker on the reference robot's meshes. Writes runs.csv (one row per run), summary.csv and
// summary.json (one entry per family). Units: seconds, radians. Exit codes: 0 done (whatever the
// success rate), 2 bad input (empty folder, bad numbers, bad YAML), 3 unknown plugin.
#include <cstdint>
#include <string>
#include <vector>

namespace recede::cli {

struct BenchArgs {
  std::string problems_dir;
  std::string planner;
  std::string planner_params;     ///< YAML file or inline YAML map; "" = defaults
  std::string collision = "fcl";  ///< the planner's collision checker
  std::string collision_params;   ///< YAML file or inline YAML map; "" = defaults
  int runs = 1;
  double time_limit_s = 10.0;
  std::uint64_t seed = 1;
  std::string out_dir;
  /// Reference robot (default: a `panda_reference/panda.urdf` found next to the problem folder or
  /// one of its parents); meshes resolve against `package_paths` (default: the URDF's folder).
  std::string robot_urdf;
  std::string robot_srdf;    ///< default: panda.srdf beside the URDF, when present
  std::string robot_limits;  ///< default: configs/robots/panda/limits.yaml of the source tree
  std::vector<std::string> package_paths;
  double limit_tolerance_rad = 1e-4;       ///< start/goal may lie this far outside a position limit
  double validate_resolution_rad = 0.005;  ///< independent edge check (at most 0.005)
  std::vector<std::string> plugin_paths;
};

int bench(const BenchArgs& args);

}  // namespace recede::cli
