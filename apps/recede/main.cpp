// recede — the command-line front end. Exit codes: 0 success, 2 invalid usage or config,
// 3 plugin load error, 4 the task failed, 5 a plugin crashed or hung in `run`.
#include <iostream>

#include <CLI/CLI.hpp>

#include <recede/error.hpp>
#include <recede/registry.hpp>
#include <recede/version.hpp>

#include "bench.hpp"
#include "bench_sweep.hpp"
#include "commands.hpp"
#include "conformance.hpp"
#include "experiment.hpp"
#include "regions.hpp"
#include "report.hpp"
#include "spherize.hpp"
#include "validate_trajectory.hpp"

int main(int argc, char** argv) {
  CLI::App app{"recede: plugin-based MPC motion framework for robot arms"};
  app.set_version_flag("--version", std::string("recede ") + RECEDE_VERSION_STRING);
  app.require_subcommand(1);

  recede::cli::RunArgs run_args;
  auto* run = app.add_subcommand("run", "plan, control and simulate a pipeline config");
  run->add_option("config", run_args.config, "pipeline YAML")->required();
  run->add_option("--out", run_args.out_dir,
                  "output folder (metrics.json, trajectory.csv, config.resolved.yaml)");
  run->add_option("--set", run_args.overrides,
                  "override a config value: KEY.PATH=VALUE (repeatable)");
  run->add_option("--seed", run_args.seed, "random seed (overrides the config's seed)");
  run->add_flag("--quiet", run_args.quiet, "warnings and errors only");
  run->add_flag("--no-isolation", run_args.no_isolation,
                "run the pipeline in this process, not in a child (also RECEDE_NO_ISOLATION=1)");
  run->add_flag("--allow-absolute-output", run_args.allow_absolute_output,
                "plugins may write outputs outside --out (also RECEDE_ALLOW_ABSOLUTE_OUTPUT=1)");

  std::string validate_config;
  std::vector<std::string> validate_overrides;
  auto* validate =
      app.add_subcommand("validate", "check a config and every plugin parameter without running");
  validate->add_option("config", validate_config, "pipeline YAML")->required();
  validate->add_option("--set", validate_overrides, "override a config value: KEY.PATH=VALUE");

  recede::cli::PluginsArgs plugins_args;
  auto* plugins =
      app.add_subcommand("plugins", "list plugins, or show one plugin's parameter schema");
  plugins->add_option("name", plugins_args.name, "plugin name");
  plugins->add_option("--plugin-path", plugins_args.plugin_paths,
                      "extra plugin folder (searched first)");
  plugins->add_flag("--markdown", plugins_args.markdown,
                    "the parameter tables as Markdown (docs/config_reference.md's plugin part)");

  recede::cli::ConformanceArgs conf;
  auto* conformance =
      app.add_subcommand("conformance", "run the conformance suite against plugins");
  conformance->add_option("target", conf.target, "plugin library (.so) or plugin name");
  conformance->add_option("--kind", conf.kind, "only plugins of this kind");
  conformance->add_option("--junit", conf.junit, "write JUnit XML here");
  conformance->add_option(
      "--filter", conf.filter,
      "glob on case names, e.g. 'planner.*' (or on KIND.PLUGIN/CASE; '*' stops at '/')");
  conformance->add_option("--timeout-s", conf.timeout_s, "time limit per case [s] (default 30)");
  conformance->add_option("--robot", conf.robot_dir,
                          "reference robot folder (URDF, limits.yaml, SRDF)");
  conformance->add_option("--plugin-path", conf.plugin_paths,
                          "extra plugin folder (searched first)");
  conformance->add_option("--set", conf.set_params, "NAME=VALUE for a parameter without a default");
  conformance->add_option(
      "--scene-fixtures", conf.scene_fixtures,
      "folder of scene fixtures: DIR/<plugin>/fixtures.yaml lists files of a "
      "scene plugin's own format (default: data/conformance, installed or in the source tree)");
  conformance->add_flag("--all-builtin", conf.all_builtin,
                        "every plugin that `recede plugins` lists");
  conformance->add_flag("--list", conf.list, "list the applicable cases only");
  conformance->add_flag("--verbose", conf.verbose, "keep the plugins' output");

  recede::cli::ExperimentArgs exp;
  auto* experiment = app.add_subcommand(
      "experiment", "run a controller experiment (p2p: the paper's point-to-point test)");
  experiment->add_option("kind", exp.kind, "experiment: p2p | dynamic")->required();
  experiment
      ->add_option("config", exp.config, "experiment YAML, e.g. configs/experiments/p2p_200.yaml")
      ->required();
  experiment->add_option("--out", exp.out_dir, "output folder (trials.csv, summary.json)");
  experiment->add_option("--pairs", exp.pairs, "number of start/goal pairs (overrides the config)");
  experiment->add_option("--seed", exp.seed, "random seed (overrides the config)");

  recede::cli::BenchArgs bench_args;
  recede::cli::SweepArgs sweep_args;
  auto* bench = app.add_subcommand(
      "bench",
      "a planner on every MotionBenchMaker problem of a folder (validated), or a sweep: "
      "`bench EXPERIMENT.yaml --out DIR [--shard I/N]`; `bench merge OUT.db IN.db...`");
  bench->add_option("problems", bench_args.problems_dir,
                    "folder of MBM problem YAML files, or an experiment YAML (sweep)");
  bench->add_option("--planner", bench_args.planner, "planner plugin (folder mode)");
  bench->add_option("--planner-params", bench_args.planner_params, "YAML file or inline map");
  bench->add_option("--collision", bench_args.collision, "planner's collision plugin (fcl)");
  bench->add_option("--collision-params", bench_args.collision_params, "YAML file or inline map");
  bench->add_option("--runs", bench_args.runs, "runs per problem, seeds SEED..SEED+R-1");
  bench->add_option("--time-limit", bench_args.time_limit_s, "planning time limit per run [s]");
  bench->add_option("--seed", bench_args.seed, "first seed (default 1)");
  bench->add_option("--out", bench_args.out_dir,
                    "output folder (runs.csv, summary.csv/json; sweep: results.db, ompl_logs/)");
  bench->add_option("--robot-urdf", bench_args.robot_urdf, "reference robot URDF");
  bench->add_option("--robot-srdf", bench_args.robot_srdf, "reference robot SRDF");
  bench->add_option("--robot-limits", bench_args.robot_limits, "limits.yaml");
  bench->add_option("--package-path", bench_args.package_paths, "root for package:// meshes");
  bench->add_option("--limit-tolerance-rad", bench_args.limit_tolerance_rad,
                    "start/goal tolerance on position limits [rad] (1e-4)");
  bench->add_option("--validate-resolution-rad", bench_args.validate_resolution_rad,
                    "validator edge resolution [rad] (<= 0.005)");
  bench->add_option("--plugin-path", bench_args.plugin_paths, "extra plugin folder");
  bench->add_option("--shard", sweep_args.shard, "sweep: run shard I of N (1 <= I <= N)");
  bench->add_option("--max-runs", sweep_args.max_runs,
                    "sweep: stop after this many new runs (rerun to resume)");
  recede::cli::MergeArgs merge_args;
  auto* bench_merge = bench->add_subcommand("merge", "combine sweep shard databases");
  bench_merge->add_option("out", merge_args.out_db, "output database")->required();
  bench_merge->add_option("inputs", merge_args.inputs, "shard databases")->required();
  bench_merge->add_option("--ompl-logs", merge_args.ompl_logs_dir,
                          "also write OMPL benchmark logs here");

  recede::cli::ReportArgs report_args;
  auto* report = app.add_subcommand(
      "report", "plots (PNG + SVG) and index.html from a run, p2p, bench or sweep folder");
  report->add_option("input", report_args.inputs, "run / experiment / bench folders (repeatable)")
      ->required();
  report->add_option("--out", report_args.out_dir, "output folder")->required();

  recede::cli::SpherizeArgs sph;
  auto* spherize =
      app.add_subcommand("spherize", "covering sphere model of a URDF's collision geometry");
  spherize->add_option("urdf", sph.urdf, "robot URDF")->required();
  spherize->add_option("--spheres", sph.spheres,
                       "total sphere budget (default 64; an upper bound for --method cover)");
  spherize->add_option("--limits", sph.limits, "limits.yaml (optional)");
  spherize->add_option("--package-path", sph.package_paths, "root for package:// meshes");
  spherize->add_option("--element-size-m", sph.element_size_m, "surface element size [m]");
  spherize->add_flag("--by-area", sph.by_area, "split the budget by surface area (not greedy)");
  spherize->add_option(
      "--method", sph.method,
      "kcentre (default: k-centre fits, the budget used up) or cover "
      "(excess-bounded set cover: spheres stick out <= ~--max-excess-m; if the "
      "cover needs more than --spheres, E is raised x1.15 until it fits, then bisected; the "
      "E used is printed per link; use --element-size-m 0.004)");
  spherize->add_option("--max-excess-m", sph.max_excess_m,
                       "cover: target over-approximation bound E [m] (default 0.005)");
  spherize->add_option("--grid-m", sph.grid_m,
                       "cover: interior candidate grid spacing, min(this, smallest extent/6) [m] "
                       "(default 0.01)");
  spherize->add_option("--out", sph.out, "output YAML")->required();

  recede::cli::ValidateTrajectoryArgs vt;
  auto* validate_traj = app.add_subcommand(
      "validate-trajectory",
      "re-check a trajectory CSV with a fresh fcl checker: collisions, clearance, limits "
      "(exit 0 valid, 4 violation, 2 bad input)");
  validate_traj->add_option("config", vt.config, "pipeline YAML (robot, scene)")->required();
  validate_traj->add_option("trajectory", vt.trajectory, "trajectory CSV")->required();
  validate_traj->add_option("--set", vt.overrides, "override a config value: KEY.PATH=VALUE");
  validate_traj->add_option("--resolution-rad", vt.resolution_rad,
                            "max joint step between checks [rad]");
  validate_traj->add_option("--clearance-stride", vt.clearance_stride,
                            "distance every Nth sample (default 1)");

  recede::cli::SelfCollisionArgs selfc;
  auto* self_collision_cmd = app.add_subcommand(
      "self-collision",
      "how much of the joint box the config's robot forbids by self-collision alone: uniform "
      "samples within the position limits, a fresh fcl checker, the colliding fraction and its "
      "link pairs");
  self_collision_cmd->add_option("config", selfc.config, "pipeline YAML (its robot)")->required();
  self_collision_cmd->add_option("--set", selfc.overrides,
                                 "override a config value: KEY.PATH=VALUE");
  self_collision_cmd->add_option("--samples", selfc.samples,
                                 "uniform configurations to check (default 20000)");
  self_collision_cmd->add_option("--seed", selfc.seed, "sampling seed (default 1)");

  recede::cli::RegionsArgs reg;
  auto* regions_cmd =
      app.add_subcommand("regions",
                         "convex joint-space regions: `regions generate CONFIG --out FILE`, "
                         "`regions experiment EXPERIMENT.yaml --out DIR`");
  regions_cmd->add_option("action", reg.action, "generate | experiment")->required();
  regions_cmd->add_option("config", reg.config, "pipeline config (generate) or experiment YAML")
      ->required();
  regions_cmd->add_option("--out", reg.out, "region file (generate) or output folder (experiment)");
  regions_cmd->add_option("--options", reg.options, "generate: YAML map of region options");
  regions_cmd->add_option("--set", reg.overrides, "generate: override a config value KEY=VALUE");
  regions_cmd->add_option("--seed", reg.seed, "random seed (overrides the config)");
  regions_cmd->add_option("--max-problems", reg.max_problems, "experiment: first N problems");
  regions_cmd->add_flag("--no-baseline", reg.no_baseline, "experiment: skip RRT + MPC");

  // A config that names plugin folders is code: loading them needs the user's opt-in.
  bool allow_config_plugin_paths = false;
  for (auto* sub :
       {run, validate, experiment, bench, validate_traj, self_collision_cmd, regions_cmd})
    sub->add_flag("--allow-config-plugin-paths", allow_config_plugin_paths,
                  "load plugin libraries from the config's plugin_paths (also "
                  "RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(recede::ExitCode::kUsage);
  }
  std::vector<std::string> cli_plugin_paths = plugins_args.plugin_paths;
  for (const auto* v : {&conf.plugin_paths, &bench_args.plugin_paths})
    cli_plugin_paths.insert(cli_plugin_paths.end(), v->begin(), v->end());
  recede::cli::set_plugin_path_trust(allow_config_plugin_paths, cli_plugin_paths);
  // Commands without an output folder for plugins: only explicitly allowed absolute outputs.
  recede::Registry::instance().set_output_policy(
      {{}, false, recede::cli::absolute_output_allowed(false)});
  try {
    if (*run) return recede::cli::run(run_args);
    if (*validate) return recede::cli::validate(validate_config, validate_overrides);
    if (*plugins) return recede::cli::plugins(plugins_args);
    if (*conformance) return recede::cli::conformance(conf);
    if (*validate_traj) return recede::cli::validate_trajectory(vt);
    if (*self_collision_cmd) return recede::cli::self_collision(selfc);
    if (*spherize) return recede::cli::spherize(sph);
    if (*bench) {
      if (*bench_merge) return recede::cli::bench_merge(merge_args);
      if (bench_args.problems_dir.empty())
        throw recede::Error("bench: give a problem folder or an experiment YAML",
                            recede::ExitCode::kUsage);
      if (recede::cli::is_experiment_file(bench_args.problems_dir)) {
        for (const char* opt :
             {"--planner", "--planner-params", "--collision", "--collision-params", "--runs",
              "--time-limit", "--seed", "--robot-urdf", "--robot-srdf", "--robot-limits",
              "--package-path", "--limit-tolerance-rad", "--validate-resolution-rad"})
          if (bench->count(opt) > 0)
            throw recede::Error(std::string("bench: ") + opt +
                                    " applies to a problem folder; a sweep takes it from the "
                                    "experiment file",
                                recede::ExitCode::kUsage);
        sweep_args.experiment = bench_args.problems_dir;
        sweep_args.out_dir = bench_args.out_dir;
        sweep_args.plugin_paths = bench_args.plugin_paths;
        return recede::cli::bench_sweep(sweep_args);
      }
      if (bench_args.planner.empty())
        throw recede::Error("bench: --planner is required with a problem folder",
                            recede::ExitCode::kUsage);
      if (bench_args.out_dir.empty())
        throw recede::Error("bench: --out DIR is required", recede::ExitCode::kUsage);
      if (!sweep_args.shard.empty() || sweep_args.max_runs != 0)
        throw recede::Error("bench: --shard and --max-runs apply to a sweep (an experiment YAML)",
                            recede::ExitCode::kUsage);
      return recede::cli::bench(bench_args);
    }
    if (*report) return recede::cli::report(report_args);
    if (*experiment) return recede::cli::experiment(exp);
    if (*regions_cmd) return recede::cli::regions(reg);
  } catch (const recede::Error& e) {
    std::cerr << "recede: error: " << e.what() << "\n";
    return static_cast<int>(e.exit_code());
  } catch (const std::exception& e) {
    std::cerr << "recede: internal error: " << e.what() << "\n";
    return static_cast<int>(recede::ExitCode::kError);
  }
  return static_cast<int>(recede::ExitCode::kUsage);
}
