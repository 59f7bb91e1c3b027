// planner: region_chain — the shortest chain of intersecting convex regions from a region file
// (RegionGraph::shortest_chain): waypoints start, intersection points, goal. Every segment lies
// in one convex region; it is motion-checked with the problem's checker. A collision means a
// region contains an obstacle: with `refine` (default) the region is cut at the collision
// (refine_chain, recede/regions/refine.hpp) and the chain re-derived until every segment is free
// (a copy of the regions per plan; the file is not changed); without it, or when refinement
// fails, the plan is infeasible with the reason. The planner for mpc.convex_regions, which
// re-derives (and refines) the same chain from the same file.
#include <filesystem>

#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/param_binding.hpp>
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>
#include <recede/regions/refine.hpp>
#include <recede/regions/region_graph.hpp>
#include <recede/robot_model.hpp>

namespace {

using recede::PlanStatus;

class RegionChainPlanner final : public recede::Planner {
 public:
  RegionChainPlanner(recede::regions::RegionSet set, double margin, double resolution, bool refine,
                     recede::regions::RefineOptions ropt)
      : set_(std::move(set)),
        graph_(set_, margin),
        margin_rad_(margin),
        resolution_rad_(resolution),
        refine_(refine),
        ropt_(ropt) {}

  recede::PlanResult plan(const recede::PlanningProblem& problem,
                          const recede::Termination& term) override {
    recede::PlanResult r;
    if (problem.checker == nullptr || problem.limits == nullptr)
      throw std::invalid_argument("region_chain: the problem needs a checker and limits");
    const std::uint64_t checks0 = problem.checker->checks();
    auto done = [&](PlanStatus status, std::string message) {
      r.status = status;
      r.message = std::move(message);
      r.planning_time_s = term.elapsed_s();
      r.collision_checks = problem.checker->checks() - checks0;
      return r;
    };
    if (!problem.limits->contains(problem.start) || problem.checker->in_collision(problem.start))
      return done(PlanStatus::kInvalidStart, "start outside the limits or in collision");
    if (!problem.limits->contains(problem.goal) || problem.checker->in_collision(problem.goal))
      return done(PlanStatus::kInvalidGoal, "goal outside the limits or in collision");
    const Eigen::VectorXd s = problem.start, g = problem.goal;
    recede::regions::RegionChain c;
    recede::regions::RegionSet refined;
    const recede::regions::RegionSet* used = &set_;
    if (refine_) {
      refined = set_;  // cuts apply to this plan's copy only
      recede::regions::RefineOptions o = ropt_;
      o.resolution_rad = resolution_rad_;
      o.interior_margin_rad = margin_rad_;
      if (o.margin_rad < 0) o.margin_rad = refined.margin_rad;
      o.grow.margin_rad = refined.margin_rad;
      o.grow.epsilon = 0.05;
      for (const auto& reg : refined.regions)
        if (reg.collision_fraction_bound > 0)
          o.grow.epsilon = std::min(o.grow.epsilon, reg.collision_fraction_bound);
      o.lower = problem.limits->lower();
      o.upper = problem.limits->upper();
      o.regrow_seed = problem.seed;
      recede::regions::RefineStats st;
      const auto status = recede::regions::refine_chain(*problem.checker, refined, s, g, o, c, st);
      r.stats["refine_cuts"] = st.cuts;
      r.stats["refine_iterations"] = st.iterations;
      r.stats["refine_time_s"] = st.time_s;
      r.stats["refine_regrown"] = st.regrown;
      if (status == recede::regions::RefineStatus::kNoChain && st.cuts == 0) {
        // no chain before any cut: the plain failure below
      } else if (status != recede::regions::RefineStatus::kCollisionFree) {
        return done(PlanStatus::kInfeasible, std::string("refinement failed (") +
                                                 recede::regions::to_string(status) + ", " +
                                                 std::to_string(st.cuts) + " cuts): " + st.message);
      }
      used = &refined;
    } else {
      c = graph_.shortest_chain(s, g);
    }
    if (!c.found) {
      const bool no_start = c.message.find("start is in no region") != std::string::npos;
      const bool no_goal = c.message.find("goal is in no region") != std::string::npos;
      return done(no_start  ? PlanStatus::kInvalidStart
                  : no_goal ? PlanStatus::kInvalidGoal
                            : PlanStatus::kInfeasible,
                  c.message);
    }
    recede::Path path;
    for (const auto& w : c.waypoints) path.emplace_back(w);
    path.front() = problem.start;
    path.back() = problem.goal;
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      if (!problem.checker->motion_valid(path[i], path[i + 1], resolution_rad_)) {
        const auto& reg = used->regions[static_cast<std::size_t>(c.regions[i])];
        return done(PlanStatus::kInfeasible,
                    "the chain segment " + std::to_string(i) + " in region '" + reg.name +
                        "' collides: the region contains an obstacle (certified collision "
                        "fraction bound " +
                        std::to_string(reg.collision_fraction_bound) + ")");
      }
    r.path = std::move(path);
    r.stats["regions"] = static_cast<double>(set_.regions.size());
    r.stats["intersections"] = static_cast<double>(graph_.edges().size());
    r.stats["chain_regions"] = static_cast<double>(c.regions.size());
    return done(PlanStatus::kSolved, "chain of " + std::to_string(c.regions.size()) + " regions");
  }

