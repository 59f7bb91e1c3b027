// `recede bench`: a planner over a folder of MotionBenchMaker problems, with an independent
// validator. The problems are read by collision/mbm (recede_mbm).
#include "bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <unistd.h>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/controller.hpp>
#include <recede/mbm/problem.hpp>
#include <recede/pipeline.hpp>
#include <recede/planner.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "bench_common.hpp"
#include "stats.hpp"

#ifndef RECEDE_SOURCE_ROBOT_DIR
#define RECEDE_SOURCE_ROBOT_DIR ""
#endif

namespace recede::cli {

namespace fs = std::filesystem;

namespace bench_detail {

void usage_error(const std::string& message) { throw Error("bench: " + message, ExitCode::kUsage); }

/// "" -> empty map; an existing file -> its YAML; else the text as inline YAML. Must be a map.
ConfigNode params_arg(const std::string& text, const std::string& option) {
  if (text.empty()) return ConfigNode::make_map({option, 0, 0}, "params");
  ConfigNode node;
  std::error_code ec;
  if (fs::is_regular_file(text, ec)) {
    node = load_yaml_file(text);
  } else {
    node = parse_yaml(text, option);
  }
  if (node.is_null()) return ConfigNode::make_map({option, 0, 0}, "params");
  if (!node.is_map()) node.fail(option + " must be a YAML map (a file or inline {key: value})");
  return node;
}

fs::path default_reference_urdf(const fs::path& problems_dir) {
  for (fs::path dir = fs::absolute(problems_dir).lexically_normal(); !dir.empty();
       dir = dir.parent_path()) {
    const fs::path candidate = dir / "panda_reference" / "panda.urdf";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate;
    if (dir == dir.parent_path()) break;
  }
  return {};
}

/// "inside", "on_limit" (within tol of a bound or on it), or "outside" (beyond tol), plus detail.
std::string limit_class(const JointVector& q, const JointLimits& lim, double tol,
                        std::string& detail) {
  std::string cls = "inside";
  for (int i = 0; i < q.size(); ++i) {
    const double below = lim.lower()[i] - q[i];
    const double above = q[i] - lim.upper()[i];
    const double beyond = std::max(below, above);
    if (beyond > tol) {
      cls = "outside";
      detail += "joint " + std::to_string(i + 1) + "=" + std::to_string(q[i]) + " outside;";
    } else if (beyond > -1e-9) {
      if (cls == "inside") cls = "on_limit";
      detail += "joint " + std::to_string(i + 1) + "=" + std::to_string(q[i]) + " on limit;";
    }
  }
  return cls;
}

/// The independent check of a returned path: endpoints, limits, and every edge sampled so that no
/// joint moves more than resolution_rad between in_collision calls (endpoints included).
Verdict validate_path(const Path& path, const JointVector& start, const JointVector& goal,
                      const JointLimits& limits, double tol_rad, CollisionChecker& checker,
                      double resolution_rad) {
  if (path.empty()) return {false, "empty path"};
  if (path.size() == 1 && (start - goal).cwiseAbs().maxCoeff() > 1e-9)
    return {false, "one waypoint but start != goal"};
  if ((path.front() - start).cwiseAbs().maxCoeff() > 1e-9)
    return {false, "path does not begin at start"};
  if ((path.back() - goal).cwiseAbs().maxCoeff() > 1e-9)
    return {false, "path does not end at goal"};
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i].size() != start.size() || !path[i].allFinite())
      return {false, "waypoint " + std::to_string(i) + " malformed"};
    if (!limits.contains(path[i], tol_rad))
      return {false, "waypoint " + std::to_string(i) + " outside joint limits"};
  }
  if (path.size() == 1 && checker.in_collision(path.front()))
    return {false, "start == goal in collision"};
  for (std::size_t e = 0; e + 1 < path.size(); ++e) {
    const JointVector& a = path[e];
    const JointVector& b = path[e + 1];
    const double span = (b - a).cwiseAbs().maxCoeff();
    const int n = std::max(1, static_cast<int>(std::ceil(span / resolution_rad)));
    for (int k = 0; k <= n; ++k) {
      if (e > 0 && k == 0) continue;  // checked as the previous edge's end
      const JointVector q = a + (b - a) * (static_cast<double>(k) / n);
      if (checker.in_collision(q)) {
        std::ostringstream os;
        os << "collision on edge " << e << " at fraction " << std::setprecision(4)
           << static_cast<double>(k) / n;
        return {false, os.str()};
      }
    }
  }
  return {true, ""};
}

