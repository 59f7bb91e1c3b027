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
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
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
#include <recede/param_binding.hpp>
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

#include "path_tools.hpp"

// X(Name, properties): the exported planners (ompl::geometric::Name, plugin "ompl.Name") and
// their Properties (the groups below).
// deterministic: single-threaded and stops at its first solution (or, FMT/BFMT, after one batch
//   sized by the time limit), so the same seed gives the same path; anytime/optimizing planners
//   (they improve until the deadline), the PRM family (a roadmap thread; PRM and LazyPRM also
//   grow until the deadline) and the multi-threaded ones (pRRT, pSBL, CForest) do not declare it.
// probabilistically_complete: the tree/graph planners that solve the conformance wall and
//   narrow-passage problems within its limit (anytime planners are complete too, but would use
//   the whole longer limit there; they are not declared).
#define RECEDE_OMPL_PLANNERS(X)          \
  X(RRT, kComplete)                      \
  X(RRTConnect, kComplete)               \
  X(RRTstar, kAnytimeOptimizing)         \
  X(InformedRRTstar, kAnytimeOptimizing) \
  X(SORRTstar, kAnytimeOptimizing)       \
  X(RRTsharp, kAnytimeOptimizing)        \
  X(RRTXstatic, kAnytimeOptimizing)      \
  X(LazyRRT, kFirstSolution)             \
  X(LBTRRT, kAnytimeOptimizing)          \
  X(TRRT, kComplete)                     \
  X(BiTRRT, kComplete)                   \
  X(pRRT, kThreadedComplete)             \
  X(BITstar, kAnytimeOptimizing)         \
  X(ABITstar, kAnytimeOptimizing)        \
  X(AITstar, kAnytimeOptimizing)         \
  X(PRM, kAnytimeRoadmap)                \
  X(PRMstar, kAnytimeOptimizing)         \
  X(LazyPRM, kAnytimeRoadmap)            \
  X(LazyPRMstar, kAnytimeOptimizing)     \
  X(SPARS, kAnytimeRoadmap)              \
  X(SPARStwo, kAnytimeRoadmap)           \
  X(KPIECE1, kComplete)                  \
  X(BKPIECE1, kComplete)                 \
  X(LBKPIECE1, kComplete)                \
  X(EST, kComplete)                      \
  X(BiEST, kComplete)                    \
  X(ProjEST, kComplete)                  \
  X(SBL, kComplete)                      \
  X(pSBL, kThreadedComplete)             \
  X(STRIDE, kComplete)                   \
  X(PDST, kFirstSolution)                \
  X(FMT, kOneBatch)                      \
  X(BFMT, kOneBatch)                     \
  X(SST, kAnytimeOptimizing)             \
  X(RLRT, kComplete)                     \
  X(BiRLRT, kComplete)                   \
  X(CForest, kThreadedOptimizing)

