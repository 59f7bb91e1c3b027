// planner: ompl.<Name> — every OMPL 1.5 geometric planner that works on a real-vector space, one
// descriptor each, all from the list in RECEDE_OMPL_PLANNERS. Parameters come from OMPL's own
// ParamSet (read from a planner built on a dummy 7-D space), plus common ones. Validity and motion
// checks go to the recede collision backend (a clone per OMPL worker thread).
//
// Global OMPL state (documented in docs/planners.md): ompl::RNG::setSeed seeds the generator of
// every RNG created afterwards, process-wide; plan() holds one plugin-wide mutex while it reseeds,
// builds the space, planner and simplifier (so their RNGs get deterministic seeds even when
// best_of_k plans in parallel), then releases it for solve(). State samplers (created lazily in
// solve) are reseeded from the plan's own seed. ompl::msg::setLogLevel is process-wide too.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/cforest/CForest.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/est/ProjEST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/pdst/PDST.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/prm/SPARS.h>
#include <ompl/geometric/planners/prm/SPARStwo.h>
#include <ompl/geometric/planners/rlrt/BiRLRT.h>
#include <ompl/geometric/planners/rlrt/RLRT.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/LBTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTsharp.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/SORRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/rrt/pRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/sbl/pSBL.h>
#include <ompl/geometric/planners/sst/SST.h>
#include <ompl/geometric/planners/stride/STRIDE.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>
#include <ompl/util/RandomNumbers.h>

#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

#include "path_tools.hpp"

// X(Name, capabilities): the exported planners (ompl::geometric::Name, plugin "ompl.Name").
#define RECEDE_OMPL_PLANNERS(X)                   \
  X(RRT, "seeded")                                \
  X(RRTConnect, "seeded")                         \
  X(RRTstar, "seeded,optimizing,anytime")         \
  X(InformedRRTstar, "seeded,optimizing,anytime") \
  X(SORRTstar, "seeded,optimizing,anytime")       \
  X(RRTsharp, "seeded,optimizing,anytime")        \
  X(RRTXstatic, "seeded,optimizing,anytime")      \
  X(LazyRRT, "seeded")                            \
  X(LBTRRT, "seeded,optimizing,anytime")          \
  X(TRRT, "seeded")                               \
  X(BiTRRT, "seeded")                             \
  X(pRRT, "threads")                              \
  X(BITstar, "seeded,optimizing,anytime")         \
  X(ABITstar, "seeded,optimizing,anytime")        \
  X(AITstar, "seeded,optimizing,anytime")         \
  X(PRM, "seeded")                                \
  X(PRMstar, "seeded,optimizing,anytime")         \
  X(LazyPRM, "seeded")                            \
  X(LazyPRMstar, "seeded,optimizing,anytime")     \
  X(SPARS, "seeded")                              \
  X(SPARStwo, "seeded")                           \
  X(KPIECE1, "seeded")                            \
  X(BKPIECE1, "seeded")                           \
  X(LBKPIECE1, "seeded")                          \
  X(EST, "seeded")                                \
  X(BiEST, "seeded")                              \
  X(ProjEST, "seeded")                            \
  X(SBL, "seeded")                                \
  X(pSBL, "threads")                              \
  X(STRIDE, "seeded")                             \
  X(PDST, "seeded")                               \
  X(FMT, "seeded,optimizing")                     \
  X(BFMT, "seeded,optimizing")                    \
  X(SST, "seeded,optimizing,anytime")             \
  X(RLRT, "seeded")                               \
  X(BiRLRT, "seeded")                             \
  X(CForest, "threads,optimizing,anytime")

