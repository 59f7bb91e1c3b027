// The sweep runner and shard merge (bench_sweep.hpp).
#include "bench_sweep.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unistd.h>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/controller.hpp>
#include <recede/planner.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/simulator.hpp>
#include <recede/trajectory.hpp>
#include <recede/validator.hpp>

#include "bench_common.hpp"
#include "bench_db.hpp"
#include "stats.hpp"

namespace recede::cli {

namespace fs = std::filesystem;
using namespace bench_detail;

namespace {

struct PipelineSpec {
  std::string name, planner, collision, controller;
  const ConfigNode* node = nullptr;  ///< the pipeline's entry in the experiment file
  ConfigNode planner_params, collision_params, controller_params;
};

struct Experiment {
  std::string name;
  std::uint64_t seed = 1;
  int runs = 1;
  double time_limit_s = 1.0;
  double max_execution_s = 30.0;
  double validate_resolution_rad = 0.005;
  double limit_tolerance_rad = 1e-4;
  std::string urdf, srdf, limits;
  std::vector<fs::path> problem_sets;
  std::vector<const ConfigNode*> problem_set_nodes;
  std::vector<PipelineSpec> pipelines;
};

/// Set by SIGINT/SIGTERM during a sweep: the running plan is cancelled (through Termination), not
/// recorded, and the sweep stops; every finished run is already committed. A function-local static
/// because a signal handler can reach nothing else.
std::atomic<bool>& interrupt_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

extern "C" void on_interrupt(int) { interrupt_flag().store(true); }

/// Installs on_interrupt for SIGINT and SIGTERM; restores the previous handlers on destruction.
class InterruptGuard {
 public:
  InterruptGuard() {
    interrupt_flag().store(false);
    old_int_ = std::signal(SIGINT, on_interrupt);
    old_term_ = std::signal(SIGTERM, on_interrupt);
  }
  ~InterruptGuard() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*old_int_)(int) = SIG_DFL;
  void (*old_term_)(int) = SIG_DFL;
};

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex(std::uint64_t v) {
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << v;
  return os.str();
}

std::vector<std::string> names_of(const ConfigNode& n) {
  if (n.is_sequence()) {
    std::vector<std::string> v = n.as_string_vector();
    if (v.empty()) n.fail("must name at least one plugin");
    return v;
  }
  return {n.scalar()};
}

ConfigNode params_or_empty(const ConfigNode& entry, const char* key) {
  const ConfigNode* p = entry.find(key);
  if (p == nullptr || p->is_null()) return ConfigNode::make_map(entry.mark(), key);
  if (!p->is_map()) p->fail(std::string(key) + " must be a map of parameters");
  return *p;
}

Experiment parse_experiment(const ConfigNode& doc) {
  if (!doc.is_map()) doc.fail("an experiment file must be a YAML map");
  doc.require_keys_in({"schema", "name", "seed", "runs", "time_limit_s", "max_execution_s", "robot",
                       "validation", "problem_sets", "pipelines"},
                      "experiment");
  Experiment e;
  if (const ConfigNode* s = doc.find("schema"); s && s->as_int() != 1)
    s->fail("unsupported schema version (this recede reads schema 1)");
  e.name = doc.has("name") ? doc.at("name").scalar() : std::string("sweep");
  if (const ConfigNode* n = doc.find("seed")) {
    if (n->as_int() < 0) n->fail("seed must be >= 0");
    e.seed = static_cast<std::uint64_t>(n->as_int());
  }
  if (const ConfigNode* n = doc.find("runs")) {
    if (n->as_int() < 1) n->fail("runs must be at least 1");
    e.runs = static_cast<int>(n->as_int());
  }
  if (const ConfigNode* n = doc.find("time_limit_s")) {
    if (!(n->as_double() > 0.0)) n->fail("time_limit_s must be > 0");
    e.time_limit_s = n->as_double();
  }
  if (const ConfigNode* n = doc.find("max_execution_s")) {
    if (!(n->as_double() > 0.0)) n->fail("max_execution_s must be > 0");
    e.max_execution_s = n->as_double();
  }
  if (const ConfigNode* r = doc.find("robot")) {
    r->require_keys_in({"urdf", "srdf", "limits"}, "robot");
    if (const ConfigNode* n = r->find("urdf")) e.urdf = n->as_path().string();
    if (const ConfigNode* n = r->find("srdf")) e.srdf = n->as_path().string();
    if (const ConfigNode* n = r->find("limits")) e.limits = n->as_path().string();
  }
  if (const ConfigNode* v = doc.find("validation")) {
    v->require_keys_in({"resolution_rad", "limit_tolerance_rad"}, "validation");
    if (const ConfigNode* n = v->find("resolution_rad")) {
      if (!(n->as_double() > 0.0) || n->as_double() > 0.005) n->fail("must be in (0, 0.005]");
      e.validate_resolution_rad = n->as_double();
    }
    if (const ConfigNode* n = v->find("limit_tolerance_rad")) {
      if (!(n->as_double() >= 0.0) || n->as_double() > 0.1) n->fail("must be in [0, 0.1]");
      e.limit_tolerance_rad = n->as_double();
    }
  }
  const ConfigNode& sets = doc.at("problem_sets");
  if (!sets.is_sequence() || sets.size() == 0)
    sets.fail("problem_sets must be a non-empty list of problem folders");
  for (const ConfigNode& s : sets.elements()) {
    e.problem_sets.push_back(s.as_path());
    e.problem_set_nodes.push_back(&s);
  }
  const ConfigNode& pipes = doc.at("pipelines");
  if (!pipes.is_sequence() || pipes.size() == 0) pipes.fail("pipelines must be a non-empty list");
  std::set<std::string> seen;
  for (const ConfigNode& p : pipes.elements()) {
    if (!p.is_map()) p.fail("a pipeline must be a map (name, planner, collision, ...)");
    p.require_keys_in({"name", "planner", "planner_params", "collision", "collision_params",
                       "controller", "controller_params"},
                      "pipeline");
    const std::vector<std::string> planners = names_of(p.at("planner"));
    const std::vector<std::string> collisions =
        p.has("collision") ? names_of(p.at("collision")) : std::vector<std::string>{"fcl"};
    std::vector<std::string> controllers{""};
    if (const ConfigNode* c = p.find("controller"); c && !c->is_null()) controllers = names_of(*c);
    const std::string base = p.has("name") ? p.at("name").scalar() : std::string();
    const bool single = planners.size() * collisions.size() * controllers.size() == 1;
    for (const auto& pl : planners)
      for (const auto& co : collisions)
        for (const auto& ct : controllers) {
          PipelineSpec spec;
          spec.planner = pl;
          spec.collision = co;
          spec.controller = ct;
          spec.node = &p;
          spec.planner_params = params_or_empty(p, "planner_params");
          spec.collision_params = params_or_empty(p, "collision_params");
          spec.controller_params = params_or_empty(p, "controller_params");
          if (single && !base.empty()) {
            spec.name = base;
          } else {
            spec.name =
                (base.empty() ? "" : base + ".") + pl + "+" + co + (ct.empty() ? "" : "+" + ct);
          }
          if (spec.name.find('/') != std::string::npos)
            p.fail("pipeline name '" + spec.name + "' must not contain '/'");
          if (!seen.insert(spec.name).second) p.fail("duplicate pipeline name '" + spec.name + "'");
          e.pipelines.push_back(std::move(spec));
        }
  }
  return e;
}

struct RunItem {
  std::size_t problem = 0, pipeline = 0;
  int run = 0;
  std::string key;
};

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = std::lround(s);
  std::ostringstream os;
  if (t >= 3600) os << t / 3600 << "h";
  if (t >= 60) os << std::setw(t >= 3600 ? 2 : 1) << std::setfill('0') << (t / 60) % 60 << "m";
  os << std::setw(t >= 60 ? 2 : 1) << std::setfill('0') << t % 60 << "s";
  return os.str();
}