namespace recede::planners {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

using Allocator = ob::PlannerPtr (*)(const ob::SpaceInformationPtr&);

// The property groups of RECEDE_OMPL_PLANNERS.
constexpr Properties kComplete =
    Property::kSeeded | Property::kDeterministic | Property::kProbabilisticallyComplete;
constexpr Properties kFirstSolution = Property::kSeeded | Property::kDeterministic;
constexpr Properties kAnytimeOptimizing =
    Property::kSeeded | Property::kOptimizing | Property::kAnytime;
constexpr Properties kAnytimeRoadmap = Property::kSeeded | Property::kAnytime;
constexpr Properties kOneBatch =
    Property::kSeeded | Property::kDeterministic | Property::kOptimizing;
constexpr Properties kThreadedComplete = Property::kThreads | Property::kProbabilisticallyComplete;
constexpr Properties kThreadedOptimizing =
    Property::kThreads | Property::kOptimizing | Property::kAnytime;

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

/// A point on the plan's clock (seconds since the Termination started) after which the motion
/// validator reports every motion invalid. That is conservative (nothing is accepted unchecked) and
/// makes the work OMPL still does between two termination checks cheap, so solve() and the
/// simplifier end close to their deadlines. Thread-safe; +inf = no deadline.
class Deadline {
 public:
  explicit Deadline(const Termination* term) : term_(term) {}
  void set(double end_s) { end_s_.store(end_s, std::memory_order_relaxed); }
  void clear() { set(std::numeric_limits<double>::infinity()); }
  bool passed() const {
    const double end = end_s_.load(std::memory_order_relaxed);
    if (term_ == nullptr || !std::isfinite(end) || term_->elapsed_s() < end) return false;
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  std::uint64_t rejected() const { return rejected_.load(std::memory_order_relaxed); }

 private:
  const Termination* term_;
  std::atomic<double> end_s_{std::numeric_limits<double>::infinity()};
  mutable std::atomic<std::uint64_t> rejected_{0};
};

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
  Motion(const ob::SpaceInformationPtr& si, const CheckerPool* pool, int dof, double resolution_rad,
         const Deadline* deadline = nullptr)
      : ob::MotionValidator(si),
        pool_(pool),
        dof_(dof),
        resolution_rad_(resolution_rad),
        deadline_(deadline) {}
  /// For the simplifier after solve() (not while planning threads run).
  void set_resolution(double resolution_rad) { resolution_rad_ = resolution_rad; }
  double resolution() const { return resolution_rad_; }
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (pool_ == nullptr) return true;
    if (deadline_ != nullptr && deadline_->passed()) {
      ++invalid_;
      return false;
    }
    const bool ok =
        pool_->get().motion_valid(to_joint(s1, dof_), to_joint(s2, dof_), resolution_rad_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  /// Walks s1 -> s2 in order at resolution_rad; on a collision reports the last valid fraction
  /// (and state, when asked).
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (pool_ != nullptr && deadline_ != nullptr && deadline_->passed()) {
      last_valid.second = 0.0;
      if (last_valid.first != nullptr) si_->copyState(last_valid.first, s1);
      ++invalid_;
      return false;
    }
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
  const Deadline* deadline_;
};

/// Uniform sampler whose generator is seeded from the plan (not from OMPL's global seed).
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/// Where samples concentrate besides the uniform draw: a share `fraction` of sampleUniform calls
/// draw a Gaussian sample (per-joint standard deviation sigma_rad [rad], clamped to the bounds)
/// around the start or the goal, equally often. Off when fraction is 0.
/// fraction and sigma_rad are the endpoint_sample_fraction / endpoint_sample_sigma_rad
/// parameters (the prefix names this struct in the planner's parameter list).
struct EndpointBias {
  double fraction = 0.0;
  double sigma_rad = 0.3;
  std::vector<double> start, goal;
  /// Counts the samples drawn around an endpoint (the planner's `endpoint_samples` stat).
  std::shared_ptr<std::atomic<std::uint64_t>> drawn;
};

/// SeededSampler with an EndpointBias on sampleUniform (sampleUniformNear / sampleGaussian are
/// OMPL's): planners that grow one tree from the start (BIT*, RRT*) otherwise reach a goal in a
/// pocket only through uniform samples that happen to fall there.
class EndpointBiasedSampler final : public ob::RealVectorStateSampler {
 public:
  EndpointBiasedSampler(const ob::StateSpace* space, std::uint32_t seed, EndpointBias bias)
      : ob::RealVectorStateSampler(space), bias_(std::move(bias)) {
    rng_.setLocalSeed(seed);
  }
  void sampleUniform(ob::State* state) override {
    if (!(rng_.uniform01() < bias_.fraction)) {
      ob::RealVectorStateSampler::sampleUniform(state);
      return;
    }
    if (bias_.drawn) bias_.drawn->fetch_add(1, std::memory_order_relaxed);
    const std::vector<double>& centre = rng_.uniformBool() ? bias_.start : bias_.goal;
    const auto& bounds = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* rv = state->as<ob::RealVectorStateSpace::StateType>();
    for (std::size_t i = 0; i < centre.size(); ++i)
      rv->values[i] =
          std::clamp(rng_.gaussian(centre[i], bias_.sigma_rad), bounds.low[i], bounds.high[i]);
  }

 private:
  EndpointBias bias_;
};

/// The joint space whose *default* sampler is the configured one too: OMPL's informed samplers
/// (BIT*, ABIT*, Informed RRT*, ...) draw their uninformed samples from allocDefaultStateSampler,
/// which ignores setStateSamplerAllocator.
class JointSpace final : public ob::RealVectorStateSpace {
 public:
  using SamplerAlloc = std::function<ob::StateSamplerPtr(const ob::StateSpace*)>;
  JointSpace(unsigned dof, SamplerAlloc alloc)
      : ob::RealVectorStateSpace(dof), alloc_(std::move(alloc)) {}
  ob::StateSamplerPtr allocDefaultStateSampler() const override { return alloc_(this); }

