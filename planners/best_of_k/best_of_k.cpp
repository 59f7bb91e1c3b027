// planner: best_of_k — runs an inner planner K times with different seeds, in parallel threads
// (each run with its own planner instance from Context::make_planner and its own clone of the
// problem's checker), scores every solved path with a controller's PathCost feature (or, without
// one, by joint-space path length) and returns the cheapest. Deterministic when the inner
// planner is: candidate i always gets seed mix(problem.seed, seed + i), ties go to the lowest i.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/controller.hpp>
#include <recede/param_binding.hpp>
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>
#include <recede/registry.hpp>

#include "path_tools.hpp"

namespace recede::planners {
namespace {

struct BestOfKOptions {
  std::string inner = "rrt";
  ConfigNode inner_params;
  int k = 4;
  int threads = 0;
  std::string scorer;
  ConfigNode scorer_params;
  double control_period_s = 1e-3;
  std::uint64_t seed = 0;
};

class BestOfK final : public Planner {
 public:
  BestOfK(BestOfKOptions o, Context& context, PluginPtr<Controller> scorer)
      : o_(std::move(o)),
        context_(context),
        scorer_(std::move(scorer)),
        scorer_cost_(scorer_ ? feature<PathCost>(*scorer_) : nullptr) {}

  PlanResult plan(const PlanningProblem& problem, const Termination& term) override {
    if (problem.checker == nullptr || problem.limits == nullptr)
      throw std::invalid_argument("best_of_k: the problem needs a checker and limits");
    const int k = o_.k;
    // Everything that touches the context or the shared checker happens on this thread.
    std::vector<PluginPtr<Planner>> planners;
    std::vector<std::unique_ptr<CollisionChecker>> checkers;
    std::vector<PlanningProblem> problems;
    for (int i = 0; i < k; ++i) {
      planners.push_back(context_.make_planner(o_.inner, o_.inner_params));
      checkers.push_back(problem.checker->clone());
      PlanningProblem p = problem;
      p.checker = checkers.back().get();
      p.seed = mix_seed(problem.seed, o_.seed + static_cast<std::uint64_t>(i));
      problems.push_back(std::move(p));
    }
    std::vector<PlanResult> results(static_cast<std::size_t>(k));
    std::vector<double> times(static_cast<std::size_t>(k), 0.0);
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(k));
    std::atomic<int> next{0};
    auto worker = [&] {
      for (int i = next.fetch_add(1); i < k; i = next.fetch_add(1)) {
        const auto ui = static_cast<std::size_t>(i);
        const double t0 = term.elapsed_s();
        try {
          results[ui] = planners[ui]->plan(problems[ui], term);
        } catch (...) {
          errors[ui] = std::current_exception();
        }
        times[ui] = term.elapsed_s() - t0;
      }
    };
    int threads =
        o_.threads > 0 ? o_.threads : static_cast<int>(std::thread::hardware_concurrency());
    threads = std::clamp(threads, 1, k);
    {
      std::vector<std::jthread> pool;
      for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
      worker();
    }  // joined
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);  // misuse inside the inner planner