namespace recede::planners {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

using Allocator = ob::PlannerPtr (*)(const ob::SpaceInformationPtr&);

/// Serialises OMPL's process-wide seeding with the construction of the objects that draw seeds.
std::mutex& ompl_global_mutex() {
  static std::mutex m;
  return m;
}

/// Runs f with OMPL's console output off (setSeed complains once generation has started; some
/// getters warn about deprecated options).
template <class F>
void quietly(F&& f) {
  ompl::msg::noOutputHandler();
  try {
    f();
  } catch (...) {
    ompl::msg::restorePreviousOutputHandler();
    throw;
  }
  ompl::msg::restorePreviousOutputHandler();
}

/// One checker per thread: the planning thread uses the problem's checker, other threads (OMPL
/// workers) get clones made on first use.
class CheckerPool {
 public:
  explicit CheckerPool(CollisionChecker& main)
      : main_(main), main_thread_(std::this_thread::get_id()) {}
  CollisionChecker& get() const {
    const auto id = std::this_thread::get_id();
    if (id == main_thread_) return main_;
    std::lock_guard<std::mutex> lock(mutex_);
    auto& c = clones_[id];
    if (!c) c = main_.clone();
    return *c;
  }
  std::uint64_t clone_checks() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::uint64_t n = 0;
    for (const auto& [id, c] : clones_) n += c->checks();
    return n;
  }
  std::size_t clones() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return clones_.size();
  }

 private:
  CollisionChecker& main_;
  std::thread::id main_thread_;
  mutable std::mutex mutex_;
  mutable std::map<std::thread::id, std::unique_ptr<CollisionChecker>> clones_;
};

JointVector to_joint(const ob::State* s, int dof) {
  const auto* rv = s->as<ob::RealVectorStateSpace::StateType>();
  JointVector q(dof);
  for (int i = 0; i < dof; ++i) q[i] = rv->values[i];
  return q;
}

void from_joint(const JointVector& q, ob::State* s) {
  auto* rv = s->as<ob::RealVectorStateSpace::StateType>();
  for (int i = 0; i < q.size(); ++i) rv->values[i] = q[i];
}

class Validity final : public ob::StateValidityChecker {
 public:
  Validity(const ob::SpaceInformationPtr& si, const CheckerPool* pool, int dof)
      : ob::StateValidityChecker(si), pool_(pool), dof_(dof) {}
  bool isValid(const ob::State* s) const override {
    if (pool_ == nullptr) return true;  // dummy space for the schema
    return !pool_->get().in_collision(to_joint(s, dof_));
  }

 private:
  const CheckerPool* pool_;
  int dof_;
};

class Motion final : public ob::MotionValidator {
 public:
  Motion(const ob::SpaceInformationPtr& si, const CheckerPool* pool, int dof, double resolution_rad)
      : ob::MotionValidator(si), pool_(pool), dof_(dof), resolution_rad_(resolution_rad) {}
  /// For the simplifier after solve() (not while planning threads run).
  void set_resolution(double resolution_rad) { resolution_rad_ = resolution_rad; }
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (pool_ == nullptr) return true;
    const bool ok =
        pool_->get().motion_valid(to_joint(s1, dof_), to_joint(s2, dof_), resolution_rad_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  /// Walks s1 -> s2 in order at resolution_rad; on a collision reports the last valid fraction
  /// (and state, when asked).
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const JointVector a = to_joint(s1, dof_), b = to_joint(s2, dof_);
    CollisionChecker* c = pool_ != nullptr ? &pool_->get() : nullptr;
    const double span = (b - a).cwiseAbs().maxCoeff();
    const long n = std::max(1L, static_cast<long>(std::ceil(span / resolution_rad_)));
    for (long i = 1; i <= n && c != nullptr; ++i) {
      const double t = static_cast<double>(i) / static_cast<double>(n);
      if (c->in_collision(a + t * (b - a))) {
        const double t_ok = static_cast<double>(i - 1) / static_cast<double>(n);
        last_valid.second = t_ok;
        if (last_valid.first != nullptr)
          si_->getStateSpace()->interpolate(s1, s2, t_ok, last_valid.first);
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  const CheckerPool* pool_;
  int dof_;
  double resolution_rad_;
};

/// Uniform sampler whose generator is seeded from the plan (not from OMPL's global seed).
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

std::uint32_t seed32(std::uint64_t s) { return static_cast<std::uint32_t>(s % 0xFFFFFFFEULL) + 1U; }

// ------------------------------------------------------------------ parameters from OMPL

struct OmplParam {
  std::string recede_name;
  std::string ompl_name;
  ParamType type = ParamType::kReal;
};

const std::vector<std::string> kCommonNames = {"simplify",
                                               "resolution_rad",
                                               "seed",
                                               "stop_at_first_solution",
                                               "goal_tolerance_rad",
                                               "shortcut_iterations",
                                               "final_check_resolution_rad",
                                               "ompl_log_level",
                                               "simplify_time_s"};

bool looks_real(const std::string& s) {
  return s.find_first_of(".eE") != std::string::npos || s.find("inf") != std::string::npos ||
         s.find("nan") != std::string::npos;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep)) out.push_back(part);
  return out;
}

/// The dummy 7-D space the schema reads parameters from.
ob::SpaceInformationPtr dummy_space() {
  auto space = std::make_shared<ob::RealVectorStateSpace>(7);
  space->setBounds(-M_PI, M_PI);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<Validity>(si, nullptr, 7));
  si->setMotionValidator(std::make_shared<Motion>(si, nullptr, 7, 0.01));
  si->setup();
  return si;
}

