// planner: none — returns [start, goal] without any collision check, for controllers that find
// their own way (mpc.convex_regions). The start and goal are still checked against the limits;
// the pipeline checks both for collision before planning.
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

namespace {

class NonePlanner final : public recede::Planner {
 public:
  recede::PlanResult plan(const recede::PlanningProblem& problem,
                          const recede::Termination& term) override {
    recede::PlanResult r;
    if (problem.limits == nullptr) throw std::invalid_argument("none: the problem needs limits");
    r.planning_time_s = term.elapsed_s();
    if (!problem.limits->contains(problem.start)) {
      r.status = recede::PlanStatus::kInvalidStart;
      r.message = "start outside the joint limits";
      return r;
    }
    if (!problem.limits->contains(problem.goal)) {
      r.status = recede::PlanStatus::kInvalidGoal;
      r.message = "goal outside the joint limits";
      return r;
    }
    r.path = {problem.start, problem.goal};
    r.status = recede::PlanStatus::kSolved;
    r.message = "[start, goal], not collision-checked (the controller finds the way)";
    return r;
  }
};

recede::ParamSchema schema() { return {}; }

std::unique_ptr<recede::PluginObject> create(const recede::Params&, recede::Context&) {
  return std::make_unique<NonePlanner>();
}

}  // namespace

RECEDE_PLUGIN(none, (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                        .name = "none",
                                        .version = "1.0.0",
                                        .description = "returns [start, goal] without a collision "
                                                       "check (for controllers that plan)",
                                        .capabilities = "deterministic",
                                        .schema = &schema,
                                        .create = &create}))
