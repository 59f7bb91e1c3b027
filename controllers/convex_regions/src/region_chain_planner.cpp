// planner: region_chain — the shortest chain of intersecting convex regions from a region file
// (RegionGraph::shortest_chain): waypoints start, intersection points, goal. Every segment lies
// in one convex region; it is motion-checked with the problem's checker (a collision means a
// region contains an obstacle: reported as infeasible with the region's certified bound).
// The planner for mpc.convex_regions, which re-derives the same chain from the same file.
#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>
#include <recede/regions/region_graph.hpp>
#include <recede/robot_model.hpp>

namespace {

using recede::PlanStatus;

class RegionChainPlanner final : public recede::Planner {
 public:
  RegionChainPlanner(recede::regions::RegionSet set, double margin, double resolution)
      : set_(std::move(set)), graph_(set_, margin), resolution_rad_(resolution) {}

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
    const recede::regions::RegionChain c = graph_.shortest_chain(s, g);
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
        const auto& reg = set_.regions[static_cast<std::size_t>(c.regions[i])];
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
  double resolution_rad_;
};

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.path("regions_file", "", "YAML file of convex regions (recede regions generate)", true);
  s.real("interior_margin_rad", 0.01, "rad", 0.0, 0.5,
         "intersection points keep this inside both regions (as mpc.convex_regions)");
  s.real("resolution_rad", 0.005, "rad", 1e-5, 0.5, "motion check of every chain segment");
  return s;
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  const std::filesystem::path file = p.get_path("regions_file");
  if (file.empty()) p.fail("regions_file", "a region file is required");
  recede::regions::RegionSet set = recede::regions::load_regions(file, context.robot().dof());
  return std::make_unique<RegionChainPlanner>(std::move(set), p.get_real("interior_margin_rad"),
                                              p.get_real("resolution_rad"));
}

}  // namespace

RECEDE_PLUGIN(region_chain,
              (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                  .name = "region_chain",
                                  .version = "0.1.0",
                                  .description = "shortest chain of intersecting convex regions "
                                                 "(region file), motion-checked",
                                  .capabilities = "deterministic",
                                  .schema = &schema,
                                  .create = &create}))
