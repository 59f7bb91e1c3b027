#include "experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/controller.hpp>
#include <recede/error.hpp>
#include <recede/features.hpp>
#include <recede/mpc/receding_horizon.hpp>
#include <recede/pipeline.hpp>
#include <recede/planner.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/simulator.hpp>

#include "stats.hpp"
#include "quiet_logger.hpp"

namespace recede::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// JSON and CSV numbers here carry 9 significant digits.
std::string json_num(double v) { return json_number(v, 9); }


struct Stage {
  std::string plugin;
  ConfigNode params;
};

Stage read_stage(const ConfigNode& config, const char* key, const char* default_plugin) {
  Stage s{default_plugin, ConfigNode::make_map(config.mark(), std::string(key) + ".params")};
  if (const ConfigNode* n = config.find(key)) {
    n->require_keys_in({"plugin", "params"}, key);
    if (const ConfigNode* p = n->find("plugin")) s.plugin = p->scalar();
    if (const ConfigNode* p = n->find("params")) s.params = *p;
  }
  return s;
}

double param_or(const Stage& s, const char* key, double def) {
  const ConfigNode* n = s.params.is_map() ? s.params.find(key) : nullptr;
  return n != nullptr ? n->as_double() : def;
}

/// --pairs when given, else the config's `key`; both in [1, kMaxPairs].
int pair_count(const ExperimentArgs& args, const ConfigNode& e, const char* key) {
  const std::string range = "[1, " + std::to_string(kMaxPairs) + "]";
  if (args.pairs) {
    if (*args.pairs < 1 || *args.pairs > kMaxPairs)
      throw Error(
          "experiment: --pairs must be in " + range + " (got " + std::to_string(*args.pairs) + ")",
          ExitCode::kUsage);
    return *args.pairs;
  }
  const std::int64_t n = e.at(key).as_int();
  if (n < 1 || n > kMaxPairs) e.at(key).fail(std::string(key) + " must be in " + range);
  return static_cast<int>(n);
}

/// --seed when given, else the config's seed (default 1); both in [0, 2^53].
std::uint64_t experiment_seed(const ExperimentArgs& args, const ConfigNode& config) {
  if (args.seed) {
    if (*args.seed > kMaxSeed)
      throw Error(
          "experiment: --seed must be in [0, 2^53] (got " + std::to_string(*args.seed) + ")",
          ExitCode::kUsage);
    return *args.seed;
  }
  const ConfigNode* v = config.find("seed");
  if (v == nullptr) return 1;
  const std::int64_t seed = v->as_int();
  if (seed < 0 || static_cast<std::uint64_t>(seed) > kMaxSeed)
    v->fail("seed must be in [0, 2^53 = 9007199254740992]");
  return static_cast<std::uint64_t>(seed);
}

/// A real `key` of `e` in [lo, hi] (default `def`).
double real_key(const ConfigNode& e, const char* key, double def, double lo, double hi) {
  const ConfigNode* v = e.find(key);
  if (v == nullptr) return def;
  const double x = v->as_double();
  if (!(x >= lo && x <= hi)) {
    std::ostringstream os;
    os << key << " must be in [" << lo << ", " << hi << "] (got " << v->scalar() << ")";
    v->fail(os.str());
  }
  return x;
}

/// The p2p experiment's settings, read and checked from the config and the command line.
struct P2pSettings {
  int pairs = 0;
  double dt = 1e-3, max_s = 60.0;
  double tol_q = 1e-3, tol_qd = 1e-3, tol_qdd = 1e-2;
  std::uint64_t seed = 1;
};