 private:
  SamplerAlloc alloc_;
};

std::uint32_t seed32(std::uint64_t s) { return static_cast<std::uint32_t>(s % 0xFFFFFFFEULL) + 1U; }

// ------------------------------------------------------------------ parameters from OMPL

struct OmplParam {
  std::string recede_name;
  std::string ompl_name;
  ParamType type = ParamType::kReal;
};

/// FMT/BFMT batch size per second of time limit (measured: see num_samples_per_s).
constexpr double kDefaultSamplesPerS = 100.0;

const std::vector<std::string> kCommonNames = {
    "num_samples_per_s",        "simplify",
    "resolution_rad",           "seed",
    "stop_at_first_solution",   "goal_tolerance_rad",
    "shortcut_iterations",      "final_check_resolution_rad",
    "ompl_log_level",           "simplify_time_s",
    "lazy_search_factor",       "endpoint_sample_fraction",
    "endpoint_sample_sigma_rad"};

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

/// recede defaults that replace OMPL's for one planner (plugin name, OMPL parameter, value, why).
struct DefaultOverride {
  const char* plugin;
  const char* param;
  const char* value;
  const char* why;
};
// SST's OMPL defaults (selection 5, pruning 3) suit small control spaces; in the 7-D joint space
// they prune almost every node and SST returns only approximate solutions. 0.2 / 0.1 [rad] (the
// SST paper's values) solve the conformance free, wall and narrow problems.
constexpr DefaultOverride kDefaultOverrides[] = {
    {"ompl.SST", "selection_radius", "0.2", "recede default for the 7-D joint space [rad]"},
    {"ompl.SST", "pruning_radius", "0.1", "recede default for the 7-D joint space [rad]"},
};

const DefaultOverride* default_override(const std::string& plugin, const std::string& param) {
  for (const auto& d : kDefaultOverrides)
    if (plugin == d.plugin && param == d.param) return &d;
  return nullptr;
}

/// OMPL's ParamSet of a planner on the dummy 7-D space, as recede specs (plus the name mapping).
void ompl_params(Allocator alloc, std::vector<ParamSpec>* specs, std::vector<OmplParam>* names,
                 const std::string& plugin = {}) {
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
      if (const DefaultOverride* d = default_override(plugin, name)) {
        spec.doc += "; " + std::string(d->why) + " " + d->value + " (OMPL's: " + value + ")";
        spec.default_value = d->value;
      }
      if (specs != nullptr) specs->push_back(std::move(spec));
      if (names != nullptr) names->push_back(std::move(op));
    }
  });
}

/// The lazy search's default factor: 8 for planners that return their first solution, 1 (off)
/// for optimizing ones (anytime planners use the whole limit and leave no time for a restart;
/// FMT / BFMT size their one batch by it).
int default_lazy_factor(Properties capabilities) {
  return capabilities.has(Property::kAnytime) || capabilities.has(Property::kOptimizing) ? 1 : 8;
}

// ------------------------------------------------------------------ the planner

struct OmplOptions {
  std::string name;
  Allocator alloc = nullptr;
  std::map<std::string, std::string> ompl_values;  // only parameters given in the config
  double resolution_rad = 0.005;
  /// > 1: OMPL's motion checks this many times coarser, restarts halve it.
  int lazy_search_factor = 1;
  /// The planner improves its solution until the limit (capabilities; false when told to stop at
  /// a solution).
  bool anytime = false;
  bool simplify = false;  ///< OMPL's PathSimplifier before recede's post-processing
  double simplify_time_s = 1.0;
  std::uint64_t seed = 0;
  bool stop_at_first_solution = false;
  double goal_tolerance_rad = 1e-3;
  double num_samples_per_s = 0.0;  ///< batch size per second of time limit (FMT, BFMT); 0 = off
  EndpointBias bias;               ///< fraction and sigma; start and goal are the problem's
  PostProcessOptions post;
  std::string ompl_log_level = "warn";
};

ParamBinding<EndpointBias> endpoint_bias_binding() {
  return ParamBinding<EndpointBias>()
      .real("endpoint_sample_fraction", &EndpointBias::fraction, "", 0.0, 1.0,
            "share of uniform samples drawn instead from a Gaussian around the start or the goal "
            "(equally often; clamped to the limits): lets one-tree planners (BIT*, RRT*) into a "
            "goal in a pocket; informed samplers use it only before the first solution (0 = off)")
      .real("endpoint_sample_sigma_rad", &EndpointBias::sigma_rad, "rad", 1e-3, 10.0,
            "per-joint standard deviation of those samples");
}