    PlanResult best;
    best.status = PlanStatus::kInfeasible;
    int best_i = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    int solved = 0, fallbacks = 0;
    std::uint64_t checks = 0;
    for (int i = 0; i < k; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      PlanResult& r = results[ui];
      checks += r.collision_checks;
      const std::string key = "candidate_" + std::to_string(i) + "_";
      best.stats[key + "time_s"] = times[ui];
      best.stats[key + "status"] = static_cast<double>(r.status);
      if (r.status != PlanStatus::kSolved) continue;
      ++solved;
      const double length = path_length(r.path);
      std::optional<double> cost;
      if (scorer_cost_ != nullptr) {
        ControlTask task;
        task.start = JointState::at_rest(r.path.front());
        task.path = r.path;
        task.limits = problem.limits;
        task.control_period_s = o_.control_period_s;
        try {
          cost = scorer_cost_->path_cost(task);
        } catch (const std::exception& e) {
          context_.logger().warn("best_of_k: scorer '" + o_.scorer + "' failed on candidate " +
                                 std::to_string(i) + ": " + e.what());
          cost.reset();
        }
        if (cost && !std::isfinite(*cost)) cost.reset();
      }
      if (!cost) {
        cost = length;
        ++fallbacks;
        best.stats[key + "cost_is_path_length"] = 1.0;
      }
      best.stats[key + "cost"] = *cost;
      best.stats[key + "path_length_rad"] = length;
      if (*cost < best_cost) {
        best_cost = *cost;
        best_i = i;
      }
    }
    best.stats["solved_candidates"] = solved;
    best.stats["scorer_fallbacks"] = fallbacks;
    best.stats["scorer_is_path_length"] = scorer_ ? 0.0 : 1.0;
    best.collision_checks = checks;
    if (best_i >= 0) {
      PlanResult& r = results[static_cast<std::size_t>(best_i)];
      best.status = PlanStatus::kSolved;
      best.path = std::move(r.path);
      best.stats["best_candidate"] = best_i;
      best.stats["best_cost"] = best_cost;
      best.message =
          "best of " + std::to_string(k) + " '" + o_.inner + "' runs: candidate " +
          std::to_string(best_i) + " (" + std::to_string(solved) + " solved), cost by " +
          (scorer_ && fallbacks == 0
               ? "'" + o_.scorer + "'"
               : "path length" + std::string(scorer_ ? " for " + std::to_string(fallbacks) +
                                                           " (scorer gave none)"
                                                     : ""));
    } else {
      // No candidate solved: report the most specific common status.
      bool all_start = true, all_goal = true, any_timeout = false;
      for (const auto& r : results) {
        all_start = all_start && r.status == PlanStatus::kInvalidStart;
        all_goal = all_goal && r.status == PlanStatus::kInvalidGoal;
        any_timeout = any_timeout || r.status == PlanStatus::kTimeout;
      }
      best.status = all_start     ? PlanStatus::kInvalidStart
                    : all_goal    ? PlanStatus::kInvalidGoal
                    : any_timeout ? PlanStatus::kTimeout
                                  : PlanStatus::kInfeasible;
      best.message =
          "no candidate of " + std::to_string(k) + " solved; first: " + results.front().message;
    }
    best.planning_time_s = term.elapsed_s();
    return best;
  }

 private:
  BestOfKOptions o_;
  Context& context_;
  PluginPtr<Controller> scorer_;
  PathCost* scorer_cost_;  // scorer_'s feature; null: candidates are scored by path length
};

ParamBinding<BestOfKOptions> binding() {
  using O = BestOfKOptions;
  return ParamBinding<O>()
      .string("inner", &O::inner, "the planner plugin run K times (any planner name)")
      .node("inner_params", &O::inner_params,
            "parameters of the inner planner (validated against its schema)")
      .integer("k", &O::k, 1, 1000, "number of runs (candidates), each with its own seed")
      .integer("threads", &O::threads, 0, 256,
               "parallel runs (0 = the number of hardware threads, at most k)")
      .string("scorer", &O::scorer,
              "controller plugin whose path_cost scores candidates; \"\" = joint-space path "
              "length (the default until mpc.tracking is the standard scorer)")
      .node("scorer_params", &O::scorer_params, "parameters of the scorer controller")
      .real("control_period_s", &O::control_period_s, "s", 1e-6, 1.0,
            "control period passed to the scorer's task")
      .integer("seed", &O::seed, 0, 9007199254740992.0,
               "offset: candidate i plans with seed mix(problem seed, seed + i)");
}

ParamSchema schema() { return binding().schema(); }

std::unique_ptr<PluginObject> create(const Params& p, Context& context) {
  BestOfKOptions o = binding().bind(p);
  if (o.inner == "best_of_k") p.fail("inner", "best_of_k cannot nest itself");
  // Unknown names are the registry's PluginError (it lists what is available); bad inner
  // parameters are ConfigErrors here, at load time, not at the first plan().
  Registry::instance().find(Kind::kPlanner, o.inner);
  (void)context.make_planner(o.inner, o.inner_params);
  PluginPtr<Controller> scorer;
  if (!o.scorer.empty()) {
    Registry::instance().find(Kind::kController, o.scorer);
    scorer = context.make_controller(o.scorer, o.scorer_params);
  }
  return std::make_unique<BestOfK>(std::move(o), context, std::move(scorer));
}

}  // namespace
}  // namespace recede::planners

RECEDE_PLUGIN(best_of_k, (recede::PluginInfo{
                             .kind = recede::Kind::kPlanner,
                             .name = "best_of_k",
                             .version = "1.0.0",
                             .description = "K seeded runs of an inner planner in parallel, "
                                            "cheapest by a controller's path_cost",
                             .properties = recede::Property::kThreads | recede::Property::kSeeded |
                                           recede::Property::kProbabilisticallyComplete,
                             .schema = &recede::planners::schema,
                             .create = &recede::planners::create}))
