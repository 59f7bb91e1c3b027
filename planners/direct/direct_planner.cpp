// planner: direct — the straight joint-space segment start -> goal, if the motion check passes.
#include <recede/collision.hpp>
#include <recede/param_binding.hpp>
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

namespace {

class DirectPlanner final : public recede::Planner {
 public:
  explicit DirectPlanner(double resolution_rad) : resolution_rad_(resolution_rad) {}
  recede::PlanResult plan(const recede::PlanningProblem& problem,
                          const recede::Termination& term) override {
    recede::PlanResult r;
    if (problem.checker == nullptr || problem.limits == nullptr)
      throw std::invalid_argument("direct: the problem needs a checker and limits");
    const std::uint64_t checks0 = problem.checker->checks();
    auto done = [&](recede::PlanStatus status, std::string message) {
      r.status = status;
      r.message = std::move(message);
      r.planning_time_s = term.elapsed_s();
      r.collision_checks = problem.checker->checks() - checks0;
      return r;
    };
    if (!problem.limits->contains(problem.start) || problem.checker->in_collision(problem.start))
      return done(recede::PlanStatus::kInvalidStart, "start outside the limits or in collision");
    if (!problem.limits->contains(problem.goal) || problem.checker->in_collision(problem.goal))
      return done(recede::PlanStatus::kInvalidGoal, "goal outside the limits or in collision");
    if (!problem.checker->motion_valid(problem.start, problem.goal, resolution_rad_))
      return done(recede::PlanStatus::kInfeasible,
                  "the straight segment from start to goal collides");
    r.path = {problem.start, problem.goal};
    return done(recede::PlanStatus::kSolved, "straight segment");
  }

 private:
  double resolution_rad_;
};

struct DirectOptions {
  double resolution_rad = 0.01;
};

recede::ParamBinding<DirectOptions> binding() {
  return recede::ParamBinding<DirectOptions>().real(
      "resolution_rad", &DirectOptions::resolution_rad, "rad", 1e-5, 0.5,
      "largest joint step between motion-check samples");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const DirectOptions o = binding().bind(p);
  return std::make_unique<DirectPlanner>(o.resolution_rad);
}

}  // namespace

RECEDE_PLUGIN(direct,
              (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                  .name = "direct",
                                  .version = "1.0.0",
                                  .description = "straight joint-space segment, if collision-free",
                                  .properties = recede::Property::kDeterministic,
                                  .schema = &schema,
                                  .create = &create}))
