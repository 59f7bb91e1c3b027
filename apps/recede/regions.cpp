#include "regions.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/pipeline.hpp>
#include <recede/planner.hpp>
#include <recede/regions/iris.hpp>
#include <recede/regions/region_graph.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/scene_source.hpp>
#include <recede/trajectory.hpp>

#include "stats.hpp"
#include "quiet_logger.hpp"

namespace recede::cli {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

const std::vector<std::string> kOptionKeys = {"epsilon",
                                              "delta",
                                              "margin_rad",
                                              "initial_radius_rad",
                                              "max_outer_iterations",
                                              "max_rounds",
                                              "max_faces_per_round",
                                              "max_faces",
                                              "bisection_tol_rad",
                                              "mixing_steps",
                                              "target_coverage",
                                              "coverage_samples",
                                              "time_budget_s",
                                              "max_regions",
                                              "seeds_per_round",
                                              "stop_when_connected",
                                              "guide_to_connect",
                                              "interior_margin_rad",
                                              "seed_path_planner",
                                              "seed_path_step_rad",
                                              "seed_path_time_s",
                                              "collision"};

struct RegionOptions {
  regions::CoverageOptions cover;
  bool stop_when_connected = true;
  double interior_margin_rad = 0.01;
  const ConfigNode* collision = nullptr;
  /// Path seeding: when set, this planner (by name, default parameters) plans start -> goal and
  /// regions are seeded along its path every seed_path_step_rad (max-norm) before coverage.
  std::string seed_path_planner;
  double seed_path_step_rad = 0.2;
  double seed_path_time_s = 10.0;
};

RegionOptions read_options(const ConfigNode* n) {
  RegionOptions o;
  if (n == nullptr || n->is_null()) return o;
  if (!n->is_map()) n->fail("region options must be a map");
  n->require_keys_in(kOptionKeys, "the region options");
  auto real = [&](const char* k, double& v, double lo, double hi) {
    if (const ConfigNode* x = n->find(k)) {
      v = x->as_double();
      if (!(v >= lo && v <= hi))
        x->fail(std::string(k) + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "]");
    }
  };
  auto integer = [&](const char* k, int& v, int lo, int hi) {
    if (const ConfigNode* x = n->find(k)) {
      const auto i = x->as_int();
      if (i < lo || i > hi)
        x->fail(std::string(k) + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "]");
      v = static_cast<int>(i);
    }
  };
  auto& g = o.cover.grow;
  real("epsilon", g.epsilon, 1e-4, 0.5);
  real("delta", g.delta, 1e-6, 0.5);
  real("margin_rad", g.margin_rad, 0.0, 0.5);
  real("initial_radius_rad", g.initial_radius_rad, 1e-4, 1.0);
  integer("max_outer_iterations", g.max_outer_iterations, 1, 20);
  integer("max_rounds", g.max_rounds, 1, 10000);
  integer("max_faces_per_round", g.max_faces_per_round, 1, 1000);
  integer("max_faces", g.max_faces, 1, 10000);
  real("bisection_tol_rad", g.bisection_tol_rad, 1e-6, 0.5);
  integer("mixing_steps", g.mixing_steps, 1, 1000);
  real("target_coverage", o.cover.target_coverage, 0.0, 1.0);
  integer("coverage_samples", o.cover.coverage_samples, 10, 1000000);
  real("time_budget_s", o.cover.time_budget_s, 0.0, 86400.0);
  integer("max_regions", o.cover.max_regions, 1, 100000);
  integer("seeds_per_round", o.cover.seeds_per_round, 1, 1000);
  real("interior_margin_rad", o.interior_margin_rad, 0.0, 0.5);
  if (const ConfigNode* x = n->find("stop_when_connected")) o.stop_when_connected = x->as_bool();
  if (const ConfigNode* x = n->find("guide_to_connect")) o.cover.guide_to_connect = x->as_bool();
  o.cover.interior_margin_rad = o.interior_margin_rad;
  o.collision = n->find("collision");
  if (const ConfigNode* x = n->find("seed_path_planner")) o.seed_path_planner = x->scalar();
  real("seed_path_step_rad", o.seed_path_step_rad, 1e-3, 10.0);
  real("seed_path_time_s", o.seed_path_time_s, 1e-3, 3600.0);
  return o;
}

Eigen::VectorXd configuration(const ConfigNode& n, int dof) {
  const std::vector<double> v = n.as_double_vector();
  if (static_cast<int>(v.size()) != dof)
    n.fail("needs " + std::to_string(dof) + " joint values (named states are not supported here)");
  Eigen::VectorXd q(dof);
  for (int i = 0; i < dof; ++i) q(i) = v[static_cast<std::size_t>(i)];
  return q;
}

struct Generated {
  regions::CoverageResult result;
  bool connected = false;
  int edges = 0;
  double chain_length_rad = 0.0;
  std::string seed_path_status;       ///< the path planner's status when path seeding is on
  int seed_path_points = 0;           ///< seeds taken from the path (start and goal excluded)
  double seed_path_planning_s = 0.0;  ///< included in result.time_s
};

Generated generate(const ConfigNode& cfg, const RegionOptions& opt, std::uint64_t seed,
                   const std::string& scene_name) {
  std::vector<fs::path> plugin_paths;
  if (const ConfigNode* pp = cfg.find("plugin_paths"))
    for (const auto& e : pp->elements()) plugin_paths.push_back(e.as_path());
  Registry::instance().scan(plugin_paths);
  const RobotModel robot = RobotModel::load(read_robot_section(cfg.at("robot")));
  Scene scene;
  QuietLogger logger("recede regions");
  RunContext ctx(robot, scene, seed, logger);
  if (const ConfigNode* sc = cfg.find("scene"); sc != nullptr && !sc->is_null()) {
    if (sc->has("obstacles")) {
      scene = Scene(parse_obstacles(sc->at("obstacles")));
    } else {
      const ConfigNode empty = ConfigNode::make_map(sc->mark(), "scene.params");
      auto src = Registry::instance().create<SceneSource>(
          Kind::kScene, sc->at("plugin").scalar(), sc->has("params") ? sc->at("params") : empty,
          ctx);
      scene = src->load();
    }
  }
  ctx.set_scene(scene);
  std::string plugin = "fcl";
  ConfigNode params = ConfigNode::make_map({}, "collision.params");
  const ConfigNode* coll = opt.collision != nullptr ? opt.collision : cfg.find("collision");
  if (coll != nullptr && !coll->is_null()) {
    if (const ConfigNode* p = coll->find("plugin")) plugin = p->scalar();
    if (const ConfigNode* p = coll->find("params")) params = *p;
  }
  auto checker =
      Registry::instance().create<CollisionChecker>(Kind::kCollision, plugin, params, ctx);
  const ConfigNode& task = cfg.at("task");
  const Eigen::VectorXd start = configuration(task.at("start"), robot.dof());
  const Eigen::VectorXd goal = configuration(task.at("goal"), robot.dof());
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 17);
  Generated g;
  auto done = [&](const regions::RegionSet& set) {
    if (!opt.stop_when_connected) return false;
    const regions::RegionGraph graph(set, opt.interior_margin_rad);
    return graph.shortest_chain(start, goal).found;
  };
  // Seeds: start and goal first (the coverage guidance connects their components); with path
  // seeding, then the points of a planned path every seed_path_step_rad (free: the path is).
  std::vector<Eigen::VectorXd> seeds{start, goal};
  if (!opt.seed_path_planner.empty()) {
    const ConfigNode planner_params = ConfigNode::make_map({}, "regions.seed_path_planner");
    auto planner = Registry::instance().create<Planner>(Kind::kPlanner, opt.seed_path_planner,
                                                        planner_params, ctx);
    PlanningProblem pp;
    pp.start = start;
    pp.goal = goal;
    pp.checker = checker.get();
    pp.limits = &robot.limits();
    pp.seed = seed;
    const PlanResult pr = planner->plan(pp, Termination(opt.seed_path_time_s));
    g.seed_path_status = to_string(pr.status);
    g.seed_path_planning_s = pr.planning_time_s;
    if (pr.status == PlanStatus::kSolved) {
      for (std::size_t i = 1; i < pr.path.size(); ++i) {
        const Eigen::VectorXd a = pr.path[i - 1], b = pr.path[i];
        const int k = std::max(
            1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / opt.seed_path_step_rad)));
        for (int j = 1; j <= k; ++j)
          if (i + 1 < pr.path.size() || j < k) seeds.push_back(a + (b - a) * (double(j) / k));
      }
      g.seed_path_points = static_cast<int>(seeds.size()) - 2;
    }
  }
  g.result = regions::cover(*checker, robot.limits().lower(), robot.limits().upper(), seeds,
                            opt.cover, rng, done);
  g.result.time_s += g.seed_path_planning_s;  // region time = planning the seed path + growth
  g.result.set.joint_names = robot.joint_names();
  g.result.set.scene = scene_name;
  const regions::RegionGraph graph(g.result.set, opt.interior_margin_rad);
  g.edges = static_cast<int>(graph.edges().size());
  const regions::RegionChain c = graph.shortest_chain(start, goal);
  g.connected = c.found;
  g.chain_length_rad = c.length_rad;
  return g;
}