 private:
  recede::regions::RegionSet set_;
  recede::regions::RegionGraph graph_;
  double margin_rad_;
  double resolution_rad_;
  bool refine_;
  recede::regions::RefineOptions ropt_;
};

struct RegionChainOptions {
  std::filesystem::path regions_file;
  double interior_margin_rad = 0.01;
  double resolution_rad = 0.005;
  bool refine = true;
  int refine_max_cuts = 60;
  double refine_time_limit_s = 30.0;
  int refine_max_regrow = 8;
};

recede::ParamBinding<RegionChainOptions> binding() {
  using O = RegionChainOptions;
  return recede::ParamBinding<O>()
      .path("regions_file", &O::regions_file,
            "YAML file of convex regions (recede regions generate)", true)
      .real("interior_margin_rad", &O::interior_margin_rad, "rad", 0.0, 0.5,
            "intersection points keep this inside both regions (as mpc.convex_regions)")
      .real("resolution_rad", &O::resolution_rad, "rad", 1e-5, 0.5,
            "motion check of every chain segment")
      .boolean("refine", &O::refine,
               "cut a region whose chain segment collides (counterexample-guided refinement) and "
               "re-derive the chain, instead of refusing")
      .integer("refine_max_cuts", &O::refine_max_cuts, 0, 100000, "refinement: cap on added faces")
      .real("refine_time_limit_s", &O::refine_time_limit_s, "s", 0.0, 3600.0,
            "refinement: wall-time cap")
      .integer("refine_max_regrow", &O::refine_max_regrow, 0, 1000,
               "refinement: regions grown at the last free configuration before a collision when "
               "a cut loses the chain (as mpc.convex_regions)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  const RegionChainOptions o = binding().bind(p);
  if (o.regions_file.empty()) p.fail("regions_file", "a region file is required");
  recede::regions::RegionSet set =
      recede::regions::load_regions(o.regions_file, context.robot().dof());
  recede::regions::RefineOptions ro;
  ro.margin_rad = -1.0;  // the file's margin_rad
  ro.max_cuts = o.refine_max_cuts;
  ro.time_limit_s = o.refine_time_limit_s;
  ro.max_regrow = o.refine_max_regrow;
  return std::make_unique<RegionChainPlanner>(std::move(set), o.interior_margin_rad,
                                              o.resolution_rad, o.refine, ro);
}

}  // namespace

RECEDE_PLUGIN(region_chain,
              (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                  .name = "region_chain",
                                  .version = "0.1.0",
                                  .description = "shortest chain of intersecting convex regions "
                                                 "(region file), motion-checked",
                                  .properties = recede::Property::kDeterministic,
                                  .schema = &schema,
                                  .create = &create}))
