#pragma once
// `recede conformance`: runs the conformance suite (tests/conformance/include/recede/conformance)
// against plugins, each case in its own child process with a time limit, and reports a table and
// JUnit XML. Exit codes: 0 every applicable case passed, 1 some case failed, 2 bad usage,
// 3 the plugin(s) could not be found or loaded.
#include <string>
#include <vector>

namespace recede::cli {

struct ConformanceArgs {
  std::string target;          ///< a library path, or a plugin name
  std::string kind;            ///< optional kind filter
  std::string junit;           ///< JUnit XML output file
  std::string filter;          ///< glob on case names (e.g. "planner.*")
  double timeout_s = 30.0;     ///< per case
  std::string robot_dir;       ///< reference robot folder (default: the installed/source Panda)
  std::string scene_fixtures;  ///< folder of scene fixtures manifests (DIR/<plugin>/fixtures.yaml)
  std::vector<std::string> plugin_paths;
  std::vector<std::string> set_params;  ///< NAME=YAML for parameters without a default
  bool all_builtin = false;             ///< every plugin `recede plugins` lists
  bool list = false;                    ///< list the applicable cases, run nothing
  bool verbose = false;                 ///< keep the children's stdout/stderr
};

int conformance(const ConformanceArgs& args);

}  // namespace recede::cli