/// OMPL's ParamSet of a planner on the dummy space, as recede specs (plus the name mapping).
void ompl_params(Allocator alloc, std::vector<ParamSpec>* specs, std::vector<OmplParam>* names) {
  std::lock_guard<std::mutex> lock(ompl_global_mutex());
  quietly([&] {
    ob::PlannerPtr planner = alloc(dummy_space());
    for (const auto& [name, param] : planner->params().getParams()) {
      const std::string value = param->getValue();
      const std::string range = param->getRangeSuggestion();
      OmplParam op{name, name, ParamType::kReal};
      if (std::find(kCommonNames.begin(), kCommonNames.end(), name) != kCommonNames.end())
        op.recede_name = "ompl_" + name;
      ParamSpec spec;
      spec.name = op.recede_name;
      spec.doc = "OMPL " + planner->getName() + " parameter '" + name + "' (default = OMPL's" +
                 (range.empty() ? "" : "; range suggestion " + range) + ")";
      if (range == "0,1" || value == "true" || value == "false") {
        op.type = ParamType::kBool;
        spec.default_value = (value == "1" || value == "true") ? "true" : "false";
      } else {
        bool numeric = true;
        double v = 0.0;
        try {
          std::size_t used = 0;
          v = std::stod(value, &used);
          numeric = used == value.size();
        } catch (const std::exception&) {
          numeric = false;
        }
        if (!numeric || !std::isfinite(v)) {  // e.g. TRRT cost_threshold = inf: passed as text
          op.type = ParamType::kString;
          spec.default_value = value;
        } else {
          op.type = (looks_real(value) || looks_real(range)) ? ParamType::kReal : ParamType::kInt;
          spec.default_value = value;
          const std::vector<std::string> parts = split(range, ':');
          if (parts.size() >= 2) {
            try {
              spec.min = std::min(std::stod(parts.front()), v);
              spec.max = std::max(std::stod(parts.back()), v);
            } catch (const std::exception&) {
              spec.min = -std::numeric_limits<double>::infinity();
              spec.max = std::numeric_limits<double>::infinity();
            }
          }
        }
      }
      spec.type = op.type;
      if (specs != nullptr) specs->push_back(std::move(spec));
      if (names != nullptr) names->push_back(std::move(op));
    }
  });
}