P2pSettings read_p2p_settings(const ExperimentArgs& args, const ConfigNode& config) {
  P2pSettings s;
  const ConfigNode& e = config.at("experiment");
  e.require_keys_in({"pairs", "control_period_s", "max_duration_s", "tolerance"}, "'experiment'");
  s.pairs = pair_count(args, e, "pairs");
  s.dt = real_key(e, "control_period_s", 1e-3, kMinControlPeriodS, kMaxControlPeriodS);
  s.max_s = real_key(e, "max_duration_s", 60.0, kMinControlPeriodS, kMaxDurationS);
  const double total_steps = s.pairs * std::ceil(s.max_s / s.dt);
  if (total_steps > kMaxExperimentSteps)
    throw ConfigError("pairs x max_duration_s / control_period_s = " + std::to_string(total_steps) +
                          " control steps, above the ceiling of 1e9: fewer pairs, a shorter "
                          "max_duration_s or a longer control_period_s",
                      e.mark(), "experiment.pairs");
  if (const ConfigNode* t = e.find("tolerance")) {
    t->require_keys_in({"position_rad", "velocity_rad_s", "acceleration_rad_s2"},
                       "'experiment.tolerance'");
    if (const ConfigNode* v = t->find("position_rad")) s.tol_q = v->as_double();
    if (const ConfigNode* v = t->find("velocity_rad_s")) s.tol_qd = v->as_double();
    if (const ConfigNode* v = t->find("acceleration_rad_s2")) s.tol_qdd = v->as_double();
  }
  s.seed = experiment_seed(args, config);
  return s;
}

/// The re-solve schedule (to separate solve steps from play-out steps in the timing); mirrors
/// the MPC controllers' parameters recalc_period_s, final_solve_below_s and horizon.
/// The controller's re-solve parameters, to time its re-solve steps apart from the others.
struct ScheduleParams {
  int horizon = 20;
  double final_solve_below_s = 0.05, recalc_period_s = 0.01;
};

/// One start/goal pair's outcome: one trials.csv row.
struct TrialResult {
  bool started = true, ok = false;
  ControlStatus status = ControlStatus::kFailed;
  std::string message;
  double start_time = 0.0;
  double tf = std::nan(""), err_q = std::nan(""), err_qd = std::nan(""), err_qdd = std::nan("");
  double violation = 0.0, lb = std::nan("");
  std::vector<double> solves;  ///< step times of the re-solve steps [s]
  long events = 0;
};

/// The whole experiment's tallies over the trials.
struct P2pTotals {
  std::vector<double> solve_times, step_times, final_times;
  int converged = 0, refused = 0;
  double worst_violation = 0.0;
  long sim_events = 0;
};

/// Drives a started controller on the simulator from the task's start until it stops or max_s;
/// fills the trial's errors, violation, events and solve times.
void play_trial(Controller& controller, Simulator& simulator, const ControlTask& task,
                const JointVector& b, const P2pSettings& s, const ScheduleParams& sched,
                const JointLimits& L, TrialResult& t, std::vector<double>& step_times) {
  const int n = static_cast<int>(b.size());
  const double dt = s.dt;
  t.tf = controller.planned_duration_s().value_or(std::nan(""));
  const long k_final = std::lround(t.tf / dt);
  const mpc::SolveSchedule schedule(k_final, sched.horizon, dt, sched.final_solve_below_s,
                                    sched.recalc_period_s);
  simulator.reset(task.start, 0.0);
  Command cmd = Command::hold(task.start.q);
  const long k_max = std::lround(s.max_s / dt);
  t.status = ControlStatus::kRunning;
  for (long k = 0; k < k_max; ++k) {
    const JointState& x = simulator.state();
    const auto s0 = Clock::now();
    t.status = controller.step(static_cast<double>(k) * dt, x, cmd);
    const double st = std::chrono::duration<double>(Clock::now() - s0).count();
    step_times.push_back(st);
    if (schedule.is_regular_solve_step(k)) t.solves.push_back(st);
    if (t.status != ControlStatus::kRunning) break;
    for (int i = 0; i < n; ++i)
      t.violation = std::max({t.violation, std::abs(cmd.jerk_begin[i]) / L.jerk()[i] - 1.0,
                              std::abs(cmd.jerk_end[i]) / L.jerk()[i] - 1.0});
    simulator.step(cmd, dt);
    t.violation = std::max(t.violation, L.worst_violation(simulator.state()));
  }
  const JointState& xf = simulator.state();
  t.err_q = (xf.q - b).cwiseAbs().maxCoeff();
  t.err_qd = xf.qd.cwiseAbs().maxCoeff();
  t.err_qdd = xf.qdd.cwiseAbs().maxCoeff();
  t.events = static_cast<long>(simulator.events().size());
  t.message = controller.message();
  const std::string key = "lower bound ";
  if (auto pos = t.message.find(key); pos != std::string::npos)
    t.lb = std::atof(t.message.c_str() + pos + key.size());
}