std::vector<BenchProblem> find_problems(const fs::path& dir, const RobotModel& robot) {
  std::vector<BenchProblem> problems;
  for (const mbm::Problem& m : mbm::load_problems(dir)) {
    // The scene-file bounds on sizes and positions (the MBM reader checks the shapes only).
    for (const Obstacle& o : m.obstacles)
      if (const std::string e = obstacle_bounds_error(o); !e.empty())
        throw ConfigError(e, {m.file.string(), 0, 0});
    BenchProblem p;
    p.file = m.file;
    p.family = m.family;
    p.name = m.file.stem().string();
    p.start = mbm::to_robot_order(m, m.start, robot);
    p.goal = mbm::to_robot_order(m, m.goal, robot);
    p.scene = mbm::problem_scene(m);
    problems.push_back(std::move(p));
  }
  return problems;
}

RobotModel load_reference_robot(const std::string& urdf, const std::string& srdf,
                                const std::string& limits,
                                const std::vector<std::string>& package_paths,
                                const fs::path& problems_dir) {
  std::error_code ec;
  RobotLoadOptions ro;
  ro.urdf = urdf.empty() ? default_reference_urdf(problems_dir) : fs::path(urdf);
  if (ro.urdf.empty())
    usage_error(
        "no reference robot: give --robot-urdf (no panda_reference/panda.urdf found next "
        "to '" +
        problems_dir.string() + "' or its parents)");
  if (!srdf.empty()) {
    ro.srdf = srdf;
  } else if (fs::is_regular_file(ro.urdf.parent_path() / "panda.srdf", ec)) {
    ro.srdf = ro.urdf.parent_path() / "panda.srdf";
  }
  ro.limits = limits.empty() ? fs::path(RECEDE_SOURCE_ROBOT_DIR) / "limits.yaml" : fs::path(limits);
  for (const auto& p : package_paths) ro.package_paths.emplace_back(p);
  ro.package_paths.push_back(ro.urdf.parent_path());
  return RobotModel::load(ro);
}

}  // namespace bench_detail

namespace {

using namespace bench_detail;

struct RunRow {
  std::string family, problem, planner_status, validator_ok, validator_note, endpoint_limits;
  int run = 0;
  std::uint64_t seed = 0;
  bool solved = false;
  double planning_time_s = 0.0;
  double path_length_rad = 0.0;
  std::size_t waypoints = 0;
  std::uint64_t collision_checks = 0;
  std::string planner_stats;  ///< the planner's PlanResult::stats as "key=value;..."
};

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}


struct FamilySummary {
  std::string family;
  int problems = 0, runs = 0, solved = 0, planner_solved = 0, validator_rejected = 0;
  int on_limit_problems = 0, outside_limit_problems = 0, invalid_endpoint_problems = 0;
  int over_time_limit = 0;  ///< solved runs whose plan() returned after the time limit
  /// Runs (and solved runs) of well-posed problems: start and goal inside the limits (within
  /// the tolerance) and collision-free on the validator's meshes.
  int well_posed_runs = 0, well_posed_solved = 0;
  std::vector<double> solved_times, all_times;
  /// The planner's kSearchTimeStat of the validator-accepted runs that report it [s].
  std::vector<double> search_times;
  std::vector<std::string> outside_limit_names, invalid_endpoint_names;
};

/// Every numeric option and the folders, checked before anything runs.
void check_args(const BenchArgs& args) {
  if (args.runs < 1 || args.runs > 100000)
    usage_error("--runs must be at least 1 and at most 100000 (got " + std::to_string(args.runs) +
                ")");
  if (!(args.time_limit_s > 0.0) || !(args.time_limit_s <= kMaxDurationS))
    usage_error("--time-limit must be a positive number of seconds, at most 3600 (got " +
                format_number(args.time_limit_s) + ")");
  if (args.seed > kMaxSeed)
    usage_error("--seed must be in [0, 2^53] (got " + std::to_string(args.seed) + ")");
  if (!(args.validate_resolution_rad > 0.0) || args.validate_resolution_rad > 0.005)
    usage_error("--validate-resolution-rad must be in (0, 0.005]");
  if (!(args.limit_tolerance_rad >= 0.0) || args.limit_tolerance_rad > 0.1)
    usage_error("--limit-tolerance-rad must be in [0, 0.1]");
  if (args.out_dir.empty()) usage_error("--out DIR is required");
  std::error_code ec;
  if (!fs::is_directory(args.problems_dir, ec))
    usage_error("problem folder '" + args.problems_dir + "' is not a directory");
}