/// The two post-processing parameters of OMPL planners (the others keep their defaults).
ParamBinding<PostProcessOptions> ompl_postprocess_binding() {
  return ParamBinding<PostProcessOptions>()
      .integer("shortcut_iterations", &PostProcessOptions::shortcut_iterations, 0, 1e7,
               "recede's post-processing after OMPL: redundant-waypoint removal and this many "
               "random shortcuts (seeded, motion-checked; 0 = none)")
      .real("final_check_resolution_rad", &PostProcessOptions::final_check_resolution_rad, "rad",
            1e-5, 0.1,
            "every edge of the returned path is re-checked at the finer of this and "
            "resolution_rad (0.005 = the independent validator's: 2-3x cheaper on meshes)");
}

/// recede's own parameters of one OMPL planner: the lazy factor's default depends on its
/// capabilities, num_samples_per_s exists for batch planners (OMPL parameter num_samples) only.
ParamBinding<OmplOptions> binding(Properties capabilities, bool batch) {
  using O = OmplOptions;
  O defaults;
  defaults.lazy_search_factor = default_lazy_factor(capabilities);
  if (batch) defaults.num_samples_per_s = kDefaultSamplesPerS;
  auto b =
      ParamBinding<O>(defaults)
          .real("resolution_rad", &O::resolution_rad, "rad", 1e-5, 0.1,
                "motion-check resolution: largest per-joint step between checked samples")
          .boolean("simplify", &O::simplify,
                   "simplify the solution with OMPL's PathSimplifier (before recede's "
                   "shortcutting, if any; off by default: recede's is faster and shorter on "
                   "MotionBenchMaker, docs/planners.md)")
          .integer("lazy_search_factor", &O::lazy_search_factor, 0, 64,
                   "> 1: OMPL's motion checks (search and PathSimplifier) at this many times "
                   "resolution_rad; the returned path is then re-checked at the final resolution "
                   "and, if it fails, the planner starts again with half the factor (1 = exact) "
                   "in the time left; 0, 1: every motion check at resolution_rad (the default "
                   "for optimizing planners: the anytime ones leave no time for a restart)")
          .real("simplify_time_s", &O::simplify_time_s, "s", 0.0, 3600.0,
                "time budget for the PathSimplifier (also bounded by the planning time left)")
          .integer("seed", &O::seed, 0, 9007199254740992.0,
                   "offset mixed with the problem's seed; seeds OMPL's global RNG before the "
                   "planner is built")
          .boolean("stop_at_first_solution", &O::stop_at_first_solution,
                   "stop anytime/optimizing planners at their first exact solution (else they "
                   "use the whole time limit)")
          .real("goal_tolerance_rad", &O::goal_tolerance_rad, "rad", 0.0, 1.0,
                "OMPL goal threshold; the exact goal is then appended with a motion check")
          .nested(&O::post, ompl_postprocess_binding())
          .nested(&O::bias, endpoint_bias_binding())
          .choice("ompl_log_level", &O::ompl_log_level, {"debug", "info", "warn", "error", "none"},
                  "OMPL console log level (process-wide)");
  if (batch)
    b.real("num_samples_per_s", &O::num_samples_per_s, "1/s", 0.0, 1e7,
           "batch size per second of the time limit: num_samples = ceil(this x time limit), so "
           "the batch is connected within the limit (0 = OMPL's num_samples; an explicit "
           "num_samples wins)");
  return b;
}

bool is_batch(const std::vector<OmplParam>& names) {
  return std::any_of(names.begin(), names.end(),
                     [](const OmplParam& op) { return op.ompl_name == "num_samples"; });
}

/// recede's parameters, then the planner's OMPL ParamSet (passed on as text, see to_ompl_value).
ParamSchema make_schema(Allocator alloc, const std::string& plugin, Properties capabilities) {
  std::vector<ParamSpec> specs;
  std::vector<OmplParam> names;
  ompl_params(alloc, &specs, &names, plugin);
  ParamSchema s = binding(capabilities, is_batch(names)).schema();
  for (auto& spec : specs) s.add(std::move(spec));
  return s;
}