/// Executes the planned path with the controller on the `kinematic` simulator at 1 kHz.
void execute(Context& context, const PipelineSpec& spec, const Path& path,
             const JointLimits& limits, double max_s, CollisionChecker& validator,
             double resolution_rad, RunRecord& row) {
  try {
    auto controller = context.make_controller(spec.controller, spec.controller_params);
    auto sim = Registry::instance().create<Simulator>(
        Kind::kSimulator, "kinematic", ConfigNode::make_map({"<bench>", 0, 0}, "simulator"),
        context);
    ControlTask task;
    task.start = JointState::at_rest(path.front());
    task.path = path;
    task.limits = &limits;
    task.control_period_s = 1e-3;
    controller->start(task);
    sim->reset(task.start, 0.0);
    Command cmd = Command::hold(path.front());
    ControlStatus status = ControlStatus::kRunning;
    const auto steps = static_cast<long>(std::ceil(max_s / task.control_period_s));
    Trajectory executed;
    long k = 0;
    for (; k < steps && status == ControlStatus::kRunning && !interrupt_flag().load(); ++k) {
      const double t = static_cast<double>(k) * task.control_period_s;
      const JointState& x = sim->state();
      status = controller->step(t, x, cmd);
      executed.push_back({t, x.q, x.qd, x.qdd, cmd.jerk_begin});
      if (status == ControlStatus::kRunning) sim->step(cmd, task.control_period_s);
    }
    row.controller_status = status == ControlStatus::kRunning ? "timeout" : to_string(status);
    row.execution_time_s = executed.empty() ? 0.0 : executed.back().t_s;
    row.final_error_rad = (sim->state().q - path.back()).cwiseAbs().maxCoeff();
    if (!sim->events().empty())
      row.controller_status += "; " + std::to_string(sim->events().size()) + " simulator events";
    // The executed trajectory through the same independent validator as the path.
    ValidationOptions vo;
    vo.resolution_rad = resolution_rad;
    vo.compute_clearance = false;
    const ValidationReport v = validate_trajectory(executed, limits, validator, vo);
    row.controller_status += v.ok() ? "; executed trajectory valid"
                                    : "; executed trajectory INVALID: " + v.first_violation;
  } catch (const std::exception& ex) {
    row.controller_status = std::string("failed: ") + ex.what();
    row.execution_time_s = std::nan("");
    row.final_error_rad = std::nan("");
  }
}

