// recede — the command-line front end. Exit codes: 0 success, 2 invalid usage or config,
// 3 plugin load error, 4 the task failed, 5 a plugin crashed or hung in `run`.
#include <functional>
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

namespace {

namespace cli = recede::cli;

/// Every subcommand's arguments; CLI11 fills them, the handlers read them after parsing.
struct CliArgs {
  cli::RunArgs run;
  std::string validate_config;
  std::vector<std::string> validate_overrides;
  cli::PluginsArgs plugins;
  cli::SchemaArgs schema;
  cli::ConformanceArgs conformance;
  cli::ExperimentArgs experiment;
  cli::BenchArgs bench;
  cli::SweepArgs sweep;
  cli::MergeArgs merge;
  cli::ReportArgs report;
  cli::SpherizeArgs spherize;
  cli::ValidateTrajectoryArgs validate_trajectory;
  cli::SelfCollisionArgs self_collision;
  cli::RegionsArgs regions;
  bool allow_config_plugin_paths = false;
};

/// A declared subcommand and what runs when the command line chose it.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> handler;
};

Subcommand add_run(CLI::App& app, cli::RunArgs& a) {
  auto* run = app.add_subcommand("run", "plan, control and simulate a pipeline config");
  run->add_option("config", a.config, "pipeline YAML")->required();
  run->add_option("--out", a.out_dir,
                  "output folder (metrics.json, trajectory.csv, config.resolved.yaml)");
  run->add_option("--set", a.overrides, "override a config value: KEY.PATH=VALUE (repeatable)");
  run->add_option("--seed", a.seed, "random seed (overrides the config's seed)");
  run->add_flag("--quiet", a.quiet, "warnings and errors only");
  run->add_flag("--no-isolation", a.no_isolation,
                "run the pipeline in this process, not in a child (also RECEDE_NO_ISOLATION=1)");
  run->add_flag("--allow-absolute-output", a.allow_absolute_output,
                "plugins may write outputs outside --out (also RECEDE_ALLOW_ABSOLUTE_OUTPUT=1)");
  return {run, [&a] { return cli::run(a); }};
}

Subcommand add_validate(CLI::App& app, CliArgs& a) {
  auto* validate =
      app.add_subcommand("validate", "check a config and every plugin parameter without running");
  validate->add_option("config", a.validate_config, "pipeline YAML")->required();
  validate->add_option("--set", a.validate_overrides, "override a config value: KEY.PATH=VALUE");
  return {validate, [&a] { return cli::validate(a.validate_config, a.validate_overrides); }};
}

Subcommand add_plugins(CLI::App& app, cli::PluginsArgs& a) {
  auto* plugins =
      app.add_subcommand("plugins", "list plugins, or show one plugin's parameter schema");
  plugins->add_option("name", a.name, "plugin name");
  plugins->add_option("--plugin-path", a.plugin_paths, "extra plugin folder (searched first)");
  plugins->add_flag("--markdown", a.markdown,
                    "the parameter tables as Markdown (docs/config_reference.md's plugin part)");
  return {plugins, [&a] { return cli::plugins(a); }};
}

Subcommand add_schema(CLI::App& app, cli::SchemaArgs& a) {
  auto* schema = app.add_subcommand(
      "schema", "list the core's config sections, or show one section's keys (like plugins NAME)");
  schema->add_option("section", a.section, "core section, e.g. execution");
  schema->add_flag("--markdown", a.markdown,
                   "as Markdown (docs/config_reference.md's tables of the core sections)");
  return {schema, [&a] { return cli::schema(a); }};
}

Subcommand add_conformance(CLI::App& app, cli::ConformanceArgs& a) {
  auto* conformance =
      app.add_subcommand("conformance", "run the conformance suite against plugins");
  conformance->add_option("target", a.target, "plugin library (.so) or plugin name");
  conformance->add_option("--kind", a.kind, "only plugins of this kind");
  conformance->add_option("--junit", a.junit, "write JUnit XML here");
  conformance->add_option(
      "--filter", a.filter,
      "glob on case names, e.g. 'planner.*' (or on KIND.PLUGIN/CASE; '*' stops at '/')");
  conformance->add_option("--timeout-s", a.timeout_s, "time limit per case [s] (default 30)");
  conformance->add_option("--robot", a.robot_dir,
                          "reference robot folder (URDF, limits.yaml, SRDF)");
  conformance->add_option("--plugin-path", a.plugin_paths, "extra plugin folder (searched first)");
  conformance->add_option("--set", a.set_params, "NAME=VALUE for a parameter without a default");
  conformance->add_option(
      "--scene-fixtures", a.scene_fixtures,
      "folder of scene fixtures: DIR/<plugin>/fixtures.yaml lists files of a "
      "scene plugin's own format (default: data/conformance, installed or in the source tree)");
  conformance->add_flag("--all-builtin", a.all_builtin, "every plugin that `recede plugins` lists");
  conformance->add_flag("--list", a.list, "list the applicable cases only");
  conformance->add_flag("--verbose", a.verbose, "keep the plugins' output");
  return {conformance, [&a] { return cli::conformance(a); }};
}