/// Sets OMPL parameter values on a planner. BIT* and ABIT* reserve their plain names for the
/// r-disc version and print a warning (then rename themselves) when use_k_nearest is switched on
/// at setup (the default is k-nearest): give the k-nearest version OMPL's own name (kBITstar /
/// kABITstar).
void apply_ompl_values(ob::Planner& planner, const std::map<std::string, std::string>& values) {
  for (const auto& [key, value] : values) planner.params().setParam(key, value);
  std::string k_nearest;
  const std::string name = planner.getName();
  if ((name == "BITstar" || name == "ABITstar") && planner.params().hasParam("use_k_nearest") &&
      planner.params().getParam("use_k_nearest", k_nearest) && k_nearest == "1")
    planner.setName("k" + name);
}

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
      const auto drawn = std::make_shared<std::atomic<std::uint64_t>>(0);
      try {
        r = solve(problem, term, pool, drawn);
      } catch (const ompl::Exception& e) {
        r = PlanResult{};
        r.status = PlanStatus::kInfeasible;
        r.message = std::string("OMPL: ") + e.what();
      }
      r.collision_checks += pool.clone_checks();
      r.stats["checker_clones"] = static_cast<double>(pool.clones());
      if (o_.bias.fraction > 0.0) r.stats["endpoint_samples"] = static_cast<double>(drawn->load());
    }
    r.planning_time_s = term.elapsed_s();
    r.collision_checks += problem.checker->checks() - checks0;
    if (r.status == PlanStatus::kSolved) {  // everything but OMPL's simplifier and the re-check
      const auto post = [&r](const char* key) {
        const auto it = r.stats.find(key);
        return it != r.stats.end() ? it->second : 0.0;
      };
      r.stats[kSearchTimeStat] =
          r.planning_time_s - post("time_simplify_s") - post("time_postprocess_s");
    }
    return r;
  }

 private:
  /// Load safety factor on the measured cost of the final re-check's samples.
  static constexpr double kSafety = 2.5;

  PlanResult solve(const PlanningProblem& problem, const Termination& term, const CheckerPool& pool,
                   const std::shared_ptr<std::atomic<std::uint64_t>>& drawn) {
    PlanResult r;
    const int dof = problem.limits->dof();
    const std::uint64_t seed = mix_seed(problem.seed, o_.seed);
    const double limit = term.time_limit_s();
    const double fine = std::min(o_.resolution_rad, o_.post.final_check_resolution_rad);
    // Budget: OMPL checks its termination condition only between iterations or batches, and the
    // simplifier and recede's fine re-check run after the search. The search therefore ends
    // `reserve` before the limit: reserve_rel of it, or more once a solution is known whose
    // re-check (estimated from the measured cost of a check, x kSafety for load) needs more. After
    // its deadline the motion validator reports every motion invalid, so nothing OMPL still does
    // between two termination checks takes long (and nothing unchecked is accepted). States stay
    // checked: some samplers loop until they draw a valid state (AITstar's addSamples), and a
    // state check is one collision query. Anytime planners keep a larger share: BITstar and
    // ABITstar can return a sizeable part of a short limit after their termination condition
    // once they hold a solution (graph pruning and queue updates between checks).
    const double reserve_rel = o_.anytime ? 0.3 : 0.15;
    // Seconds per fine-resolution check sample, measured now on the start -> goal edge, so the
    // time the final re-check will take can be reserved before it runs.
    const double check_cost_s =
        motion_check_cost_s(Path{problem.start, problem.goal}, *problem.checker, fine);
    r.stats["fine_check_cost_us"] = check_cost_s * 1e6;
    auto reserve_s = std::make_shared<std::atomic<double>>(reserve_rel * limit);
    Deadline motion_deadline(&term);
    motion_deadline.set(limit - reserve_s->load());
    auto update_reserve = [&, reserve_s](const std::vector<JointVector>& path) {
      const double need = kSafety * check_cost_s * fine_check_samples(path, fine) + 0.02 * limit;
      const double reserve = std::max(reserve_rel * limit, std::min(need, 0.5 * limit));
      if (reserve > reserve_s->load()) {
        reserve_s->store(reserve);
        motion_deadline.set(limit - reserve);
      }
    };
    ob::SpaceInformationPtr si;
    ob::ProblemDefinitionPtr pdef;
    ob::PlannerPtr planner;
    std::unique_ptr<og::PathSimplifier> simplifier;
    std::shared_ptr<Motion> motion;
    const double t_setup0 = term.elapsed_s();
    {
      std::lock_guard<std::mutex> lock(ompl_global_mutex());
      quietly([&] { ompl::RNG::setSeed(seed32(seed)); });
      auto counter = std::make_shared<std::atomic<std::uint32_t>>(0);
      const std::uint32_t sampler_seed = seed32(mix_seed(seed, 0x5a3ULL));
      EndpointBias bias = o_.bias;
      bias.start.assign(problem.start.data(), problem.start.data() + dof);
      bias.goal.assign(problem.goal.data(), problem.goal.data() + dof);
      bias.drawn = drawn;
      const JointSpace::SamplerAlloc sampler =
          [counter, sampler_seed, bias](const ob::StateSpace* s) -> ob::StateSamplerPtr {
        const std::uint32_t k = sampler_seed + 7919U * counter->fetch_add(1);
        if (bias.fraction > 0.0) return std::make_shared<EndpointBiasedSampler>(s, k, bias);
        return std::make_shared<SeededSampler>(s, k);
      };
      // Without a bias OMPL's default sampler stays the default (its draws unchanged).
      std::shared_ptr<ob::RealVectorStateSpace> space =
          bias.fraction > 0.0
              ? std::make_shared<JointSpace>(static_cast<unsigned>(dof), sampler)
              : std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dof));
      ob::RealVectorBounds bounds(static_cast<unsigned>(dof));
      for (int i = 0; i < dof; ++i) {
        bounds.setLow(static_cast<unsigned>(i), problem.limits->lower()[i]);
        bounds.setHigh(static_cast<unsigned>(i), problem.limits->upper()[i]);
      }
      space->setBounds(bounds);
      space->setStateSamplerAllocator(sampler);
      si = std::make_shared<ob::SpaceInformation>(space);
      si->setStateValidityChecker(std::make_shared<Validity>(si, &pool, dof));
      motion = std::make_shared<Motion>(si, &pool, dof, o_.resolution_rad * o_.lazy_search_factor,
                                        &motion_deadline);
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
      // Anytime planners report each better solution: reserve the time its re-check needs.
      pdef->setIntermediateSolutionCallback(
          [&update_reserve, dof](const ob::Planner*, const std::vector<const ob::State*>& states,
                                 const ob::Cost) {
            std::vector<JointVector> path;
            path.reserve(states.size());
            for (const ob::State* st : states) path.push_back(to_joint(st, dof));
            update_reserve(path);
          });
      planner = o_.alloc(si);
      apply_ompl_values(*planner, o_.ompl_values);
      // Batch planners (FMT, BFMT) draw all their samples before they connect any: size the
      // batch by the time limit (num_samples_per_s), unless num_samples is given.
      if (o_.num_samples_per_s > 0 && planner->params().hasParam("num_samples") &&
          o_.ompl_values.count("num_samples") == 0) {
        const double n = std::ceil(o_.num_samples_per_s * limit);
        planner->params().setParam("num_samples",
                                   std::to_string(static_cast<long>(std::clamp(n, 20.0, 1e6))));
      }
      planner->setProblemDefinition(pdef);
      planner->setup();
      if (o_.simplify) simplifier = std::make_unique<og::PathSimplifier>(si);
    }
    r.stats["time_setup_s"] = term.elapsed_s() - t_setup0;
    const auto search_over = [&term, limit, reserve_s] {
      return term.expired() || term.elapsed_s() >= limit - reserve_s->load();
    };
    // Lazy search: OMPL's motion checks at factor x resolution_rad; the path's final re-check at
    // `fine` decides, and a failure starts the planner again with half the factor (down to 1, the
    // exact checks) in the time left.
    int factor = o_.lazy_search_factor;
    for (int restart = 0;; ++restart) {
      if (restart > 0) {
        factor = std::max(1, factor / 2);
        r.stats["lazy_restarts"] = restart;
        motion->set_resolution(o_.resolution_rad * factor);
        motion_deadline.set(limit - reserve_s->load());
        planner->clear();
        pdef->clearSolutionPaths();
      }
      const Attempt a = attempt(problem, term, *planner, pdef, simplifier.get(), *motion,
                                motion_deadline, check_cost_s, search_over, r);
      r.stats["search_reserve_s"] = reserve_s->load();
      if (a != Attempt::kFailedCheck) return r;
      if (factor == 1 || search_over()) {
        r.status = PlanStatus::kInfeasible;
        r.message += "; the path failed the final fine-resolution re-check";
        return r;
      }
    }
  }

  enum class Attempt { kDone, kFailedCheck };

  /// One search and its post-processing. kDone: r holds the result (solved, or why not);
  /// kFailedCheck: a path was found but failed the final re-check.
  template <class SearchOver>
  Attempt attempt(const PlanningProblem& problem, const Termination& term, ob::Planner& planner,
                  const ob::ProblemDefinitionPtr& pdef, og::PathSimplifier* simplifier,
                  Motion& motion, Deadline& motion_deadline, double check_cost_s,
                  const SearchOver& search_over, PlanResult& r) const {
    const int dof = problem.limits->dof();
    const double limit = term.time_limit_s();
    const double fine = std::min(o_.resolution_rad, o_.post.final_check_resolution_rad);
    const double search_resolution = motion.resolution();
    const double t_search0 = term.elapsed_s();
    ob::PlannerTerminationCondition ptc(search_over);
    const ob::PlannerStatus status = o_.stop_at_first_solution
                                         ? planner.solve(ob::plannerOrTerminationCondition(
                                               ptc, ob::exactSolnPlannerTerminationCondition(pdef)))
                                         : planner.solve(ptc);
    const double t_search1 = term.elapsed_s();
    r.stats["time_search_s"] += t_search1 - t_search0;
    r.stats["deadline_rejections"] = static_cast<double>(motion_deadline.rejected());
    motion_deadline.clear();
    r.message = std::string("OMPL ") + planner.getName() + ": " + status.asString();
    if (status != ob::PlannerStatus::EXACT_SOLUTION || !pdef->hasExactSolution()) {
      r.status = search_over() ? PlanStatus::kTimeout : PlanStatus::kInfeasible;
      if (status == ob::PlannerStatus::APPROXIMATE_SOLUTION) r.stats["approximate"] = 1.0;
      return Attempt::kDone;
    }
    auto* geometric = pdef->getSolutionPath()->as<og::PathGeometric>();
    const og::PathGeometric path(*geometric);
    r.stats["ompl_waypoints"] = static_cast<double>(path.getStateCount());
    CollisionChecker& checker = *problem.checker;
    // OMPL's states as a recede path with the exact endpoints: a bit-different copy is replaced,
    // a near one is connected (motion-checked). Empty when that fails.
    auto to_recede = [&](const og::PathGeometric& g) -> Path {
      Path out;
      out.reserve(g.getStateCount() + 2);
      for (std::size_t i = 0; i < g.getStateCount(); ++i)
        out.push_back(to_joint(g.getState(i), dof));
      if (out.empty()) return out;
      for (const bool front : {true, false}) {
        const JointVector& want = front ? problem.start : problem.goal;
        JointVector& have = front ? out.front() : out.back();
        if ((have - want).cwiseAbs().maxCoeff() <= 1e-12) {
          have = want;
          continue;
        }
        if (!checker.motion_valid(front ? want : have, front ? have : want, o_.resolution_rad))
          return {};
        if (front)
          out.insert(out.begin(), want);
        else
          out.push_back(want);
      }
      return out;
    };
    const std::uint64_t post_seed = mix_seed(mix_seed(problem.seed, o_.seed), 0x5eedULL);
    // recede's post-processing (optional shortcutting, then the re-check, which always runs).
    auto post_passes = [&](Path& p) {
      std::mt19937_64 rng(post_seed);
      return !p.empty() && postprocess(p, checker, o_.post, rng, &term, &r.stats);
    };
    // The raw search result, kept: if a simplified path fails the final re-check (e.g. the
    // simplifier was cut off by its deadline mid-way), the raw one is tried instead.
    const Path raw = to_recede(path);
    if (raw.empty()) {
      r.status = PlanStatus::kInfeasible;
      r.message += "; the OMPL path could not be joined to the exact start/goal";
      return Attempt::kDone;
    }
    // What the fine re-check of this path will take (an upper bound: simplifying shortens it).
    const double final_reserve_s = kSafety * check_cost_s * fine_check_samples(raw, fine);
    r.stats["ompl_final_check_reserve_s"] = final_reserve_s;
    // A copy of the raw path simplified with motion checks at `res` within the time left after
    // the re-check's reserve (never "at least once"), and post-processed: true when it passes
    // (then in `out`). Optimised edges graze obstacles between coarse samples, so without the
    // lazy search the simplifier checks at the final resolution.
    const double t_post0 = term.elapsed_s();
    double simplify_s = 0.0;
    int simplified = 0;            // simplifier runs
    auto timed = [&](Attempt a) {  // the attempt's post-search times, added to the stats
      r.stats["time_simplify_s"] += simplify_s;
      r.stats["time_postprocess_s"] += term.elapsed_s() - t_post0 - simplify_s;
      return a;
    };
    Path out;
    auto simplified_passes = [&](double res) {
      const double budget =
          std::min(o_.simplify_time_s, limit - term.elapsed_s() - final_reserve_s - 0.02 * limit);
      if (simplifier == nullptr || !(budget > 0)) return false;
      ++simplified;
      og::PathGeometric p(path);
      const double t0 = term.elapsed_s();
      motion.set_resolution(res);
      motion_deadline.set(t0 + budget);
      simplifier->simplify(p, ob::timedPlannerTerminationCondition(budget), false);
      motion_deadline.clear();
      motion.set_resolution(search_resolution);
      simplify_s += term.elapsed_s() - t0;
      out = to_recede(p);
      return post_passes(out);
    };
    const bool lazy = search_resolution > o_.resolution_rad;
    bool ok = false;
    if (simplifier == nullptr) {
      out = raw;
      ok = post_passes(out);
    } else if (lazy && simplified_passes(std::max(o_.resolution_rad, search_resolution / 2))) {
      // Simplified with checks at half the search's factor (with the search's own, more results
      // fail the re-check, and the redo gives longer paths), and re-checked.
      ok = true;
    } else {
      // Lazy: the raw path's own edges decide first (a bad one: the search starts again); then
      // the fine simplification of a valid raw path passes unless it was cut off.
      if (lazy) {
        if (simplified > 0) r.stats["lazy_simplified_rejected"] += 1.0;
        if (!path_valid(raw, checker, fine)) return timed(Attempt::kFailedCheck);
      }
      ok = simplified_passes(fine);
      if (!ok) {
        out = raw;
        ok = lazy || path_valid(out, checker, fine);
        r.stats["final_check_used_raw_path"] = ok ? 1.0 : 0.0;
      }
    }
    if (!ok) return timed(Attempt::kFailedCheck);
    out.front() = problem.start;
    out.back() = problem.goal;
    r.path = std::move(out);
    r.status = PlanStatus::kSolved;
    return timed(Attempt::kDone);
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

std::unique_ptr<PluginObject> make_planner(const char* name, Allocator alloc,
                                           Properties capabilities, const Params& p) {
  std::vector<OmplParam> names;
  ompl_params(alloc, nullptr, &names);
  OmplOptions o = binding(capabilities, is_batch(names)).bind(p);
  o.name = name;
  o.alloc = alloc;
  o.anytime = capabilities.has(Property::kAnytime);
  // 0 and 1 both mean exact checks; the restarts halve the factor down to 1.
  o.lazy_search_factor = std::max(1, o.lazy_search_factor);
  o.post.simplify = o.post.shortcut_iterations > 0;
  o.post.resolution_rad = o.resolution_rad;
  ompl::msg::setLogLevel(log_level(o.ompl_log_level));
  for (const OmplParam& op : names) {
    // Keep OMPL's own default (some are computed in setup) unless recede overrides it.
    if (!p.was_set(op.recede_name) && default_override(name, op.ompl_name) == nullptr) continue;
    o.ompl_values[op.ompl_name] = to_ompl_value(p, op);
  }
  // BITstar / ABITstar's own stop_on_each_solution_improvement returns at each solution: for the
  // time reserve that is not an anytime run.
  if (const auto it = o.ompl_values.find("stop_on_each_solution_improvement");
      o.stop_at_first_solution || (it != o.ompl_values.end() && it->second == "1"))
    o.anytime = false;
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

#define RECEDE_OMPL_FUNCTIONS(NAME, CAPS)                                                 \
  ob::PlannerPtr alloc_##NAME(const ob::SpaceInformationPtr& si) {                        \
    return std::make_shared<og::NAME>(si);                                                \
  }                                                                                       \
  ParamSchema schema_##NAME() { return make_schema(&alloc_##NAME, "ompl." #NAME, CAPS); } \
  std::unique_ptr<PluginObject> create_##NAME(const Params& p, Context&) {                \
    return make_planner("ompl." #NAME, &alloc_##NAME, CAPS, p);                           \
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
                                    .properties = recede::planners::CAPS,                 \
                                    .schema = &recede::planners::schema_##NAME,           \
                                    .create = &recede::planners::create_##NAME}))
RECEDE_OMPL_PLANNERS(RECEDE_OMPL_DESCRIPTOR)
#undef RECEDE_OMPL_DESCRIPTOR