ParamSchema make_schema(Allocator alloc) {
  ParamSchema s;
  s.real("resolution_rad", 0.005, "rad", 1e-5, 0.1,
         "motion-check resolution: largest per-joint step between checked samples");
  s.boolean("simplify", true, "simplify the solution with OMPL's PathSimplifier");
  s.real("simplify_time_s", 1.0, "s", 0.0, 3600.0,
         "time budget for the PathSimplifier (also bounded by the planning time left)");
  s.integer(
      "seed", 0, 0, 9007199254740992.0,
      "offset mixed with the problem's seed; seeds OMPL's global RNG before the planner is built");
  s.boolean("stop_at_first_solution", false,
            "stop anytime/optimizing planners at their first exact solution (else they use the "
            "whole time limit)");
  s.real("goal_tolerance_rad", 1e-3, "rad", 0.0, 1.0,
         "OMPL goal threshold; the exact goal is then appended with a motion check");
  s.integer("shortcut_iterations", 0, 0, 1e7,
            "recede random shortcutting after OMPL (seeded, motion-checked; 0 = none)");
  s.real("final_check_resolution_rad", 0.001, "rad", 1e-5, 0.1,
         "every edge of the returned path is re-checked at the finer of this and resolution_rad");
  s.choice("ompl_log_level", "warn", {"debug", "info", "warn", "error", "none"},
           "OMPL console log level (process-wide)");
  std::vector<ParamSpec> specs;
  ompl_params(alloc, &specs, nullptr);
  for (auto& spec : specs) s.add(std::move(spec));
  return s;
}

// ------------------------------------------------------------------ the planner

struct OmplOptions {
  std::string name;
  Allocator alloc = nullptr;
  std::map<std::string, std::string> ompl_values;  // only parameters given in the config
  double resolution_rad = 0.005;
  bool simplify = true;
  double simplify_time_s = 1.0;
  std::uint64_t seed = 0;
  bool stop_at_first_solution = false;
  double goal_tolerance_rad = 1e-3;
  PostProcessOptions post;
};

class OmplPlanner final : public Planner {
 public:
  explicit OmplPlanner(OmplOptions o) : o_(std::move(o)) {}

  PlanResult plan(const PlanningProblem& problem, const Termination& term) override {
    const std::uint64_t checks0 = problem.checker != nullptr ? problem.checker->checks() : 0;
    PlanResult r;
    if (auto bad = check_endpoints(problem, o_.name.c_str())) {
      r = std::move(*bad);
    } else {
      CheckerPool pool(*problem.checker);
      try {
        r = solve(problem, term, pool);
      } catch (const ompl::Exception& e) {
        r = PlanResult{};
        r.status = PlanStatus::kInfeasible;
        r.message = std::string("OMPL: ") + e.what();
      }
      r.collision_checks += pool.clone_checks();
      r.stats["checker_clones"] = static_cast<double>(pool.clones());
    }
    r.planning_time_s = term.elapsed_s();
    r.collision_checks += problem.checker->checks() - checks0;
    return r;
  }