Subcommand add_experiment(CLI::App& app, cli::ExperimentArgs& a) {
  auto* experiment = app.add_subcommand(
      "experiment", "run a controller experiment (p2p: the paper's point-to-point test)");
  experiment->add_option("kind", a.kind, "experiment: p2p | dynamic")->required();
  experiment
      ->add_option("config", a.config, "experiment YAML, e.g. configs/experiments/p2p_200.yaml")
      ->required();
  experiment->add_option("--out", a.out_dir, "output folder (trials.csv, summary.json)");
  experiment->add_option("--pairs", a.pairs, "number of start/goal pairs (overrides the config)");
  experiment->add_option("--seed", a.seed, "random seed (overrides the config)");
  return {experiment, [&a] { return cli::experiment(a); }};
}

/// `bench`: a merge, a sweep (an experiment YAML) or a problem folder; options checked per mode.
int run_bench(const CLI::App& bench, const CLI::App& merge, CliArgs& a) {
  if (merge) return cli::bench_merge(a.merge);
  if (a.bench.problems_dir.empty())
    throw recede::Error("bench: give a problem folder or an experiment YAML",
                        recede::ExitCode::kUsage);
  if (cli::is_experiment_file(a.bench.problems_dir)) {
    for (const char* opt :
         {"--planner", "--planner-params", "--collision", "--collision-params", "--runs",
          "--time-limit", "--seed", "--robot-urdf", "--robot-srdf", "--robot-limits",
          "--package-path", "--limit-tolerance-rad", "--validate-resolution-rad"})
      if (bench.count(opt) > 0)
        throw recede::Error(std::string("bench: ") + opt +
                                " applies to a problem folder; a sweep takes it from the "
                                "experiment file",
                            recede::ExitCode::kUsage);
    a.sweep.experiment = a.bench.problems_dir;
    a.sweep.out_dir = a.bench.out_dir;
    a.sweep.plugin_paths = a.bench.plugin_paths;
    return cli::bench_sweep(a.sweep);
  }
  if (a.bench.planner.empty())
    throw recede::Error("bench: --planner is required with a problem folder",
                        recede::ExitCode::kUsage);
  if (a.bench.out_dir.empty())
    throw recede::Error("bench: --out DIR is required", recede::ExitCode::kUsage);
  if (!a.sweep.shard.empty() || a.sweep.max_runs != 0)
    throw recede::Error("bench: --shard and --max-runs apply to a sweep (an experiment YAML)",
                        recede::ExitCode::kUsage);
  return cli::bench(a.bench);
}