/// The plugins' parameters, and the planner and checker built once on `probe_scene` so that
/// unknown names (PluginError, exit 3) and bad parameters stop the bench before any run.
struct PluginSetup {
  ConfigNode planner_params, collision_params, validator_params;
};

PluginSetup check_plugins(const BenchArgs& args, const RobotModel& robot, const Scene& probe_scene,
                          Logger& logger) {
  Registry& registry = Registry::instance();
  std::vector<fs::path> extra(args.plugin_paths.begin(), args.plugin_paths.end());
  registry.scan(extra);
  registry.find(Kind::kPlanner, args.planner);      // PluginError (exit 3) when unknown
  registry.find(Kind::kCollision, args.collision);  // idem
  registry.find(Kind::kCollision, "fcl");           // the validator
  PluginSetup setup{params_arg(args.planner_params, "--planner-params"),
                    params_arg(args.collision_params, "--collision-params"),
                    ConfigNode::make_map({"<validator>", 0, 0}, "validation")};
  setup.validator_params.set("use_meshes", ConfigNode::make_scalar("true", {}, "use_meshes"));
  RunContext probe(robot, probe_scene, args.seed, logger);
  auto pl = probe.make_planner(args.planner, setup.planner_params);
  auto cc = probe.make_collision(args.collision, setup.collision_params);
  return setup;
}

/// What the runs of every problem share.
struct BenchRunner {
  const BenchArgs& args;
  const RobotModel& robot;
  const JointLimits& limits;
  const JointLimits& planner_limits;
  const PluginSetup& plugins;
  Logger& logger;
  PartialFile& runs_file;
  bool tty = false;
};

/// The problem's endpoint limit class ("inside", "on_limit", "outside"), counted in `fam`.
std::string classify_endpoints(const BenchProblem& prob, const JointLimits& limits, double tol,
                               FamilySummary& fam) {
  std::string limit_detail;
  const std::string cls_s = limit_class(prob.start, limits, tol, limit_detail);
  const std::string cls_g = limit_class(prob.goal, limits, tol, limit_detail);
  const std::string endpoint = (cls_s == "outside" || cls_g == "outside")     ? "outside"
                               : (cls_s == "on_limit" || cls_g == "on_limit") ? "on_limit"
                                                                              : "inside";
  if (endpoint == "outside") {
    ++fam.outside_limit_problems;
    fam.outside_limit_names.push_back(prob.name + " (" + limit_detail + ")");
  } else if (endpoint == "on_limit") {
    ++fam.on_limit_problems;
  }
  return endpoint;
}

/// One seeded plan() call, timed, with its statistics; a throwing planner is infeasible.
PlanResult plan_once(Planner& planner, const BenchProblem& prob, CollisionChecker& checker,
                     const JointLimits& planner_limits, std::uint64_t seed, double time_limit_s,
                     RunRow& row) {
  PlanningProblem pp;
  pp.start = prob.start;
  pp.goal = prob.goal;
  pp.checker = &checker;
  pp.limits = &planner_limits;
  pp.seed = seed;
  const std::uint64_t checks_before = checker.checks();
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  try {
    const Termination termination(time_limit_s);
    result = planner.plan(pp, termination);
  } catch (const std::exception& e) {
    result.status = PlanStatus::kInfeasible;
    result.message = std::string("planner threw: ") + e.what();
  }
  row.planning_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  row.planner_status = to_string(result.status);
  row.collision_checks =
      result.collision_checks != 0 ? result.collision_checks : checker.checks() - checks_before;
  row.waypoints = result.path.size();
  for (const auto& [key, value] : result.stats)
    row.planner_stats += (row.planner_stats.empty() ? "" : ";") + key + "=" + format_number(value);
  for (std::size_t i = 1; i < result.path.size(); ++i)
    row.path_length_rad += (result.path[i] - result.path[i - 1]).norm();
  return result;
}