void write_summary(const std::vector<RunRecord>& runs, const fs::path& file) {
  struct Agg {
    int runs = 0, solved = 0;
    std::vector<double> times;
  };
  std::map<std::pair<std::string, std::string>, Agg> agg;
  for (const RunRecord& r : runs) {
    for (const std::string& fam : {r.family, std::string("ALL")}) {
      Agg& a = agg[{r.pipeline, fam}];
      ++a.runs;
      a.solved += r.solved ? 1 : 0;
      if (r.solved) a.times.push_back(r.planning_time_s);
    }
  }
  std::ofstream os(file);
  os << "pipeline,family,runs,solved,success_rate,median_planning_time_s\n";
  for (const auto& [k, a] : agg) {
    os << k.first << "," << k.second << "," << a.runs << "," << a.solved << ","
       << static_cast<double>(a.solved) / a.runs << "," << format_number(median(a.times)) << "\n";
  }
}

}  // namespace

bool is_experiment_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::pair<int, int> parse_shard(const std::string& spec) {
  const auto slash = spec.find('/');
  auto bad = [&](const std::string& why) -> std::pair<int, int> {
    usage_error("--shard '" + spec + "': " + why + " (expected I/N with 1 <= I <= N, e.g. 2/4)");
  };
  if (slash == std::string::npos) return bad("no '/'");
  int i = 0, n = 0;
  try {
    std::size_t pos = 0;
    i = std::stoi(spec.substr(0, slash), &pos);
    if (pos != slash) return bad("I is not an integer");
    const std::string ns = spec.substr(slash + 1);
    n = std::stoi(ns, &pos);
    if (pos != ns.size()) return bad("N is not an integer");
  } catch (const std::exception&) {
    return bad("not two integers");
  }
  if (n < 1) return bad("N must be at least 1");
  if (i < 1 || i > n) return bad("I must be between 1 and N");
  return {i, n};
}