Subcommand add_bench(CLI::App& app, CliArgs& a) {
  cli::BenchArgs& b = a.bench;
  auto* bench = app.add_subcommand(
      "bench",
      "a planner on every MotionBenchMaker problem of a folder (validated), or a sweep: "
      "`bench EXPERIMENT.yaml --out DIR [--shard I/N]`; `bench merge OUT.db IN.db...`");
  bench->add_option("problems", b.problems_dir,
                    "folder of MBM problem YAML files, or an experiment YAML (sweep)");
  bench->add_option("--planner", b.planner, "planner plugin (folder mode)");
  bench->add_option("--planner-params", b.planner_params, "YAML file or inline map");
  bench->add_option("--collision", b.collision, "planner's collision plugin (fcl)");
  bench->add_option("--collision-params", b.collision_params, "YAML file or inline map");
  bench->add_option("--runs", b.runs, "runs per problem, seeds SEED..SEED+R-1");
  bench->add_option("--time-limit", b.time_limit_s, "planning time limit per run [s]");
  bench->add_option("--seed", b.seed, "first seed (default 1)");
  bench->add_option("--out", b.out_dir,
                    "output folder (runs.csv, summary.csv/json; sweep: results.db, ompl_logs/)");
  bench->add_option("--robot-urdf", b.robot_urdf, "reference robot URDF");
  bench->add_option("--robot-srdf", b.robot_srdf, "reference robot SRDF");
  bench->add_option("--robot-limits", b.robot_limits, "limits.yaml");
  bench->add_option("--package-path", b.package_paths, "root for package:// meshes");
  bench->add_option("--limit-tolerance-rad", b.limit_tolerance_rad,
                    "start/goal tolerance on position limits [rad] (1e-4)");
  bench->add_option("--validate-resolution-rad", b.validate_resolution_rad,
                    "validator edge resolution [rad] (<= 0.005)");
  bench->add_option("--plugin-path", b.plugin_paths, "extra plugin folder");
  bench->add_option("--shard", a.sweep.shard, "sweep: run shard I of N (1 <= I <= N)");
  bench->add_option("--max-runs", a.sweep.max_runs,
                    "sweep: stop after this many new runs (rerun to resume)");
  auto* merge = bench->add_subcommand("merge", "combine sweep shard databases");
  merge->add_option("out", a.merge.out_db, "output database")->required();
  merge->add_option("inputs", a.merge.inputs, "shard databases")->required();
  merge->add_option("--ompl-logs", a.merge.ompl_logs_dir, "also write OMPL benchmark logs here");
  return {bench, [bench, merge, &a] { return run_bench(*bench, *merge, a); }};
}

Subcommand add_report(CLI::App& app, cli::ReportArgs& a) {
  auto* report = app.add_subcommand(
      "report", "plots (PNG + SVG) and index.html from a run, p2p, bench or sweep folder");
  report->add_option("input", a.inputs, "run / experiment / bench folders (repeatable)")
      ->required();
  report->add_option("--out", a.out_dir, "output folder")->required();
  return {report, [&a] { return cli::report(a); }};
}

Subcommand add_spherize(CLI::App& app, cli::SpherizeArgs& a) {
  auto* spherize =
      app.add_subcommand("spherize", "covering sphere model of a URDF's collision geometry");
  spherize->add_option("urdf", a.urdf, "robot URDF")->required();
  spherize->add_option("--spheres", a.spheres,
                       "total sphere budget (default 64; an upper bound for --method cover)");
  spherize->add_option("--limits", a.limits, "limits.yaml (optional)");
  spherize->add_option("--package-path", a.package_paths, "root for package:// meshes");
  spherize->add_option("--element-size-m", a.element_size_m, "surface element size [m]");
  spherize->add_flag("--by-area", a.by_area, "split the budget by surface area (not greedy)");
  spherize->add_option(
      "--method", a.method,
      "kcentre (default: k-centre fits, the budget used up) or cover "
      "(excess-bounded set cover: spheres stick out <= ~--max-excess-m; if the "
      "cover needs more than --spheres, E is raised x1.15 until it fits, then bisected; the "
      "E used is printed per link; use --element-size-m 0.004)");
  spherize->add_option("--max-excess-m", a.max_excess_m,
                       "cover: target over-approximation bound E [m] (default 0.005)");
  spherize->add_option("--grid-m", a.grid_m,
                       "cover: interior candidate grid spacing, min(this, smallest extent/6) [m] "
                       "(default 0.01)");
  spherize->add_option("--out", a.out, "output YAML")->required();
  return {spherize, [&a] { return cli::spherize(a); }};
}

Subcommand add_validate_trajectory(CLI::App& app, cli::ValidateTrajectoryArgs& a) {
  auto* validate_traj = app.add_subcommand(
      "validate-trajectory",
      "re-check a trajectory CSV with a fresh fcl checker: collisions, clearance, limits "
      "(exit 0 valid, 4 violation, 2 bad input)");
  validate_traj->add_option("config", a.config, "pipeline YAML (robot, scene)")->required();
  validate_traj->add_option("trajectory", a.trajectory, "trajectory CSV")->required();
  validate_traj->add_option("--set", a.overrides, "override a config value: KEY.PATH=VALUE");
  validate_traj->add_option("--resolution-rad", a.resolution_rad,
                            "max joint step between checks [rad]");
  validate_traj->add_option("--clearance-stride", a.clearance_stride,
                            "distance every Nth sample (default 1)");
  return {validate_traj, [&a] { return cli::validate_trajectory(a); }};
}