void write_run_row(std::ostream& csv, const RunRow& row, bool planner_solved) {
  csv << csv_field(row.family) << "," << csv_field(row.problem) << "," << row.run << "," << row.seed
      << "," << (row.solved ? 1 : 0) << "," << row.planner_status << ","
      << format_number(row.planning_time_s) << ","
      << (planner_solved ? format_number(row.path_length_rad) : "") << "," << row.waypoints << ","
      << row.collision_checks << "," << row.validator_ok << "," << csv_field(row.validator_note)
      << "," << row.endpoint_limits << "," << csv_field(row.planner_stats) << "\n";
}

/// Every run of problem `pi`: planned, validated, counted in `fam`, one runs.csv row each.
void run_problem(const BenchRunner& b, const std::vector<BenchProblem>& problems, std::size_t pi,
                 FamilySummary& fam) {
  const BenchArgs& args = b.args;
  const BenchProblem& prob = problems[pi];
  const double tol = args.limit_tolerance_rad;
  fam.family = prob.family;
  ++fam.problems;
  const std::string endpoint = classify_endpoints(prob, b.limits, tol, fam);

  RunContext context(b.robot, prob.scene, args.seed, b.logger);
  auto validator = context.make_collision("fcl", b.plugins.validator_params);
  auto checker = context.make_collision(args.collision, b.plugins.collision_params);
  const bool start_free = !validator->in_collision(prob.start);
  const bool goal_free = !validator->in_collision(prob.goal);
  if (!start_free || !goal_free) {
    ++fam.invalid_endpoint_problems;
    fam.invalid_endpoint_names.push_back(prob.name + (start_free ? "" : " start") +
                                         (goal_free ? "" : " goal"));
  }

  const bool well_posed = endpoint != "outside" && start_free && goal_free;
  int solved_here = 0;
  for (int r = 0; r < args.runs; ++r) {
    RunRow row;
    row.family = prob.family;
    row.problem = prob.name;
    row.run = r;
    row.seed = args.seed + static_cast<std::uint64_t>(r);
    row.endpoint_limits = endpoint;
    if (b.tty)
      std::cout << "\r[" << pi + 1 << "/" << problems.size() << "] " << prob.family << "/"
                << prob.name << " run " << r + 1 << "/" << args.runs << "        " << std::flush;

    auto planner = context.make_planner(args.planner, b.plugins.planner_params);
    const PlanResult result =
        plan_once(*planner, prob, *checker, b.planner_limits, row.seed, args.time_limit_s, row);
    const bool planner_solved = result.status == PlanStatus::kSolved;
    if (planner_solved) {
      ++fam.planner_solved;
      const Verdict v = validate_path(result.path, prob.start, prob.goal, b.limits, tol, *validator,
                                      args.validate_resolution_rad);
      row.validator_ok = v.ok ? "1" : "0";
      row.validator_note = v.note;
      row.solved = v.ok;
      if (!v.ok) ++fam.validator_rejected;
    } else {
      row.validator_ok = "na";
      row.validator_note = result.message;
    }
    ++fam.runs;
    if (well_posed) {
      ++fam.well_posed_runs;
      if (row.solved) ++fam.well_posed_solved;
    }
    fam.all_times.push_back(row.planning_time_s);
    if (row.solved && row.planning_time_s > args.time_limit_s) ++fam.over_time_limit;
    if (row.solved) {
      ++fam.solved;
      ++solved_here;
      fam.solved_times.push_back(row.planning_time_s);
      if (const auto it = result.stats.find(kSearchTimeStat); it != result.stats.end())
        fam.search_times.push_back(it->second);
    }
    write_run_row(b.runs_file.stream(), row, planner_solved);
    b.runs_file.check();
  }
  if (!b.tty)
    std::cout << "[" << pi + 1 << "/" << problems.size() << "] " << prob.family << "/" << prob.name
              << ": " << solved_here << "/" << args.runs << " solved"
              << (endpoint != "inside" ? " (endpoint " + endpoint + ")" : "")
              << (!start_free || !goal_free ? " (endpoint in collision for the validator)" : "")
              << std::endl;
}