namespace {

/// Every problem of every problem set, in order, with its unique "family/name" id.
struct SweepProblems {
  std::vector<BenchProblem> problems;
  std::vector<std::string> ids;
};

SweepProblems load_sweep_problems(const Experiment& e, const RobotModel& robot) {
  SweepProblems out;
  std::set<std::string> ids;
  for (std::size_t s = 0; s < e.problem_sets.size(); ++s) {
    std::error_code ec;
    if (!fs::is_directory(e.problem_sets[s], ec))
      e.problem_set_nodes[s]->fail("problem folder '" + e.problem_sets[s].string() +
                                   "' is not a directory");
    std::vector<BenchProblem> found = find_problems(e.problem_sets[s], robot);
    if (found.empty())
      e.problem_set_nodes[s]->fail(
          "no MotionBenchMaker problem files (*.yaml with "
          "family/start/goal) under '" +
          e.problem_sets[s].string() + "'");
    for (auto& p : found) {
      const std::string id = p.family + "/" + p.name;
      if (!ids.insert(id).second)
        e.problem_set_nodes[s]->fail("problem '" + id + "' appears twice (" + p.file.string() +
                                     "); run keys must be unique");
      out.ids.push_back(id);
      out.problems.push_back(std::move(p));
    }
  }
  return out;
}

/// Every pipeline's plugins found and built once on `probe_scene` (names and parameters checked
/// before any run); returns the validator's parameters.
ConfigNode check_sweep_plugins(const Experiment& e, const std::vector<std::string>& plugin_paths,
                               const RobotModel& robot, const Scene& probe_scene, Logger& logger) {
  Registry& registry = Registry::instance();
  std::vector<fs::path> extra(plugin_paths.begin(), plugin_paths.end());
  registry.scan(extra);
  registry.find(Kind::kCollision, "fcl");
  registry.find(Kind::kSimulator, "kinematic");
  ConfigNode validator_params = ConfigNode::make_map({"<validator>", 0, 0}, "validation");
  validator_params.set("use_meshes", ConfigNode::make_scalar("true", {}, "use_meshes"));
  RunContext probe(robot, probe_scene, e.seed, logger);
  for (const PipelineSpec& p : e.pipelines) {
    try {
      registry.find(Kind::kPlanner, p.planner);  // PluginError (exit 3) when unknown
      registry.find(Kind::kCollision, p.collision);
      if (!p.controller.empty()) registry.find(Kind::kController, p.controller);
    } catch (const PluginError& ex) {  // name the experiment file and the pipeline entry
      throw PluginError(p.node->mark().str() + ": key '" + p.node->path() + "' (pipeline '" +
                        p.name + "'): " + ex.what());
    }
    auto pl = probe.make_planner(p.planner, p.planner_params);  // parameters checked
    auto cc = probe.make_collision(p.collision, p.collision_params);
    if (!p.controller.empty()) auto ct = probe.make_controller(p.controller, p.controller_params);
  }
  return validator_params;
}

/// A hash of everything that changes a run's result except `runs`.
std::string sweep_fingerprint(const Experiment& e, const std::vector<std::string>& problem_ids) {
  std::ostringstream fp;
  fp << "seed=" << e.seed << ";time_limit_s=" << e.time_limit_s << ";max_exec=" << e.max_execution_s
     << ";res=" << e.validate_resolution_rad << ";tol=" << e.limit_tolerance_rad << ";";
  for (const PipelineSpec& p : e.pipelines)
    fp << "pipeline=" << p.name << "|" << p.planner << "|" << p.planner_params.to_yaml() << "|"
       << p.collision << "|" << p.collision_params.to_yaml() << "|" << p.controller << "|"
       << p.controller_params.to_yaml() << ";";
  for (const std::string& id : problem_ids) fp << "problem=" << id << ";";
  return hex(fnv1a(fp.str()));
}

/// Every (problem, pipeline, run) with its key "pipeline/family/name/run", problem-major.
std::vector<RunItem> all_run_items(const Experiment& e, const std::vector<std::string>& ids) {
  std::vector<RunItem> items;
  for (std::size_t pi = 0; pi < ids.size(); ++pi)
    for (std::size_t li = 0; li < e.pipelines.size(); ++li)
      for (int r = 0; r < e.runs; ++r) {
        RunItem it{pi, li, r, e.pipelines[li].name + "/" + ids[pi] + "/" + std::to_string(r)};
        items.push_back(std::move(it));
      }
  return items;
}

/// Items i with i mod N == I - 1 for shard I/N.
std::vector<RunItem> shard_items(const std::vector<RunItem>& items, std::pair<int, int> shard) {
  std::vector<RunItem> mine;
  for (std::size_t i = 0; i < items.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(shard.second)) == shard.first - 1)
      mine.push_back(items[i]);
  return mine;
}