Subcommand add_self_collision(CLI::App& app, cli::SelfCollisionArgs& a) {
  auto* self_collision = app.add_subcommand(
      "self-collision",
      "how much of the joint box the config's robot forbids by self-collision alone: uniform "
      "samples within the position limits, a fresh fcl checker, the colliding fraction and its "
      "link pairs");
  self_collision->add_option("config", a.config, "pipeline YAML (its robot)")->required();
  self_collision->add_option("--set", a.overrides, "override a config value: KEY.PATH=VALUE");
  self_collision->add_option("--samples", a.samples,
                             "uniform configurations to check (default 20000)");
  self_collision->add_option("--seed", a.seed, "sampling seed (default 1)");
  return {self_collision, [&a] { return cli::self_collision(a); }};
}

Subcommand add_regions(CLI::App& app, cli::RegionsArgs& a) {
  auto* regions = app.add_subcommand("regions",
                                     "convex joint-space regions: `regions generate CONFIG --out "
                                     "FILE`, `regions experiment EXPERIMENT.yaml --out DIR`");
  regions->add_option("action", a.action, "generate | experiment")->required();
  regions->add_option("config", a.config, "pipeline config (generate) or experiment YAML")
      ->required();
  regions->add_option("--out", a.out, "region file (generate) or output folder (experiment)");
  regions->add_option("--options", a.options, "generate: YAML map of region options");
  regions->add_option("--set", a.overrides, "generate: override a config value KEY=VALUE");
  regions->add_option("--seed", a.seed, "random seed (overrides the config)");
  regions->add_option("--max-problems", a.max_problems, "experiment: first N problems");
  regions->add_flag("--no-baseline", a.no_baseline, "experiment: skip RRT + MPC");
  return {regions, [&a] { return cli::regions(a); }};
}

/// Every subcommand in `recede --help` order; the config-plugin-path opt-in on those that load
/// a config.
std::vector<Subcommand> add_subcommands(CLI::App& app, CliArgs& a) {
  const Subcommand run = add_run(app, a.run);
  const Subcommand validate = add_validate(app, a);
  const Subcommand plugins = add_plugins(app, a.plugins);
  const Subcommand schema = add_schema(app, a.schema);
  const Subcommand conformance = add_conformance(app, a.conformance);
  const Subcommand experiment = add_experiment(app, a.experiment);
  const Subcommand bench = add_bench(app, a);
  const Subcommand report = add_report(app, a.report);
  const Subcommand spherize = add_spherize(app, a.spherize);
  const Subcommand validate_traj = add_validate_trajectory(app, a.validate_trajectory);
  const Subcommand self_collision = add_self_collision(app, a.self_collision);
  const Subcommand regions = add_regions(app, a.regions);
  // A config that names plugin folders is code: loading them needs the user's opt-in.
  for (auto* sub : {run.app, validate.app, experiment.app, bench.app, validate_traj.app,
                    self_collision.app, regions.app})
    sub->add_flag("--allow-config-plugin-paths", a.allow_config_plugin_paths,
                  "load plugin libraries from the config's plugin_paths (also "
                  "RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1)");
  return {run,   validate, plugins,  schema,        conformance,    experiment,
          bench, report,   spherize, validate_traj, self_collision, regions};
}

/// The plugin trust and output policy every command starts from.
void set_plugin_policies(const CliArgs& a) {
  std::vector<std::string> cli_plugin_paths = a.plugins.plugin_paths;
  for (const auto* v : {&a.conformance.plugin_paths, &a.bench.plugin_paths})
    cli_plugin_paths.insert(cli_plugin_paths.end(), v->begin(), v->end());
  cli::set_plugin_path_trust(a.allow_config_plugin_paths, cli_plugin_paths);
  // Commands without an output folder for plugins: only explicitly allowed absolute outputs.
  recede::Registry::instance().set_output_policy({{}, false, cli::absolute_output_allowed(false)});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"recede: plugin-based MPC motion framework for robot arms"};
  app.set_version_flag("--version", std::string("recede ") + RECEDE_VERSION_STRING);
  app.require_subcommand(1);
  CliArgs args;
  const std::vector<Subcommand> subcommands = add_subcommands(app, args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(recede::ExitCode::kUsage);
  }
  set_plugin_policies(args);
  try {
    for (const Subcommand& sub : subcommands)
      if (*sub.app) return sub.handler();
  } catch (const recede::Error& e) {
    std::cerr << "recede: error: " << e.what() << "\n";
    return static_cast<int>(e.exit_code());
  } catch (const std::exception& e) {
    std::cerr << "recede: internal error: " << e.what() << "\n";
    return static_cast<int>(recede::ExitCode::kError);
  }
  return static_cast<int>(recede::ExitCode::kUsage);
}