/// The "ALL" row: every family's counts and times together.
FamilySummary total_of(const std::map<std::string, FamilySummary>& families) {
  FamilySummary total;
  total.family = "ALL";
  for (const auto& [name, f] : families) {
    total.problems += f.problems;
    total.runs += f.runs;
    total.solved += f.solved;
    total.planner_solved += f.planner_solved;
    total.validator_rejected += f.validator_rejected;
    total.on_limit_problems += f.on_limit_problems;
    total.outside_limit_problems += f.outside_limit_problems;
    total.invalid_endpoint_problems += f.invalid_endpoint_problems;
    total.over_time_limit += f.over_time_limit;
    total.well_posed_runs += f.well_posed_runs;
    total.well_posed_solved += f.well_posed_solved;
    total.solved_times.insert(total.solved_times.end(), f.solved_times.begin(),
                              f.solved_times.end());
    total.all_times.insert(total.all_times.end(), f.all_times.begin(), f.all_times.end());
    total.search_times.insert(total.search_times.end(), f.search_times.begin(),
                              f.search_times.end());
  }
  return total;
}

std::string summary_csv(const std::vector<const FamilySummary*>& all) {
  std::ostringstream sum_csv;
  sum_csv << "family,problems,runs,solved,success_rate,planner_solved,validator_rejected,"
             "median_planning_time_s,p95_planning_time_s,median_planning_time_all_s,"
             "on_limit_problems,outside_limit_problems,invalid_endpoint_problems,over_time_limit,"
             "well_posed_runs,well_posed_solved,well_posed_success_rate,median_search_time_s\n";
  for (const FamilySummary* f : all) {
    const double rate = f->runs > 0 ? static_cast<double>(f->solved) / f->runs : 0.0;
    sum_csv << csv_field(f->family) << "," << f->problems << "," << f->runs << "," << f->solved
            << "," << format_number(rate) << "," << f->planner_solved << ","
            << f->validator_rejected << "," << format_number(median(f->solved_times)) << ","
            << format_number(nearest_rank(f->solved_times, 0.95)) << ","
            << format_number(median(f->all_times)) << "," << f->on_limit_problems << ","
            << f->outside_limit_problems << "," << f->invalid_endpoint_problems << ","
            << f->over_time_limit << "," << f->well_posed_runs << "," << f->well_posed_solved << ","
            << format_number(f->well_posed_runs > 0
                                 ? static_cast<double>(f->well_posed_solved) / f->well_posed_runs
                                 : 0.0)
            << "," << format_number(median(f->search_times)) << "\n";
  }
  return sum_csv.str();
}

void write_family_json(std::ostream& js, const FamilySummary& f) {
  const double rate = f.runs > 0 ? static_cast<double>(f.solved) / f.runs : 0.0;
  js << "    {\"family\": " << json_string(f.family) << ", \"problems\": " << f.problems
     << ", \"runs\": " << f.runs << ", \"solved\": " << f.solved
     << ", \"success_rate\": " << json_number(rate) << ", \"planner_solved\": " << f.planner_solved
     << ", \"validator_rejected\": " << f.validator_rejected
     << ", \"median_planning_time_s\": " << json_number(median(f.solved_times))
     << ", \"p95_planning_time_s\": " << json_number(nearest_rank(f.solved_times, 0.95))
     << ", \"median_planning_time_all_s\": " << json_number(median(f.all_times))
     << ", \"median_search_time_s\": " << json_number(median(f.search_times))
     << ", \"over_time_limit\": " << f.over_time_limit
     << ", \"well_posed_runs\": " << f.well_posed_runs
     << ", \"well_posed_solved\": " << f.well_posed_solved
     << ", \"on_limit_problems\": " << f.on_limit_problems << ", \"outside_limit_problems\": [";
  for (std::size_t k = 0; k < f.outside_limit_names.size(); ++k)
    js << (k ? ", " : "") << json_string(f.outside_limit_names[k]);
  js << "], \"invalid_endpoint_problems\": [";
  for (std::size_t k = 0; k < f.invalid_endpoint_names.size(); ++k)
    js << (k ? ", " : "") << json_string(f.invalid_endpoint_names[k]);
  js << "]}";
}