 private:
  PlanResult solve(const PlanningProblem& problem, const Termination& term,
                   const CheckerPool& pool) {
    PlanResult r;
    const int dof = problem.limits->dof();
    const std::uint64_t seed = mix_seed(problem.seed, o_.seed);
    ob::SpaceInformationPtr si;
    ob::ProblemDefinitionPtr pdef;
    ob::PlannerPtr planner;
    std::unique_ptr<og::PathSimplifier> simplifier;
    std::shared_ptr<Motion> motion;
    {
      std::lock_guard<std::mutex> lock(ompl_global_mutex());
      quietly([&] { ompl::RNG::setSeed(seed32(seed)); });
      auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
      ob::RealVectorBounds bounds(static_cast<unsigned>(dof));
      for (int i = 0; i < dof; ++i) {
        bounds.setLow(static_cast<unsigned>(i), problem.limits->lower()[i]);
        bounds.setHigh(static_cast<unsigned>(i), problem.limits->upper()[i]);
      }
      space->setBounds(bounds);
      auto counter = std::make_shared<std::atomic<std::uint32_t>>(0);
      const std::uint32_t sampler_seed = seed32(mix_seed(seed, 0x5a3ULL));
      space->setStateSamplerAllocator(
          [counter, sampler_seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
            return std::make_shared<SeededSampler>(s, sampler_seed + 7919U * counter->fetch_add(1));
          });
      si = std::make_shared<ob::SpaceInformation>(space);
      si->setStateValidityChecker(std::make_shared<Validity>(si, &pool, dof));
      motion = std::make_shared<Motion>(si, &pool, dof, o_.resolution_rad);
      si->setMotionValidator(motion);
      si->setup();
      pdef = std::make_shared<ob::ProblemDefinition>(si);
      ob::ScopedState<> start(space), goal(space);
      from_joint(problem.start, start.get());
      from_joint(problem.goal, goal.get());
      pdef->setStartAndGoalStates(start, goal, std::max(o_.goal_tolerance_rad, 1e-12));
      auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
      // Any solution satisfies an infinite threshold: optimizing planners return at the first.
      if (o_.stop_at_first_solution)
        objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
      pdef->setOptimizationObjective(objective);
      planner = o_.alloc(si);
      for (const auto& [key, value] : o_.ompl_values) planner->params().setParam(key, value);
      planner->setProblemDefinition(pdef);
      planner->setup();
      if (o_.simplify) simplifier = std::make_unique<og::PathSimplifier>(si);
    }
    // OMPL checks its condition only between iterations or batches, and the simplifier and the
    // fine re-check run after it: stop the search at 85 % of the budget so the whole plan() stays
    // within its time limit (the conformance suite allows 10 %).
    const auto search_over = [&term] {
      return term.expired() || term.elapsed_s() >= 0.85 * term.time_limit_s();
    };
    ob::PlannerTerminationCondition ptc(search_over);
    ob::PlannerStatus status = o_.stop_at_first_solution
                                   ? planner->solve(ob::plannerOrTerminationCondition(
                                         ptc, ob::exactSolnPlannerTerminationCondition(pdef)))
                                   : planner->solve(ptc);
    r.message = std::string("OMPL ") + planner->getName() + ": " + status.asString();
    if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
      r.status = search_over() ? PlanStatus::kTimeout : PlanStatus::kInfeasible;
      if (status == ob::PlannerStatus::APPROXIMATE_SOLUTION) r.stats["approximate"] = 1.0;
      return r;
    }
    auto* geometric = pdef->getSolutionPath()->as<og::PathGeometric>();
    og::PathGeometric path(*geometric);
    r.stats["ompl_waypoints"] = static_cast<double>(path.getStateCount());
    // Optimised edges graze obstacles between coarse samples: simplify at the final resolution.
    motion->set_resolution(std::min(o_.resolution_rad, o_.post.final_check_resolution_rad));
    if (simplifier) {
      const double budget =
          std::min(o_.simplify_time_s, std::max(0.0, term.time_limit_s() - term.elapsed_s()));
      simplifier->simplify(path, ob::timedPlannerTerminationCondition(budget));
    }
    Path out;
    out.reserve(path.getStateCount() + 2);
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
      out.push_back(to_joint(path.getState(i), dof));
    CollisionChecker& checker = *problem.checker;
    // Exact endpoints: replace a bit-different copy, or connect (motion-checked) a near one.
    auto attach = [&](bool front) -> bool {
      const JointVector& want = front ? problem.start : problem.goal;
      JointVector& have = front ? out.front() : out.back();
      if ((have - want).cwiseAbs().maxCoeff() <= 1e-12) {
        have = want;
        return true;
      }
      if (!checker.motion_valid(front ? want : have, front ? have : want, o_.resolution_rad))
        return false;
      if (front)
        out.insert(out.begin(), want);
      else
        out.push_back(want);
      return true;
    };
    if (out.empty() || !attach(true) || !attach(false)) {
      r.status = PlanStatus::kInfeasible;
      r.message += "; the OMPL path could not be joined to the exact start/goal";
      return r;
    }
    std::mt19937_64 rng(mix_seed(seed, 0x5eedULL));
    if (!postprocess(out, checker, o_.post, rng, &term, &r.stats)) {
      r.status = PlanStatus::kInfeasible;
      r.message += "; the path failed the final fine-resolution re-check";
      return r;
    }
    out.front() = problem.start;
    out.back() = problem.goal;
    r.path = std::move(out);
    r.status = PlanStatus::kSolved;
    return r;
  }

  OmplOptions o_;
};

ompl::msg::LogLevel log_level(const std::string& s) {
  if (s == "debug") return ompl::msg::LOG_DEBUG;
  if (s == "info") return ompl::msg::LOG_INFO;
  if (s == "error") return ompl::msg::LOG_ERROR;
  if (s == "none") return ompl::msg::LOG_NONE;
  return ompl::msg::LOG_WARN;
}