/// Table and CSV numbers here: 4 significant digits unless given, "-" when not finite.
std::string num(double v, int digits = 4) { return format_number(v, digits, "-"); }

double json_num(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) return std::nan("");
  return j[key].get<double>();
}

double parse_after(const std::string& text, const std::string& key) {
  const auto p = text.find(key);
  if (p == std::string::npos) return std::nan("");
  return std::atof(text.c_str() + p + key.size());
}

double executed_length(const fs::path& csv, int dof) {
  try {
    const Trajectory t = read_trajectory_csv(csv, dof);
    double len = 0;
    for (std::size_t i = 1; i < t.size(); ++i) len += (t[i].q - t[i - 1].q).norm();
    return len;
  } catch (const std::exception&) {
    return std::nan("");
  }
}

struct Row {
  std::string problem, family, method;
  int regions = 0;
  double region_time_s = std::nan(""), coverage = std::nan("");
  bool connected = false;
  bool success = false, collision_free = false;
  double exec_s = std::nan(""), length = std::nan(""), plan_control_s = std::nan("");
  double solve_med = std::nan(""), solve_p99 = std::nan(""), clearance = std::nan("");
  /// refinement (mpc.convex_regions): faces added, check/cut rounds, wall time, the largest
  /// estimated collision fraction of the chain's regions after it
  double cuts = std::nan(""), refine_iterations = std::nan(""), refine_s = std::nan("");
  double fraction = std::nan("");
  std::string message;
};

