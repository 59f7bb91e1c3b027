// planner: waypoints — bidirectional straight line with waypoints (an example out-of-tree plugin).
//
// Tries the straight joint-space segment start -> goal. If it is blocked, draws random
// intermediate waypoints (seeded by PlanningProblem::seed) and keeps two small sets: waypoints
// reachable by a straight segment from the start, and from the goal. A path is found when a new
// waypoint connects to the other end directly (start, w, goal) or to a waypoint of the other set
// (start, a, b, goal). Not complete: it only finds paths with at most two waypoints.
#include <algorithm>
#include <random>
#include <vector>

#include <recede/collision.hpp>
#include <recede/param_binding.hpp>
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

namespace {

using recede::JointVector;
using recede::PlanStatus;

struct WaypointsOptions {
  double resolution_rad = 0.01;  ///< motion-check step
  int max_samples = 4000;        ///< waypoints drawn before giving up (infeasible)
  int max_set_size = 64;         ///< waypoints kept per side
};

class WaypointsPlanner final : public recede::Planner {
 public:
  explicit WaypointsPlanner(WaypointsOptions o) : o_(o) {}

  recede::PlanResult plan(const recede::PlanningProblem& p,
                          const recede::Termination& term) override {
    if (p.checker == nullptr || p.limits == nullptr)
      throw std::invalid_argument("waypoints: the problem needs a checker and limits");
    recede::CollisionChecker& checker = *p.checker;
    const recede::JointLimits& limits = *p.limits;
    const std::uint64_t checks0 = checker.checks();
    recede::PlanResult r;
    auto done = [&](PlanStatus status, std::string message, recede::Path path = {}) {
      r.status = status;
      r.message = std::move(message);
      r.path = std::move(path);
      r.planning_time_s = term.elapsed_s();
      r.collision_checks = checker.checks() - checks0;
      return r;
    };
    if (!limits.contains(p.start) || checker.in_collision(p.start))
      return done(PlanStatus::kInvalidStart, "start outside the limits or in collision");
    if (!limits.contains(p.goal) || checker.in_collision(p.goal))
      return done(PlanStatus::kInvalidGoal, "goal outside the limits or in collision");
    auto free = [&](const JointVector& a, const JointVector& b) {
      return checker.motion_valid(a, b, o_.resolution_rad);
    };
    if (free(p.start, p.goal))
      return done(PlanStatus::kSolved, "straight segment", {p.start, p.goal});

    std::mt19937_64 rng(p.seed * 0x9E3779B97F4A7C15ull + 0x77617970ull);
    std::vector<JointVector> from_start, from_goal;
    const int n = static_cast<int>(p.start.size());
    for (int k = 0; k < o_.max_samples; ++k) {
      if (term.expired())
        return done(PlanStatus::kTimeout, "time limit after " + std::to_string(k) + " waypoints");
      JointVector w(n);
      for (int i = 0; i < n; ++i)
        w[i] = std::uniform_real_distribution<double>(limits.lower()[i], limits.upper()[i])(rng);
      if (checker.in_collision(w)) continue;
      // Alternate the side the waypoint is grown from: both ends take turns.
      const bool grow_start = (k % 2) == 0;
      const JointVector& root = grow_start ? p.start : p.goal;
      const JointVector& other_end = grow_start ? p.goal : p.start;
      auto& mine = grow_start ? from_start : from_goal;
      auto& theirs = grow_start ? from_goal : from_start;
      if (!free(root, w)) continue;
      if (free(w, other_end)) {
        return done(
            PlanStatus::kSolved, "one waypoint",
            grow_start ? recede::Path{p.start, w, p.goal} : recede::Path{p.start, w, p.goal});
      }
      for (const JointVector& b : theirs) {
        if (term.expired()) break;
        if (free(w, b))
          return done(PlanStatus::kSolved, "two waypoints",
                      grow_start ? recede::Path{p.start, w, b, p.goal}
                                 : recede::Path{p.start, b, w, p.goal});
      }
      if (static_cast<int>(mine.size()) < o_.max_set_size) mine.push_back(w);
    }
    return done(PlanStatus::kInfeasible, "no path with at most two waypoints after " +
                                             std::to_string(o_.max_samples) + " samples");
  }

 private:
  WaypointsOptions o_;
};

recede::ParamBinding<WaypointsOptions> binding() {
  using O = WaypointsOptions;
  return recede::ParamBinding<O>()
      .real("resolution_rad", &O::resolution_rad, "rad", 1e-4, 0.2,
            "largest joint step between motion-check samples")
      .integer("max_samples", &O::max_samples, 1, 1000000,
               "random waypoints drawn before reporting infeasible")
      .integer("max_set_size", &O::max_set_size, 1, 10000,
               "waypoints kept per side (start side, goal side)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  return std::make_unique<WaypointsPlanner>(binding().bind(p));
}

}  // namespace

RECEDE_PLUGIN(
    waypoints,
    (recede::PluginInfo{
        .kind = recede::Kind::kPlanner,
        .name = "waypoints",
        .version = "1.0.0",
        .description = "straight line, else via up to two random waypoints from both ends",
        .properties = recede::Property::kDeterministic,
        .features = recede::features_of<WaypointsPlanner>(),
        .schema = &schema,
        .create = &create}))