void write_trial_row(std::ostream& csv, int trial, const TrialResult& t, double initial_error) {
  std::string msg = t.message;
  std::replace(msg.begin(), msg.end(), ',', ';');
  std::replace(msg.begin(), msg.end(), '\n', ' ');
  csv << trial << "," << (t.started ? to_string(t.status) : "refused") << "," << (t.ok ? 1 : 0)
      << "," << json_num(t.tf) << "," << json_num(t.lb) << "," << json_num(t.err_q) << ","
      << json_num(t.err_qd) << "," << json_num(t.err_qdd) << "," << json_num(t.violation) << ","
      << t.events << "," << t.solves.size() << "," << json_num(nearest_rank(t.solves, 0.5, 0.0))
      << "," << json_num(nearest_rank(t.solves, 1.0, 0.0)) << "," << json_num(t.start_time) << ","
      << json_num(initial_error) << ",\"" << msg << "\"\n";
}

std::string p2p_summary_json(const ExperimentArgs& args, const P2pSettings& s,
                             const std::string& controller, const std::string& simulator,
                             const P2pTotals& tot, double wall) {
  std::ostringstream js;
  js << "{\n  \"experiment\": \"p2p\",\n  \"config\": " << json_string(args.config)
     << ",\n  \"seed\": " << s.seed << ",\n  \"pairs\": " << s.pairs
     << ",\n  \"converged\": " << tot.converged << ",\n  \"refused\": " << tot.refused
     << ",\n  \"controller\": " << json_string(controller)
     << ",\n  \"simulator\": " << json_string(simulator)
     << ",\n  \"tolerance\": {\"position_rad\": " << json_num(s.tol_q)
     << ", \"velocity_rad_s\": " << json_num(s.tol_qd)
     << ", \"acceleration_rad_s2\": " << json_num(s.tol_qdd)
     << "},\n  \"max_limit_violation\": " << json_num(tot.worst_violation)
     << ",\n  \"simulator_events\": " << tot.sim_events
     << ",\n  \"solve_step_time_s\": {\"count\": " << tot.solve_times.size()
     << ", \"median\": " << json_num(nearest_rank(tot.solve_times, 0.5, 0.0))
     << ", \"p99\": " << json_num(nearest_rank(tot.solve_times, 0.99, 0.0))
     << ", \"max\": " << json_num(nearest_rank(tot.solve_times, 1.0, 0.0))
     << "},\n  \"step_time_s\": {\"count\": " << tot.step_times.size()
     << ", \"median\": " << json_num(nearest_rank(tot.step_times, 0.5, 0.0))
     << ", \"p99\": " << json_num(nearest_rank(tot.step_times, 0.99, 0.0))
     << ", \"max\": " << json_num(nearest_rank(tot.step_times, 1.0, 0.0))
     << "},\n  \"final_time_s\": {\"min\": " << json_num(nearest_rank(tot.final_times, 0.0, 0.0))
     << ", \"median\": " << json_num(nearest_rank(tot.final_times, 0.5, 0.0))
     << ", \"max\": " << json_num(nearest_rank(tot.final_times, 1.0, 0.0))
     << "},\n  \"wall_time_s\": " << json_num(wall)
     << ",\n  \"hardware_threads\": " << std::thread::hardware_concurrency() << "\n}\n";
  return js.str();
}

}  // namespace

int dynamic_experiment(const ExperimentArgs& args);