Row run_one(const ConfigNode& cfg, const fs::path& out, const std::string& problem,
            const std::string& family, const std::string& method, int dof) {
  Row row;
  row.problem = problem;
  row.family = family;
  row.method = method;
  RunOptions ro;
  ro.out_dir = out;
  ro.quiet = true;
  try {
    const RunOutcome o = run_pipeline(cfg, ro);
    const nlohmann::json m = nlohmann::json::parse(o.metrics_json);
    row.success = o.success;
    row.message = o.message;
    row.collision_free = m.value("collision_free", false);
    row.exec_s = json_num(m, "execution_time_s");
    row.plan_control_s = json_num(m, "planning_time_s") + json_num(m, "controller_time_s");
    row.clearance = json_num(m, "min_clearance_m");
    if (m.contains("controller")) {
      const std::string msg = m["controller"].value("message", "");
      row.solve_med = parse_after(msg, "solve_time_median_s=");
      row.solve_p99 = parse_after(msg, "solve_time_p99_s=");
      row.cuts = parse_after(msg, "refine_cuts=");
      row.refine_iterations = parse_after(msg, "refine_iterations=");
      row.refine_s = parse_after(msg, "refine_time_s=");
      row.fraction = parse_after(msg, "chain_collision_fraction_max=");
      if (!std::isfinite(row.solve_med)) {  // other controllers: per control step
        row.solve_med = json_num(m["controller"], "step_time_median_s");
        row.solve_p99 = json_num(m["controller"], "step_time_p99_s");
      }
    }
    row.length = executed_length(out / "trajectory.csv", dof);
  } catch (const Error& e) {
    row.message = e.what();
  }
  if (!std::isfinite(row.cuts)) {  // a refusal names its cuts: "refinement failed (..., N cuts"
    const auto p = row.message.find("refinement failed (");
    if (p != std::string::npos) {
      const auto c = row.message.find(", ", p);
      if (c != std::string::npos) row.cuts = std::atof(row.message.c_str() + c + 2);
    }
  }
  return row;
}

int generate_command(const RegionsArgs& a) {
  const ConfigNode cfg = load_config(a.config, a.overrides);
  ConfigNode opts;
  if (!a.options.empty()) opts = load_yaml_file(a.options);
  const RegionOptions o = read_options(a.options.empty() ? nullptr : &opts);
  const std::uint64_t seed =
      a.seed ? *a.seed
             : (cfg.has("seed") ? static_cast<std::uint64_t>(cfg.at("seed").as_int()) : 1);
  const Generated g = generate(cfg, o, seed, a.config);
  if (a.out.empty()) throw Error("regions generate: --out FILE is required", ExitCode::kUsage);
  regions::save_regions(a.out, g.result.set);
  std::cout << "regions: " << g.result.set.regions.size() << " (" << g.result.uncertified
            << " uncertified), intersections " << g.edges << ", coverage " << num(g.result.coverage)
            << " of " << g.result.coverage_samples << " free samples, time " << num(g.result.time_s)
            << " s, collision checks " << g.result.collision_checks
            << ", stop: " << g.result.stop_reason
            << ", start-goal chain: " << (g.connected ? "found" : "none");
  if (!o.seed_path_planner.empty())
    std::cout << ", seed path (" << o.seed_path_planner << "): " << g.seed_path_status << ", "
              << g.seed_path_points << " path seeds";
  std::cout << "\n";
  std::cout << "wrote " << a.out << "\n";
  return g.connected ? 0 : static_cast<int>(ExitCode::kTaskFailed);
}