std::string to_ompl_value(const Params& p, const OmplParam& op) {
  switch (op.type) {
    case ParamType::kBool:
      return p.get_bool(op.recede_name) ? "1" : "0";
    case ParamType::kInt:
      return std::to_string(p.get_int(op.recede_name));
    case ParamType::kString:
      return p.get_string(op.recede_name);
    default: {
      std::ostringstream ss;
      ss.precision(17);
      ss << p.get_real(op.recede_name);
      return ss.str();
    }
  }
}

std::unique_ptr<PluginObject> make_planner(const char* name, Allocator alloc, const Params& p) {
  OmplOptions o;
  o.name = name;
  o.alloc = alloc;
  o.resolution_rad = p.get_real("resolution_rad");
  o.simplify = p.get_bool("simplify");
  o.simplify_time_s = p.get_real("simplify_time_s");
  o.seed = static_cast<std::uint64_t>(p.get_int("seed"));
  o.stop_at_first_solution = p.get_bool("stop_at_first_solution");
  o.goal_tolerance_rad = p.get_real("goal_tolerance_rad");
  o.post.shortcut_iterations = static_cast<int>(p.get_int("shortcut_iterations"));
  o.post.simplify = o.post.shortcut_iterations > 0;
  o.post.resolution_rad = o.resolution_rad;
  o.post.final_check_resolution_rad = p.get_real("final_check_resolution_rad");
  ompl::msg::setLogLevel(log_level(p.get_string("ompl_log_level")));
  std::vector<OmplParam> names;
  ompl_params(alloc, nullptr, &names);
  for (const OmplParam& op : names) {
    if (!p.was_set(op.recede_name))
      continue;  // keep OMPL's own default (some are computed in setup)
    o.ompl_values[op.ompl_name] = to_ompl_value(p, op);
  }
  // Let OMPL validate the values now (a ConfigError at load time, not a silent no-op later).
  if (!o.ompl_values.empty()) {
    std::lock_guard<std::mutex> lock(ompl_global_mutex());
    ob::PlannerPtr probe = alloc(dummy_space());
    for (const OmplParam& op : names) {
      auto it = o.ompl_values.find(op.ompl_name);
      if (it != o.ompl_values.end() && !probe->params().setParam(op.ompl_name, it->second))
        p.fail(op.recede_name, "OMPL rejected the value '" + it->second + "'");
    }
  }
  return std::make_unique<OmplPlanner>(std::move(o));
}

#define RECEDE_OMPL_FUNCTIONS(NAME, CAPS)                                  \
  ob::PlannerPtr alloc_##NAME(const ob::SpaceInformationPtr& si) {         \
    return std::make_shared<og::NAME>(si);                                 \
  }                                                                        \
  ParamSchema schema_##NAME() { return make_schema(&alloc_##NAME); }       \
  std::unique_ptr<PluginObject> create_##NAME(const Params& p, Context&) { \
    return make_planner("ompl." #NAME, &alloc_##NAME, p);                  \
  }
RECEDE_OMPL_PLANNERS(RECEDE_OMPL_FUNCTIONS)
#undef RECEDE_OMPL_FUNCTIONS

}  // namespace
}  // namespace recede::planners

#define RECEDE_OMPL_DESCRIPTOR(NAME, CAPS)                                                \
  RECEDE_PLUGIN(ompl_##NAME,                                                              \
                (recede::PluginInfo{.kind = recede::Kind::kPlanner,                       \
                                    .name = "ompl." #NAME,                                \
                                    .version = "1.0.0",                                   \
                                    .description = "OMPL 1.5 geometric::" #NAME           \
                                                   " on the joint space (recede checks)", \
                                    .capabilities = CAPS,                                 \
                                    .schema = &recede::planners::schema_##NAME,           \
                                    .create = &recede::planners::create_##NAME}))
RECEDE_OMPL_PLANNERS(RECEDE_OMPL_DESCRIPTOR)
#undef RECEDE_OMPL_DESCRIPTOR
