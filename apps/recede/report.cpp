// `recede report`: checks its inputs, then runs the matplotlib script (report.hpp). It loads no
// plugin: a results folder is data, even when its config names plugin folders or scene plugins.
#include "report.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <recede/config.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/trajectory.hpp>

#include "fcl_backend.hpp"

#ifndef RECEDE_REPORT_SCRIPT
#define RECEDE_REPORT_SCRIPT ""
#endif

namespace recede::cli {

namespace fs = std::filesystem;

namespace {

/// The script: $RECEDE_REPORT_SCRIPT, the installed copy (<prefix>/share/recede), the source tree.
fs::path find_script() {
  std::error_code ec;
  if (const char* env = std::getenv("RECEDE_REPORT_SCRIPT"); env != nullptr && *env != '\0') {
    if (!fs::is_regular_file(env, ec))
      throw Error(std::string("report: RECEDE_REPORT_SCRIPT='") + env + "' is not a file");
    return env;
  }
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share/recede/recede_report.py";
    if (fs::is_regular_file(installed, ec)) return installed;
  }
  if (fs::is_regular_file(RECEDE_REPORT_SCRIPT, ec)) return RECEDE_REPORT_SCRIPT;
  throw Error("report: scripts/report/recede_report.py not found (set RECEDE_REPORT_SCRIPT)");
}

/// The run's scene from its resolved config, read as data: inline obstacles or a `scene_file`
/// file. Other scene plugins would need their code: nullopt (no clearance plot).
std::optional<Scene> scene_of(const ConfigNode& config) {
  const ConfigNode* sc = config.find("scene");
  if (sc == nullptr || sc->is_null()) return Scene();
  if (sc->has("obstacles")) return Scene(parse_obstacles(sc->at("obstacles")));
  const std::string plugin = sc->has("plugin") ? sc->at("plugin").scalar() : "";
  if (plugin == "scene_file" && sc->has("params") && sc->at("params").has("file"))
    return load_scene_file(sc->at("params").at("file").as_path());
  std::cerr << "recede: note: report: no clearance plot for " << config.mark().file
            << ": its scene comes from plugin '" << plugin
            << "', and report loads no plugin code\n";
  return std::nullopt;
}

/// The validator's fcl settings from the resolved `validation.collision.params` (when it names
/// fcl; else fcl's defaults), with FCL's own narrow phase as the validator uses it.
collision::FclOptions fcl_options(const ConfigNode& config) {
  collision::FclOptions o;
  o.narrow_phase = collision::FclOptions::NarrowPhase::kFcl;
  const ConfigNode* v = config.find("validation");
  const ConfigNode* c = v != nullptr ? v->find("collision") : nullptr;
  if (c == nullptr || !c->has("params") || (c->has("plugin") && c->at("plugin").scalar() != "fcl"))
    return o;
  const ConfigNode& p = c->at("params");
  if (const ConfigNode* x = p.find("padding_m")) o.padding_m = x->as_double();
  if (const ConfigNode* x = p.find("self_collision")) o.self_collision = x->as_bool();
  if (const ConfigNode* x = p.find("self_padding")) o.self_padding = x->as_bool();
  if (const ConfigNode* x = p.find("use_meshes")) o.use_meshes = x->as_bool();
  if (const ConfigNode* x = p.find("occupancy_threshold")) o.occupancy_threshold = x->as_double();
  if (const ConfigNode* x = p.find("narrow_phase"); x != nullptr && x->scalar() == "gjk")
    o.narrow_phase = collision::FclOptions::NarrowPhase::kGjk;
  if (const ConfigNode* x = p.find("link_padding_m"); x != nullptr && x->is_map())
    for (const auto& [link, value] : x->items()) o.link_padding_m[link] = value.as_double();
  return o;
}

/// Clearance along a run's executed trajectory: recede's own fcl backend (linked in, not the
/// plugin: a results folder is data, and report runs no plugin code) on the run's robot and
/// scene (config.resolved.yaml; `plugin_paths` is ignored), distance every `stride_s`. Writes
/// t_s,clearance_m; returns false (and says why) when the run folder lacks what is needed.
bool write_clearance(const fs::path& run_dir, const fs::path& csv, double stride_s) {
  std::error_code ec;
  const fs::path cfg = run_dir / "config.resolved.yaml";
  if (!fs::is_regular_file(cfg, ec) || !fs::is_regular_file(run_dir / "trajectory.csv", ec))
    return false;
  const ConfigNode config = load_config(cfg);
  const RobotModel robot = RobotModel::load(read_robot_section(config.at("robot")));
  const std::optional<Scene> scene = scene_of(config);
  if (!scene) return false;
  collision::FclChecker checker(robot, *scene, fcl_options(config));
  const Trajectory traj = read_trajectory_csv(run_dir / "trajectory.csv", robot.dof());
  std::ofstream out(csv);
  if (!out) throw Error("report: cannot write " + csv.string(), ExitCode::kError);
  out << "t_s,clearance_m,in_collision\n";
  double next_t = -1e300;
  for (std::size_t i = 0; i < traj.size(); ++i) {
    if (traj[i].t_s < next_t && i + 1 != traj.size()) continue;
    next_t = traj[i].t_s + stride_s;
    const double d = checker.distance(traj[i].q).distance_m;
    out << traj[i].t_s << ",";
    if (std::isfinite(d)) out << d;
    // A distance <= 0 is cross-checked: FCL 0.7's libccd distance occasionally returns 0 for a
    // configuration its collision query finds free; the plot marks those samples.
    out << "," << (d <= 0.0 ? (checker.in_collision(traj[i].q) ? 1 : 0) : 0) << "\n";
  }
  return true;
}

}  // namespace

int report(const ReportArgs& args) {
  std::error_code ec;
  for (const std::string& in : args.inputs)
    if (!fs::exists(in, ec)) throw Error("report: input '" + in + "' does not exist");
  if (args.out_dir.empty()) throw Error("report: --out DIR is required");
  const fs::path script = find_script();
  // Debian's interpreter (python3-matplotlib) first: a python3 earlier on PATH (pyenv, venv)
  // usually lacks matplotlib.
  const std::string python = fs::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "python3";
  std::vector<std::string> argv_s{python, script.string(), "--out", args.out_dir};
  fs::create_directories(fs::path(args.out_dir) / "data");
  for (std::size_t i = 0; i < args.inputs.size(); ++i) {
    const fs::path csv = fs::path(args.out_dir) / "data" / (std::to_string(i) + "_clearance.csv");
    if (fs::is_directory(args.inputs[i], ec) && write_clearance(args.inputs[i], csv, 0.01)) {
      argv_s.push_back("--clearance");
      argv_s.push_back(std::to_string(i) + "=" + csv.string());
    }
  }
  for (const std::string& in : args.inputs) argv_s.push_back(in);
  std::vector<char*> argv;
  for (std::string& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) throw Error("report: fork failed", ExitCode::kError);
  if (pid == 0) {
    execvp(python.c_str(), argv.data());
    std::cerr << "recede: error: report: cannot run python3 (install python3-matplotlib)\n";
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) throw Error("report: waitpid failed", ExitCode::kError);
  if (!WIFEXITED(status)) throw Error("report: the plotting script was killed", ExitCode::kError);
  const int rc = WEXITSTATUS(status);
  if (rc == 127)
    throw Error("report: python3 not found (install python3-matplotlib)", ExitCode::kError);
  return rc;  // the script uses 0 / 2 (bad input) / 1
}

}  // namespace recede::cli