std::string yaml_vector(const std::vector<double>& v) {
  std::ostringstream os;
  os << std::setprecision(17) << "[";
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  return os.str() + "]";
}

int experiment_command(const RegionsArgs& a) {
  const ConfigNode exp = load_yaml_file(a.config);
  exp.require_keys_in({"schema", "name", "seed", "regions", "convex", "problems", "baseline"},
                      "the regions experiment");
  const RegionOptions o = read_options(exp.find("regions"));
  const std::uint64_t seed =
      a.seed ? *a.seed
             : (exp.has("seed") ? static_cast<std::uint64_t>(exp.at("seed").as_int()) : 1);
  const bool baseline = !a.no_baseline && (!exp.has("baseline") || exp.at("baseline").as_bool());
  if (a.out.empty()) throw Error("regions experiment: --out DIR is required", ExitCode::kUsage);
  const fs::path out = a.out;
  fs::create_directories(out);
  std::vector<Row> rows;
  int count = 0;
  for (const ConfigNode& p : exp.at("problems").elements()) {
    if (a.max_problems >= 0 && count >= a.max_problems) break;
    ++count;
    p.require_keys_in({"name", "family", "config", "mbm"}, "a problem");
    const std::string name = p.at("name").scalar();
    const std::string family = p.has("family") ? p.at("family").scalar() : name;
    std::vector<std::string> ov;
    if (const ConfigNode* mbm = p.find("mbm")) {
      const fs::path file = mbm->as_path();
      const ConfigNode prob = load_yaml_file(file);
      ov.push_back("scene={plugin: mbm, params: {file: \"" + fs::absolute(file).string() + "\"}}");
      ov.push_back("task.start=" + yaml_vector(prob.at("start").as_double_vector()));
      ov.push_back("task.goal=" + yaml_vector(prob.at("goal").as_double_vector()));
    }
    ConfigNode cfg = load_config(p.at("config").as_path(), ov);
    cfg.set("seed", ConfigNode::make_scalar(std::to_string(seed), {}, "seed"));
    const fs::path dir = out / name;
    fs::create_directories(dir);
    std::cerr << "[" << name << "] regions ..." << std::endl;
    Generated g;
    std::string gen_error;
    try {
      g = generate(cfg, o, seed, name);
    } catch (const Error& e) {
      gen_error = e.what();
    }
    const int dof = static_cast<int>(cfg.at("task").at("start").as_double_vector().size());
    Row conv;
    if (gen_error.empty() && !o.seed_path_planner.empty())
      std::cerr << "[" << name << "] seed path (" << o.seed_path_planner
                << "): " << g.seed_path_status << ", " << g.seed_path_points << " path seeds, "
                << g.result.set.regions.size() << " regions" << std::endl;
    if (gen_error.empty()) {
      const fs::path rfile = fs::absolute(dir / "regions.yaml");
      regions::save_regions(rfile, g.result.set);
      ConfigNode c = cfg;
      c.set("planner",
            parse_yaml("plugin: region_chain\nparams: {regions_file: \"" + rfile.string() + "\"}\n",
                       "<regions experiment>"));
      ConfigNode ctrl = parse_yaml(
          "plugin: mpc.convex_regions\nparams: {regions_file: \"" + rfile.string() + "\"}\n",
          "<regions experiment>");
      if (const ConfigNode* cp = exp.find("convex"); cp != nullptr && !cp->is_null()) {
        ConfigNode merged = ctrl.at("params");
        merged.merge_from(*cp);
        ctrl.set("params", merged);
      }
      c.set("controller", ctrl);
      std::cerr << "[" << name << "] mpc.convex_regions ..." << std::endl;
      conv = run_one(c, dir / "convex", name, family, "regions+mpc.convex_regions", dof);
    } else {
      conv.problem = name;
      conv.family = family;
      conv.method = "regions+mpc.convex_regions";
      conv.message = "region generation failed: " + gen_error;
    }
    conv.regions = static_cast<int>(g.result.set.regions.size());
    conv.region_time_s = g.result.time_s;
    conv.coverage = g.result.coverage;
    conv.connected = g.connected;
    rows.push_back(conv);
    if (baseline) {
      std::cerr << "[" << name << "] baseline ..." << std::endl;
      rows.push_back(run_one(cfg, dir / "baseline", name, family, "rrt+mpc (config)", dof));
    }
  }
  // results.csv
  std::ofstream csv(out / "results.csv");
  csv << "problem,family,method,regions,region_time_s,coverage,connected,success,collision_free,"
         "execution_time_s,path_length_rad,plan_control_time_s,solve_median_s,solve_p99_s,"
         "min_clearance_m,refine_cuts,refine_iterations,refine_time_s,chain_collision_fraction_est,"
         "message\n";
  for (const Row& r : rows) {
    std::string msg = r.message;
    for (char& ch : msg)
      if (ch == '"' || ch == '\n') ch = '\'';
    csv << r.problem << "," << r.family << "," << r.method << "," << r.regions << ","
        << num(r.region_time_s, 6) << "," << num(r.coverage, 6) << "," << r.connected << ","
        << r.success << "," << r.collision_free << "," << num(r.exec_s, 6) << ","
        << num(r.length, 6) << "," << num(r.plan_control_s, 6) << "," << num(r.solve_med, 6) << ","
        << num(r.solve_p99, 6) << "," << num(r.clearance, 6) << "," << num(r.cuts, 6) << ","
        << num(r.refine_iterations, 6) << "," << num(r.refine_s, 6) << "," << num(r.fraction, 6)
        << ",\"" << msg << "\"\n";
  }
  // results.md
  std::ofstream md(out / "results.md");
  md << "| problem | method | regions | region time [s] | coverage | success | collision-free "
        "| execution [s] | path [rad] | plan+control [s] | solve median / p99 [ms] | min "
        "clearance [mm] | cuts / rounds | refine [s] | est. collision fraction |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    md << "| " << r.problem << " | " << r.method << " | "
       << (r.method.rfind("regions", 0) == 0 ? std::to_string(r.regions) : "-") << " | "
       << num(r.region_time_s, 3) << " | " << num(r.coverage, 3) << " | "
       << (r.success ? "yes" : "no") << " | " << (r.collision_free ? "yes" : "no") << " | "
       << num(r.exec_s, 3) << " | " << num(r.length, 3) << " | " << num(r.plan_control_s, 3)
       << " | " << num(1e3 * r.solve_med, 3) << " / " << num(1e3 * r.solve_p99, 3) << " | "
       << num(1e3 * r.clearance, 3) << " | " << num(r.cuts, 3) << " / "
       << num(r.refine_iterations, 3) << " | " << num(r.refine_s, 3) << " | " << num(r.fraction, 3)
       << " |\n";
  // per family and method
  md << "\n| family | method | problems | solved | regions (mean) | region time (mean) [s] | "
        "coverage (mean) |\n|---|---|---|---|---|---|---|\n";
  std::vector<std::pair<std::string, std::string>> keys;
  for (const Row& r : rows)
    if (std::find(keys.begin(), keys.end(), std::make_pair(r.family, r.method)) == keys.end())
      keys.emplace_back(r.family, r.method);
  for (const auto& [f, m] : keys) {
    int n = 0, solved = 0;
    double reg = 0, rt = 0, cov = 0;
    for (const Row& r : rows)
      if (r.family == f && r.method == m) {
        ++n;
        solved += r.success ? 1 : 0;
        reg += r.regions;
        rt += std::isfinite(r.region_time_s) ? r.region_time_s : 0;
        cov += std::isfinite(r.coverage) ? r.coverage : 0;
      }
    const bool conv = m.rfind("regions", 0) == 0;
    md << "| " << f << " | " << m << " | " << n << " | " << solved << " | "
       << (conv ? num(reg / n, 3) : "-") << " | " << (conv ? num(rt / n, 3) : "-") << " | "
       << (conv ? num(cov / n, 3) : "-") << " |\n";
  }
  md.close();
  std::ifstream in(out / "results.md");
  std::cout << in.rdbuf();
  return 0;
}

}  // namespace

int regions(const RegionsArgs& args) {
  if (args.action == "generate") return generate_command(args);
  if (args.action == "experiment") return experiment_command(args);
  throw Error("regions: unknown action '" + args.action + "' (generate | experiment)",
              ExitCode::kUsage);
}

}  // namespace recede::cli
