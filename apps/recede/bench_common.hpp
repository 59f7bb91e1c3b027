#pragma once
// Pieces shared by `recede bench` (one planner over a folder) and the sweep runner
// (bench_sweep.cpp): the MotionBenchMaker problems (read by collision/mbm), the reference robot,
// the independent path validator. Units: radians, seconds.
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/joint_limits.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/types.hpp>

#include "quiet_logger.hpp"

namespace recede {
class CollisionChecker;
}

namespace recede::cli::bench_detail {

struct BenchProblem {
  std::filesystem::path file;
  std::string family;
  std::string name;  ///< file stem, e.g. box_0001
  JointVector start, goal;
  Scene scene;
};

struct Verdict {
  bool ok = false;
  std::string note;
};

/// Throws Error("bench: ...", kUsage).
[[noreturn]] void usage_error(const std::string& message);
/// "" -> empty map; an existing file -> its YAML; else the text as inline YAML. Must be a map.
ConfigNode params_arg(const std::string& text, const std::string& option);
/// Every MBM problem under `dir` (mbm::load_problems: recursive, sorted by path, YAML files
/// without family/start/goal skipped), start and goal in `robot`'s joint order, obstacles within
/// the scene-file bounds (ConfigError otherwise); empty when there is none.
std::vector<BenchProblem> find_problems(const std::filesystem::path& dir, const RobotModel& robot);
/// A `panda_reference/panda.urdf` next to the folder or one of its parents; "" when none.
std::filesystem::path default_reference_urdf(const std::filesystem::path& problems_dir);
/// The reference robot: urdf ("" = default_reference_urdf(problems_dir)), srdf ("" = panda.srdf
/// beside the URDF when present), limits ("" = the source tree's Panda limits.yaml).
RobotModel load_reference_robot(const std::string& urdf, const std::string& srdf,
                                const std::string& limits,
                                const std::vector<std::string>& package_paths,
                                const std::filesystem::path& problems_dir);
/// "inside", "on_limit" or "outside" (beyond tol), detail appended to `detail`.
std::string limit_class(const JointVector& q, const JointLimits& lim, double tol,
                        std::string& detail);
/// Endpoints, limits, and every edge sampled so that no joint moves more than resolution_rad.
Verdict validate_path(const Path& path, const JointVector& start, const JointVector& goal,
                      const JointLimits& limits, double tol_rad, CollisionChecker& checker,
                      double resolution_rad);

}  // namespace recede::cli::bench_detail
