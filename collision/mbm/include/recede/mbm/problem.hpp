#pragma once
// MotionBenchMaker (MBM) Panda problems in their YAML format (data/mbm/README.md): one
// file per problem with the joint names, a start and a joint-space goal, and the obstacles in
// the world frame (= robot base panda_link0). Boxes carry FULL side lengths, cylinders lie along
// their local z, meshes are STL files relative to the mbm folder (the family folder's parent).
#include <filesystem>
#include <string>
#include <vector>

#include <recede/scene.hpp>
#include <recede/types.hpp>

namespace recede {
class RobotModel;
}

namespace recede::mbm {

struct Problem {
  std::filesystem::path file;
  std::string family;  ///< e.g. "bookshelf_small"
  int index = 0;       ///< MBM problem index (1-based)
  std::vector<std::string> joint_names;
  JointVector start;                ///< rad, in joint_names order
  JointVector goal;                 ///< rad, in joint_names order
  std::vector<std::string> notes;   ///< caveats the file lists (limits, sphere-model touches)
  std::vector<Obstacle> obstacles;  ///< base frame; mesh files absolute
};

/// Reads one problem file. Every error is a ConfigError at file:line naming the key and what is
/// wrong (missing keys, wrong lengths, non-finite numbers, bad shapes, missing mesh files with
/// the paths tried). Does not load mesh contents (backends do).
Problem load_problem(const std::filesystem::path& file);

/// Every problem file under `dir` (recursive, sorted by path): the *.yaml and *.yml files that are
/// maps with `family`, `start` and `goal`; other YAML files are skipped, a malformed one is a
/// ConfigError. Each is read as load_problem reads it. Empty when there is none.
std::vector<Problem> load_problems(const std::filesystem::path& dir);

/// The obstacles as a Scene.
Scene problem_scene(const Problem& problem);

/// `q` (in the problem's joint order) reordered into `robot`'s joint order. Throws ConfigError
/// when a robot joint is missing from the problem.
JointVector to_robot_order(const Problem& problem, const JointVector& q, const RobotModel& robot);

}  // namespace recede::mbm