/// Runs one item after another; the context, validator and checkers live while the problem
/// stays the same.
class SweepRunner {
 public:
  SweepRunner(const Experiment& e, const RobotModel& robot, const SweepProblems& problems,
              const ConfigNode& validator_params, Logger& logger, std::string shard)
      : e_(e),
        robot_(robot),
        problems_(problems),
        validator_params_(validator_params),
        logger_(logger),
        shard_(std::move(shard)),
        planner_limits_((robot.limits().lower().array() - e.limit_tolerance_rad).matrix(),
                        (robot.limits().upper().array() + e.limit_tolerance_rad).matrix(),
                        robot.limits().velocity(), robot.limits().acceleration(),
                        robot.limits().jerk(), robot.limits().effort()) {}

  /// The run's record; nullopt when an interruption cut it short (not a result).
  std::optional<RunRecord> run(const RunItem& it);

 private:
  RunRecord start_record(const RunItem& it) const;

  const Experiment& e_;
  const RobotModel& robot_;
  const SweepProblems& problems_;
  const ConfigNode& validator_params_;
  Logger& logger_;
  const std::string shard_;
  const JointLimits planner_limits_;  ///< position bounds widened by the tolerance
  std::size_t current_problem_ = static_cast<std::size_t>(-1);
  std::optional<RunContext> context_;
  PluginPtr<CollisionChecker> validator_;
  std::map<std::size_t, PluginPtr<CollisionChecker>> checkers_;
};

/// The item's identity, settings and endpoint limit class; results still to be filled in.
RunRecord SweepRunner::start_record(const RunItem& it) const {
  const BenchProblem& prob = problems_.problems[it.problem];
  const PipelineSpec& spec = e_.pipelines[it.pipeline];
  RunRecord row;
  row.run_key = it.key;
  row.pipeline = spec.name;
  row.planner = spec.planner;
  row.collision = spec.collision;
  row.controller = spec.controller;
  row.family = prob.family;
  row.problem = prob.name;
  row.run = it.run;
  row.seed = static_cast<std::int64_t>(e_.seed) + it.run;
  row.time_limit_s = e_.time_limit_s;
  row.shard = shard_;
  row.execution_time_s = std::nan("");
  row.final_error_rad = std::nan("");
  std::string detail;
  const double tol = e_.limit_tolerance_rad;
  const std::string cs = limit_class(prob.start, robot_.limits(), tol, detail);
  const std::string cg = limit_class(prob.goal, robot_.limits(), tol, detail);
  row.endpoint_limits = (cs == "outside" || cg == "outside")     ? "outside"
                        : (cs == "on_limit" || cg == "on_limit") ? "on_limit"
                                                                 : "inside";
  return row;
}

std::optional<RunRecord> SweepRunner::run(const RunItem& it) {
  const BenchProblem& prob = problems_.problems[it.problem];
  const PipelineSpec& spec = e_.pipelines[it.pipeline];
  const JointLimits& limits = robot_.limits();
  if (it.problem != current_problem_) {
    checkers_.clear();
    validator_ = PluginPtr<CollisionChecker>();
    context_.emplace(robot_, prob.scene, e_.seed, logger_);
    validator_ = context_->make_collision("fcl", validator_params_);
    current_problem_ = it.problem;
  }
  auto& checker = checkers_[it.pipeline];
  if (!checker) checker = context_->make_collision(spec.collision, spec.collision_params);

  RunRecord row = start_record(it);
  auto planner = context_->make_planner(spec.planner, spec.planner_params);
  PlanningProblem pp;
  pp.start = prob.start;
  pp.goal = prob.goal;
  pp.checker = checker.get();
  pp.limits = &planner_limits_;
  pp.seed = static_cast<std::uint64_t>(row.seed);
  const std::uint64_t checks_before = checker->checks();
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  try {
    const Termination termination(e_.time_limit_s, &interrupt_flag());
    result = planner->plan(pp, termination);
  } catch (const std::exception& ex) {
    result.status = PlanStatus::kInfeasible;
    result.message = std::string("planner threw: ") + ex.what();
  }
  if (interrupt_flag().load()) return std::nullopt;
  row.planning_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  row.planner_status = to_string(result.status);
  row.collision_checks = static_cast<std::int64_t>(
      result.collision_checks != 0 ? result.collision_checks : checker->checks() - checks_before);
  row.waypoints = static_cast<std::int64_t>(result.path.size());
  row.planner_solved = result.status == PlanStatus::kSolved;
  row.path_length_rad = std::nan("");
  if (row.planner_solved) {
    row.path_length_rad = 0.0;
    for (std::size_t i = 1; i < result.path.size(); ++i)
      row.path_length_rad += (result.path[i] - result.path[i - 1]).norm();
    const Verdict v =
        validate_path(result.path, prob.start, prob.goal, limits, e_.limit_tolerance_rad,
                      *validator_, e_.validate_resolution_rad);
    row.solved = v.ok;
    row.validator_note = v.note;
    if (v.ok && !spec.controller.empty())
      execute(*context_, spec, result.path, limits, e_.max_execution_s, *validator_,
              e_.validate_resolution_rad, row);
  } else {
    row.validator_note = result.message;
  }
  if (interrupt_flag().load()) return std::nullopt;  // the controller run was cut short
  return row;
}