int experiment(const ExperimentArgs& args) {
  if (args.kind == "dynamic") return dynamic_experiment(args);
  if (args.kind != "p2p")
    throw Error("experiment: unknown kind '" + args.kind + "' (available: p2p, dynamic)");
  const ConfigNode config = load_config(args.config);
  config.require_keys_in(
      {"schema", "name", "seed", "robot", "experiment", "controller", "simulator", "plugin_paths"},
      "experiment config");
  const RobotModel robot = RobotModel::load(read_robot_section(config.at("robot")));
  const JointLimits& L = robot.limits();
  const int n = robot.dof();
  const P2pSettings s = read_p2p_settings(args, config);
  const Stage cs = read_stage(config, "controller", "mpc.point_to_point");
  const Stage ss = read_stage(config, "simulator", "kinematic");

  Registry& registry = Registry::instance();
  std::vector<fs::path> extra;
  if (const ConfigNode* p = config.find("plugin_paths"))
    for (const auto& el : p->elements()) extra.push_back(el.as_path());
  registry.scan(extra);
  const Scene empty_scene;
  QuietLogger logger;
  RunContext context(robot, empty_scene, s.seed, logger);
  auto controller = registry.create<Controller>(Kind::kController, cs.plugin, cs.params, context);
  auto simulator = registry.create<Simulator>(Kind::kSimulator, ss.plugin, ss.params, context);
  const ScheduleParams sched{static_cast<int>(std::lround(param_or(cs, "horizon", 20))),
                             param_or(cs, "final_solve_below_s", 0.05),
                             param_or(cs, "recalc_period_s", 0.01)};

  create_output_folder(args.out_dir);
  PartialFile trials(fs::path(args.out_dir) / "trials.csv");
  trials.stream()
      << "trial,status,converged,final_time_s,lower_bound_s,error_q_rad,error_qd_rad_s,error_qdd_"
         "rad_s2,"
         "max_violation,sim_events,solve_steps,solve_median_s,solve_max_s,start_time_s,"
         "initial_error_rad,message\n";
  std::mt19937_64 rng(s.seed);
  P2pTotals tot;
  const auto t_all = Clock::now();
  for (int trial = 0; trial < s.pairs; ++trial) {
    JointVector a(n), b(n);
    for (int i = 0; i < n; ++i)
      a[i] = std::uniform_real_distribution<double>(L.lower()[i], L.upper()[i])(rng);
    for (int i = 0; i < n; ++i)
      b[i] = std::uniform_real_distribution<double>(L.lower()[i], L.upper()[i])(rng);
    const ControlTask task{JointState::at_rest(a), Path{a, b}, &L, s.dt};
    TrialResult t;
    const auto t0 = Clock::now();
    try {
      controller->start(task);
    } catch (const TaskError& ex) {
      t.started = false;
      t.message = ex.what();
    }
    t.start_time = std::chrono::duration<double>(Clock::now() - t0).count();
    if (t.started)
      play_trial(*controller, *simulator, task, b, s, sched, L, t, tot.step_times);
    else
      ++tot.refused;
    t.ok = t.started && t.status == ControlStatus::kFinished && t.err_q <= s.tol_q &&
           t.err_qd <= s.tol_qd && t.err_qdd <= s.tol_qdd && t.violation <= 1e-9 && t.events == 0;
    tot.converged += t.ok ? 1 : 0;
    tot.worst_violation = std::max(tot.worst_violation, t.violation);
    tot.sim_events += t.events;
    if (t.started) tot.final_times.push_back(t.tf);
    tot.solve_times.insert(tot.solve_times.end(), t.solves.begin(), t.solves.end());
    write_trial_row(trials.stream(), trial, t, (b - a).cwiseAbs().maxCoeff());
    trials.check();
  }
  trials.commit();
  const double wall = std::chrono::duration<double>(Clock::now() - t_all).count();
  const std::string js = p2p_summary_json(args, s, cs.plugin, ss.plugin, tot, wall);
  write_file_atomic(fs::path(args.out_dir) / "summary.json", js);
  std::cout << js;
  std::cout << "results in " << args.out_dir << "/ (trials.csv, summary.json)\n";
  const bool all = tot.converged == s.pairs && tot.worst_violation <= 1e-9 && tot.sim_events == 0;
  if (!all) std::cout << "FAILED: " << tot.converged << " of " << s.pairs << " converged\n";
  return all ? 0 : static_cast<int>(ExitCode::kTaskFailed);
}

}  // namespace recede::cli