/// summary.json: the settings, the wall time and one entry per family (then "ALL").
std::string summary_json(const BenchArgs& args, const PluginSetup& plugins, double wall_time_s,
                         const std::vector<const FamilySummary*>& all) {
  std::ostringstream js;
  js << "{\n  \"planner\": " << json_string(args.planner)
     << ",\n  \"planner_params\": " << json_string(plugins.planner_params.to_yaml())
     << ",\n  \"collision\": " << json_string(args.collision)
     << ",\n  \"collision_params\": " << json_string(plugins.collision_params.to_yaml())
     << ",\n  \"validator\": {\"plugin\": \"fcl\", \"use_meshes\": true, \"robot_urdf\": "
     << json_string((args.robot_urdf.empty() ? default_reference_urdf(args.problems_dir)
                                             : fs::path(args.robot_urdf))
                        .string())
     << ", \"resolution_rad\": " << json_number(args.validate_resolution_rad)
     << ", \"limit_tolerance_rad\": " << json_number(args.limit_tolerance_rad)
     << "},\n  \"runs_per_problem\": " << args.runs
     << ",\n  \"time_limit_s\": " << json_number(args.time_limit_s)
     << ",\n  \"seed\": " << args.seed << ",\n  \"wall_time_s\": " << json_number(wall_time_s)
     << ",\n  \"timing_note\": \"median/p95 over validator-accepted runs; *_all over every run; "
        "search = the planner's search_time_s (planning before post-processing), when reported\""
     << ",\n  \"families\": [\n";
  for (std::size_t i = 0; i < all.size(); ++i) {
    write_family_json(js, *all[i]);
    js << (i + 1 < all.size() ? "," : "") << "\n";
  }
  js << "  ]\n}\n";
  return js.str();
}

}  // namespace

int bench(const BenchArgs& args) {
  check_args(args);
  const RobotModel robot = load_reference_robot(args.robot_urdf, args.robot_srdf, args.robot_limits,
                                                args.package_paths, args.problems_dir);
  const JointLimits& limits = robot.limits();
  const double tol = args.limit_tolerance_rad;
  // The planner's limits: position bounds widened by the tolerance (MBM goals lie ON limits).
  const JointLimits planner_limits((limits.lower().array() - tol).matrix(),
                                   (limits.upper().array() + tol).matrix(), limits.velocity(),
                                   limits.acceleration(), limits.jerk(), limits.effort());
  const std::vector<BenchProblem> problems = find_problems(args.problems_dir, robot);
  if (problems.empty())
    usage_error("no MotionBenchMaker problem files (*.yaml with family/start/goal) under '" +
                args.problems_dir + "'");
  QuietLogger logger;
  const PluginSetup plugins = check_plugins(args, robot, problems.front().scene, logger);

  // The previous results stay until this set is complete: rows go to runs.csv.partial.
  create_output_folder(args.out_dir);
  const fs::path out(args.out_dir);
  PartialFile runs_file(out / "runs.csv");
  runs_file.stream()
      << "family,problem,run,seed,solved,planner_status,planning_time_s,path_length_rad,"
         "waypoints,collision_checks,validator_ok,validator_note,endpoint_limits,planner_stats\n";
  const BenchRunner runner{args,    robot,  limits,    planner_limits,
                           plugins, logger, runs_file, isatty(STDOUT_FILENO) != 0};
  std::map<std::string, FamilySummary> families;
  const auto bench_start = std::chrono::steady_clock::now();
  for (std::size_t pi = 0; pi < problems.size(); ++pi)
    run_problem(runner, problems, pi, families[problems[pi].family]);
  if (runner.tty) std::cout << "\n";

  const FamilySummary total = total_of(families);
  std::vector<const FamilySummary*> all;
  for (const auto& [name, f] : families) all.push_back(&f);
  all.push_back(&total);
  const std::string sum_csv = summary_csv(all);
  const std::string js = summary_json(
      args, plugins,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - bench_start).count(), all);
  // Old summaries go first, so no summary ever describes runs.csv rows that are not there.
  for (const char* name : {"summary.json", "summary.csv"}) {
    std::error_code removed;
    fs::remove(out / name, removed);
  }
  runs_file.commit();
  write_file_atomic(out / "summary.csv", sum_csv);
  write_file_atomic(out / "summary.json", js);

  std::cout << "bench: " << total.solved << "/" << total.runs << " runs solved and validated ("
            << total.validator_rejected << " rejected by the validator) over " << total.problems
            << " problems; results in " << out.string()
            << "/ (runs.csv, summary.csv, summary.json)\n";
  return 0;
}

}  // namespace recede::cli