/// A progress bar on a terminal, else one line per run; both with the estimated time left.
void print_progress(bool tty, std::size_t n_done, std::size_t n_items, double eta,
                    const RunItem& it, const RunRecord& row, const std::string& problem_id) {
  if (tty) {
    const int width = 30;
    const int filled = static_cast<int>(width * n_done / std::max<std::size_t>(1, n_items));
    std::cout << "\r[" << std::string(filled, '#') << std::string(width - filled, '-') << "] "
              << n_done << "/" << n_items << " "
              << (100 * n_done / std::max<std::size_t>(1, n_items)) << "% ETA "
              << format_duration(eta) << "  " << row.pipeline << " " << problem_id << "        "
              << std::flush;
  } else {
    std::cout << "[" << n_done << "/" << n_items << "] " << it.key << ": "
              << (row.solved ? "solved" : row.planner_status) << " " << std::setprecision(3)
              << row.planning_time_s << " s"
              << (row.controller.empty() ? "" : ", controller " + row.controller_status) << " (ETA "
              << format_duration(eta) << ")" << std::endl;
  }
}

/// summary.csv and the OMPL logs from the whole database, the closing lines, and the exit code:
/// 130 when interrupted (rerun to resume), else 0.
int finish_sweep(const BenchDb& db, const fs::path& out, const std::string& name,
                 std::size_t finished, std::size_t todo, double wall, bool interrupted) {
  const std::vector<RunRecord> all = db.runs();
  write_summary(all, out / "summary.csv");
  const auto logs = write_ompl_logs(all, out / "ompl_logs", name);
  int solved = 0;
  for (const RunRecord& r : all) solved += r.solved ? 1 : 0;
  std::cout << "sweep: " << finished << " runs in " << std::setprecision(4) << wall << " s";
  if (finished && wall > 0)
    std::cout << " (" << std::setprecision(4) << 60.0 * finished / wall << " runs/min)";
  std::cout << "; database " << all.size() << " runs, " << solved << " solved; " << logs.size()
            << " OMPL logs in " << (out / "ompl_logs").string() << "\n";
  if (interrupted) {
    std::cout << "sweep: interrupted; " << finished << " runs finished in this session are kept ("
              << all.size() << " in the database); rerun the same command to resume ("
              << todo - finished << " left)\n";
    return 130;
  }
  if (finished < todo)
    std::cout << "sweep: stopped after " << finished
              << " runs (--max-runs); rerun the same command "
              << "to resume (" << todo - finished << " left)\n";
  return 0;
}

}  // namespace