namespace recede::cli {
namespace {

std::pair<double, double> range_of(const ConfigNode& e, const char* key, double lo, double hi,
                                   double max) {
  const ConfigNode* v = e.find(key);
  if (v == nullptr) return {lo, hi};
  const std::vector<double> r = v->as_double_vector();
  if (r.size() != 2 || !(r[0] <= r[1]) || !(r[0] > 0) || !(r[1] <= max))
    v->fail("expected [min, max] with 0 < min <= max <= " + std::to_string(max));
  return {r[0], r[1]};
}

std::string vec_yaml(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(6);
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

/// The dynamic experiment's settings, read and checked from the config and the command line.
struct DynamicSettings {
  int runs = 0;
  std::vector<fs::path> maps;
  std::pair<double, double> boxes{1, 3}, size, speed;
  Eigen::Vector3d lo, hi;  ///< the region the boxes move in [m]
  double clearance = 0.05;
  std::uint64_t seed = 1;
};

DynamicSettings read_dynamic_settings(const ExperimentArgs& args, const ConfigNode& config) {
  DynamicSettings s;
  const ConfigNode& e = config.at("experiment");
  e.require_keys_in({"runs", "maps", "boxes", "box_size_m", "speed_m_s", "region_min_m",
                     "region_max_m", "start_goal_clearance_m"},
                    "'experiment'");
  s.runs = pair_count(args, e, "runs");
  for (const auto& m : e.at("maps").elements()) {
    s.maps.push_back(m.as_path());
    if (!fs::exists(s.maps.back()))
      m.fail("map config '" + s.maps.back().string() + "' does not exist");
  }
  if (s.maps.empty()) e.at("maps").fail("needs at least one map config");
  if (const ConfigNode* b = e.find("boxes")) {
    const auto v = b->as_double_vector();
    if (v.size() != 2 || v[0] < 1 || v[1] < v[0] || v[1] > 100)
      b->fail("expected [min, max] boxes, 1 <= min <= max <= 100");
    s.boxes = {v[0], v[1]};
  }
  s.size = range_of(e, "box_size_m", 0.08, 0.15, kMaxObstacleExtentM);
  s.speed = range_of(e, "speed_m_s", 0.1, 0.3, kMaxObstacleSpeedMS);
  const auto vec = [&](const char* key, Eigen::Vector3d def) {
    if (const ConfigNode* v = e.find(key)) {
      const auto x = v->as_double_vector();
      if (x.size() != 3) v->fail("expected [x, y, z]");
      for (const double c : x)
        if (std::abs(c) > kMaxObstaclePositionM) v->fail("coordinates must be within +-1e4 m");
      return Eigen::Vector3d(x[0], x[1], x[2]);
    }
    return def;
  };
  s.lo = vec("region_min_m", {0.1, -0.7, 0.05});
  s.hi = vec("region_max_m", {0.8, 0.7, 0.9});
  s.clearance =
      e.find("start_goal_clearance_m") ? e.at("start_goal_clearance_m").as_double() : 0.05;
  s.seed = experiment_seed(args, config);
  return s;
}

/// Appends a random number (the configured range) of moving boxes to `obstacles`; a box whose
/// motion comes within the clearance of the arm at `q_start` or `q_goal` is redrawn (200 attempts).
/// Returns the number of boxes drawn.
int add_moving_boxes(const DynamicSettings& s, const RobotModel& robot, const JointVector& q_start,
                     const JointVector& q_goal, int run_index, std::mt19937_64& rng,
                     ConfigNode& obstacles) {
  std::uniform_int_distribution<int> nb(static_cast<int>(s.boxes.first),
                                        static_cast<int>(s.boxes.second));
  const int count = nb(rng);
  std::uniform_real_distribution<double> u01(0, 1);
  auto in_region = [&] {
    return Eigen::Vector3d(s.lo.x() + u01(rng) * (s.hi.x() - s.lo.x()),
                           s.lo.y() + u01(rng) * (s.hi.y() - s.lo.y()),
                           s.lo.z() + u01(rng) * (s.hi.z() - s.lo.z()));
  };
  for (int b = 0; b < count; ++b) {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const double side = s.size.first + u01(rng) * (s.size.second - s.size.first);
      const double v = s.speed.first + u01(rng) * (s.speed.second - s.speed.first);
      const Eigen::Vector3d p0 = in_region(), p1 = in_region();
      const double period = 2 * (p1 - p0).norm() / v;
      if (!(period > 0.5)) continue;
      std::ostringstream y;
      y << "- {name: mover" << b << ", type: box, size: [" << side << ", " << side << ", " << side
        << "], cyclic: true, waypoints: [{t_s: 0, position: " << vec_yaml(p0)
        << "}, {t_s: " << period / 2 << ", position: " << vec_yaml(p1) << "}, {t_s: " << period
        << ", position: " << vec_yaml(p0) << "}]}\n";
      const ConfigNode node =
          parse_yaml(y.str(), "dynamic_random run " + std::to_string(run_index));
      const std::vector<Obstacle> box = parse_obstacles(node);
      ConfigNode fcl_params = ConfigNode::make_map({}, "");
      fcl_params.set("padding_m", ConfigNode::make_scalar(std::to_string(s.clearance), {}, ""));
      const Scene scene(box);
      QuietLogger logger;
      RunContext ctx(robot, scene, 1, logger);
      auto checker =
          Registry::instance().create<CollisionChecker>(Kind::kCollision, "fcl", fcl_params, ctx);
      MovingObstacles& mover = require_feature<MovingObstacles>(*checker, "collision plugin 'fcl'");
      bool hits = false;
      for (double t = 0; t <= period && !hits; t += 0.02) {
        mover.set_obstacle_poses(scene.poses_at(t));
        hits = checker->in_collision(q_start) || checker->in_collision(q_goal);
      }
      if (hits) continue;
      obstacles.push_back(node.elements().front());
      break;
    }
  }
  return count;
}

/// Run i's pipeline config: map i (round robin) with the experiment's pipeline keys and random
/// moving boxes added to the map's scene; `box_count` is the number of boxes drawn.
ConfigNode dynamic_run_config(const DynamicSettings& s, const ConfigNode& config, int i,
                              std::mt19937_64& rng, int& box_count) {
  const fs::path map = s.maps[static_cast<std::size_t>(i) % s.maps.size()];
  ConfigNode run = load_config(map);
  for (const auto& [key, value] : config.at("pipeline").items()) run.set(key, value);
  const fs::path scene_file = run.at("scene").at("params").at("file").as_path();
  ConfigNode obstacles = load_yaml_file(scene_file).at("obstacles");
  // Robot + start/goal of this map, for the box filter.
  const RobotModel robot = RobotModel::load(read_robot_section(run.at("robot")));
  JointVector q_start(robot.dof()), q_goal(robot.dof());
  const auto st = run.at("task").at("start").as_double_vector();
  const auto gl = run.at("task").at("goal").as_double_vector();
  for (int j = 0; j < robot.dof(); ++j)
    q_start[j] = st[static_cast<std::size_t>(j)], q_goal[j] = gl[static_cast<std::size_t>(j)];
  box_count = add_moving_boxes(s, robot, q_start, q_goal, i, rng, obstacles);
  ConfigNode scene = ConfigNode::make_map({}, "scene");
  scene.set("obstacles", obstacles);
  run.set("scene", scene);
  return run;
}

/// The tallies over the dynamic runs.
struct DynamicTotals {
  std::vector<double> replan_times, clearances, times_to_goal;
  int ok = 0, collisions = 0, safe_stops = 0, total_replans = 0;
};

/// One finished run's metrics: counted in `tot`, one runs.csv row, one progress line.
void record_dynamic_run(const RunOutcome& o, int i, const std::string& name,
                        const std::string& map_name, int count, PartialFile& runs_csv,
                        DynamicTotals& tot) {
  std::ostream& csv = runs_csv.stream();
  const nlohmann::json m = nlohmann::json::parse(o.metrics_json);
  const nlohmann::json on = m.value("online", nlohmann::json::object());
  // A run that never executed (start/goal in collision) has no validation: not a collision.
  const bool validated = m.contains("validation");
  const bool coll_free = !validated || m.value("collision_free", false);
  const bool safe = on.value("safe_stop", false);
  tot.ok += o.success ? 1 : 0;
  tot.collisions += coll_free ? 0 : 1;
  tot.safe_stops += safe ? 1 : 0;
  tot.total_replans += on.value("replans", 0);
  for (const auto& ev : on.value("events", nlohmann::json::array()))
    if (ev.value("kind", "") == "replan") tot.replan_times.push_back(ev.value("duration_s", 0.0));
  if (m["min_clearance_m"].is_number())
    tot.clearances.push_back(m["min_clearance_m"].get<double>());
  if (o.success) tot.times_to_goal.push_back(m.value("execution_time_s", 0.0));
  auto num = [](const nlohmann::json& j) {
    return j.is_number() ? json_num(j.get<double>()) : std::string();
  };
  std::string msg = o.message;
  std::replace(msg.begin(), msg.end(), '"', '\'');
  csv << i << "," << map_name << "," << count << "," << (o.success ? 1 : 0) << ","
      << (coll_free ? 1 : 0) << "," << num(m["min_clearance_m"]) << "," << on.value("replans", 0)
      << "," << on.value("blocked", 0) << ","
      << num(on.value("replan_time_median_s", nlohmann::json())) << ","
      << num(on.value("replan_time_p99_s", nlohmann::json())) << "," << (safe ? 1 : 0) << ","
      << (o.success ? json_num(m.value("execution_time_s", 0.0)) : "") << ","
      << num(m["planning_time_s"]) << ",\"" << msg << "\"\n";
  runs_csv.check();
  std::cout << name << " " << map_name << " boxes=" << count << " "
            << (o.success ? "success" : "FAILED") << (coll_free ? "" : " COLLISION")
            << (safe ? " safe-stop" : "") << " replans=" << on.value("replans", 0) << "\n"
            << std::flush;
}

std::string dynamic_summary_json(const ExperimentArgs& args, const DynamicSettings& s,
                                 const DynamicTotals& tot) {
  std::ostringstream js;
  js << "{\n  \"experiment\": \"dynamic\",\n  \"config\": " << json_string(args.config)
     << ",\n  \"seed\": " << s.seed << ",\n  \"runs\": " << s.runs << ",\n  \"success\": " << tot.ok
     << ",\n  \"collisions\": " << tot.collisions << ",\n  \"safe_stops\": " << tot.safe_stops
     << ",\n  \"replans\": " << tot.total_replans
     << ",\n  \"replan_time_median_s\": " << json_num(nearest_rank(tot.replan_times, 0.5, 0.0))
     << ",\n  \"replan_time_p99_s\": " << json_num(nearest_rank(tot.replan_times, 0.99, 0.0))
     << ",\n  \"min_clearance_m\": "
     << json_num(tot.clearances.empty()
                     ? 0.0
                     : *std::min_element(tot.clearances.begin(), tot.clearances.end()))
     << ",\n  \"time_to_goal_median_s\": " << json_num(nearest_rank(tot.times_to_goal, 0.5, 0.0))
     << "\n}\n";
  return js.str();
}

}  // namespace

// `recede experiment dynamic configs/experiments/dynamic_random.yaml --out DIR` (moving-obstacle
// scenario (d)): seeded random scenarios with 1-3 boxes moving back and forth around the paper's
// maps. Boxes whose motion would touch the arm parked at the start or the goal are redrawn
// (nothing can avoid a box that rams a robot at rest). Writes runs.csv, summary.json and every
// run's folder.
int dynamic_experiment(const ExperimentArgs& args) {
  const ConfigNode config = load_config(args.config);
  config.require_keys_in({"schema", "name", "seed", "experiment", "pipeline"}, "experiment config");
  const DynamicSettings s = read_dynamic_settings(args, config);
  Registry::instance().scan({});
  const fs::path out = args.out_dir;
  create_output_folder(out);
  PartialFile runs_csv(out / "runs.csv");
  std::ostream& csv = runs_csv.stream();
  csv << "run,map,boxes,success,collision_free,min_clearance_m,replans,blocked,"
         "replan_time_median_s,replan_time_p99_s,safe_stop,time_to_goal_s,planning_time_s,"
         "message\n";
  std::mt19937_64 rng(s.seed);
  DynamicTotals tot;
  for (int i = 0; i < s.runs; ++i) {
    const std::string map_name =
        s.maps[static_cast<std::size_t>(i) % s.maps.size()].stem().string();
    int count = 0;
    const ConfigNode run = dynamic_run_config(s, config, i, rng, count);
    RunOptions ro2;
    char name[32];
    std::snprintf(name, sizeof name, "run_%03d", i);
    ro2.out_dir = out / name;
    ro2.seed = s.seed + static_cast<std::uint64_t>(i);
    ro2.quiet = true;
    write_file_atomic(out / (std::string(name) + ".yaml"), run.to_yaml());
    RunOutcome o;
    try {
      o = run_pipeline(run, ro2);
    } catch (const Error& err) {
      csv << i << "," << map_name << "," << count << ",0,0,,,,,,,,,\"error: " << err.what()
          << "\"\n";
      continue;
    }
    record_dynamic_run(o, i, name, map_name, count, runs_csv, tot);
  }
  runs_csv.commit();
  write_file_atomic(out / "summary.json", dynamic_summary_json(args, s, tot));
  std::cout << "dynamic: " << tot.ok << "/" << s.runs << " reached the goal, " << tot.collisions
            << " with a collision, " << tot.safe_stops << " safe stops, " << tot.total_replans
            << " replans (median " << nearest_rank(tot.replan_times, 0.5, 0.0) << " s)\n";
  return tot.collisions == 0 ? 0 : 4;
}

}  // namespace recede::cli
