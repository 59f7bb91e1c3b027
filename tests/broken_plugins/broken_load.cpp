// Libraries that misbehave when loaded (selected with -DBROKEN_CASE=...):
//   1 stale: needs a symbol that no library defines, so dlopen() fails (an old build, say)
//   2 constructor: code that runs as soon as the library is loaded, before any check; it
//     creates the file named by RECEDE_TEST_LOAD_MARKER (the trust-boundary tests look for it)
#include <cstdio>
#include <cstdlib>

#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

namespace {

recede::ParamSchema no_params() { return {}; }

}  // namespace

#if BROKEN_CASE == 1
extern "C" int recede_broken_symbol_defined_nowhere();
namespace {
class Stale final : public recede::Planner {
 public:
  recede::PlanResult plan(const recede::PlanningProblem&, const recede::Termination&) override {
    recede::PlanResult r;
    r.collision_checks = static_cast<std::uint64_t>(recede_broken_symbol_defined_nowhere());
    return r;
  }
};
std::unique_ptr<recede::PluginObject> make_stale(const recede::Params&, recede::Context&) {
  return std::make_unique<Stale>();
}
}  // namespace
RECEDE_PLUGIN(broken_stale, (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                                .name = "broken_stale",
                                                .version = "0.0.1",
                                                .description = "BROKEN: cannot be loaded",
                                                .schema = &no_params,
                                                .create = &make_stale}))
#else
namespace {
class Nothing final : public recede::Planner {
 public:
  recede::PlanResult plan(const recede::PlanningProblem&, const recede::Termination&) override {
    return {};
  }
};
std::unique_ptr<recede::PluginObject> make_nothing(const recede::Params&, recede::Context&) {
  return std::make_unique<Nothing>();
}
}  // namespace
__attribute__((constructor)) static void broken_load_marker() {
  if (const char* marker = std::getenv("RECEDE_TEST_LOAD_MARKER")) {
    if (std::FILE* f = std::fopen(marker, "w")) {
      std::fputs("loaded\n", f);
      std::fclose(f);
    }
  }
}
RECEDE_PLUGIN(broken_ctor, (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                               .name = "broken_ctor",
                                               .version = "0.0.1",
                                               .description = "BROKEN: code runs on load",
                                               .schema = &no_params,
                                               .create = &make_nothing}))
#endif