int bench_sweep(const SweepArgs& args) {
  if (args.out_dir.empty()) usage_error("--out DIR is required");
  std::optional<std::pair<int, int>> shard;
  if (!args.shard.empty()) shard = parse_shard(args.shard);
  if (args.max_runs < 0) usage_error("--max-runs must be >= 0");

  // The experiment file, every problem set and every plugin: checked before any run.
  const ConfigNode doc = load_yaml_file(args.experiment);
  const Experiment e = parse_experiment(doc);
  const RobotModel robot =
      load_reference_robot(e.urdf, e.srdf, e.limits, {}, e.problem_sets.front());
  const SweepProblems problems = load_sweep_problems(e, robot);
  QuietLogger logger;
  const ConfigNode validator_params =
      check_sweep_plugins(e, args.plugin_paths, robot, problems.problems.front().scene, logger);

  const std::string fingerprint = sweep_fingerprint(e, problems.ids);
  const std::vector<RunItem> all_items = all_run_items(e, problems.ids);
  const std::vector<RunItem> items = shard ? shard_items(all_items, *shard) : all_items;

  fs::create_directories(args.out_dir);
  const fs::path out(args.out_dir);
  BenchDb db(out / "results.db", true, fingerprint);
  db.set_meta("experiment_name", e.name);
  db.set_meta("experiment_file", fs::absolute(args.experiment).string());
  const std::set<std::string> done = db.finished_keys();
  std::vector<RunItem> todo;
  for (const RunItem& it : items)
    if (!done.count(it.key)) todo.push_back(it);
  const std::size_t already = items.size() - todo.size();
  std::cout << "sweep '" << e.name << "': " << problems.problems.size() << " problems x "
            << e.pipelines.size() << " pipelines x " << e.runs << " runs = " << all_items.size()
            << " runs";
  if (shard)
    std::cout << "; shard " << shard->first << "/" << shard->second << ": " << items.size();
  if (already) std::cout << "; " << already << " already finished (resuming)";
  std::cout << "; " << todo.size() << " to run -> " << (out / "results.db").string() << std::endl;

  // ---- runs ----
  SweepRunner runner(
      e, robot, problems, validator_params, logger,
      shard ? std::to_string(shard->first) + "/" + std::to_string(shard->second) : "");
  const bool tty = isatty(STDOUT_FILENO) != 0;
  const InterruptGuard interrupt_guard;
  bool interrupted = false;
  const auto t_start = std::chrono::steady_clock::now();
  std::size_t finished = 0;
  const std::size_t limit = args.max_runs > 0
                                ? std::min(todo.size(), static_cast<std::size_t>(args.max_runs))
                                : todo.size();
  for (std::size_t k = 0; k < limit; ++k) {
    if (interrupt_flag().load()) {
      interrupted = true;
      break;
    }
    const RunItem& it = todo[k];
    const std::optional<RunRecord> row = runner.run(it);
    if (!row) {  // cut short by the interruption: not a result, not recorded
      interrupted = true;
      break;
    }
    db.insert(*row);  // committed: an interruption after this line keeps the run
    ++finished;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const double eta =
        elapsed / static_cast<double>(finished) * static_cast<double>(limit - finished);
    print_progress(tty, already + finished, items.size(), eta, it, *row, problems.ids[it.problem]);
  }
  if (tty && finished) std::cout << "\n";
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  return finish_sweep(db, out, e.name, finished, todo.size(), wall, interrupted);
}

int bench_merge(const MergeArgs& args) {
  if (args.inputs.empty()) usage_error("merge: give at least one input database");
  std::string fingerprint;
  std::vector<std::unique_ptr<BenchDb>> ins;
  for (const std::string& in : args.inputs) {
    if (fs::weakly_canonical(in) == fs::weakly_canonical(args.out_db))
      usage_error("merge: input '" + in + "' is the output");
    ins.push_back(std::make_unique<BenchDb>(in, false, fingerprint));
    if (fingerprint.empty()) fingerprint = ins.back()->fingerprint();
  }
  BenchDb out(args.out_db, true, fingerprint);
  const std::string name = ins.front()->meta("experiment_name");
  out.set_meta("experiment_name", name);
  std::size_t added = 0, duplicates = 0;
  out.begin();  // one transaction: all inputs or nothing
  for (std::size_t i = 0; i < ins.size(); ++i) {
    for (const RunRecord& r : ins[i]->runs()) {
      if (out.insert_if_absent(r))
        ++added;
      else
        ++duplicates;
    }
  }
  out.commit();
  const std::vector<RunRecord> all = out.runs();
  std::cout << "merge: " << added << " runs added from " << ins.size() << " databases ("
            << duplicates << " already present, kept as they were); " << args.out_db << " holds "
            << all.size() << " runs\n";
  if (!args.ompl_logs_dir.empty()) {
    const auto logs = write_ompl_logs(all, args.ompl_logs_dir, name);
    std::cout << "merge: " << logs.size() << " OMPL logs in " << args.ompl_logs_dir << "\n";
  }
  return 0;
}

}  // namespace recede::cli
