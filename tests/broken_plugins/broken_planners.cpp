// Deliberately broken planners: the conformance suite must fail each with the named check.
//   broken_through_obstacle  returns the straight segment as "solved" even through obstacles
//   broken_hang              never returns from plan() (ignores the Termination)
//   broken_schema            a default outside its own range, a choice default that is not a
//                            choice, a parameter without a doc line
//   broken_crash             dereferences a null pointer in plan()
#include <chrono>
#include <thread>

#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

namespace {

class ThroughObstacle final : public recede::Planner {
 public:
  recede::PlanResult plan(const recede::PlanningProblem& p, const recede::Termination&) override {
    recede::PlanResult r;
    r.status = recede::PlanStatus::kSolved;
    r.path = {p.start, p.goal};
    return r;
  }
};

class Hang final : public recede::Planner {
 public:
  recede::PlanResult plan(const recede::PlanningProblem&, const recede::Termination&) override {
    for (;;) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
};

recede::ParamSchema no_params() { return {}; }
recede::ParamSchema bad_schema() {
  recede::ParamSchema s;
  s.real("step_rad", 5.0, "rad", 0.0, 1.0, "a default outside its own range");
  s.real("undocumented", 0.5, "", 0.0, 1.0, "");
  s.choice("mode", "fast", {"slow", "exact"}, "a default that is not one of its choices");
  return s;
}

class Crash final : public recede::Planner {
 public:
  recede::PlanResult plan(const recede::PlanningProblem& p, const recede::Termination&) override {
    volatile int* null = nullptr;
    *null = static_cast<int>(p.start.size());  // SIGSEGV, deliberately
    return {};
  }
};
std::unique_ptr<recede::PluginObject> make_crash(const recede::Params&, recede::Context&) {
  return std::make_unique<Crash>();
}

std::unique_ptr<recede::PluginObject> make_through(const recede::Params&, recede::Context&) {
  return std::make_unique<ThroughObstacle>();
}
std::unique_ptr<recede::PluginObject> make_hang(const recede::Params&, recede::Context&) {
  return std::make_unique<Hang>();
}

}  // namespace

RECEDE_PLUGIN(broken_through_obstacle,
              (recede::PluginInfo{
                  .kind = recede::Kind::kPlanner,
                  .name = "broken_through_obstacle",
                  .version = "0.0.1",
                  .description = "BROKEN: claims the straight segment is always a solution",
                  .schema = &no_params,
                  .create = &make_through}))
RECEDE_PLUGIN(broken_hang, (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                               .name = "broken_hang",
                                               .version = "0.0.1",
                                               .description = "BROKEN: plan() never returns",
                                               .schema = &no_params,
                                               .create = &make_hang}))
RECEDE_PLUGIN(broken_schema,
              (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                  .name = "broken_schema",
                                  .version = "0.0.1",
                                  .description = "BROKEN: default out of range, missing doc",
                                  .schema = &bad_schema,
                                  .create = &make_through}))
RECEDE_PLUGIN(broken_crash, (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                                .name = "broken_crash",
                                                .version = "0.0.1",
                                                .description = "BROKEN: segfaults in plan()",
                                                .schema = &no_params,
                                                .create = &make_crash}))
