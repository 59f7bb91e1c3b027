// Registry error cases, one library each (selected with -DBROKEN_CASE=...):
//   1 wrong ABI version   2 the factory throws   3/4 two libraries exporting the same name
//   5 a plugin built against ABI 3 (its descriptor as that ABI laid it out)
#include <cstdint>
#include <stdexcept>

#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

namespace {

class Nothing final : public recede::Planner {
 public:
  recede::PlanResult plan(const recede::PlanningProblem&, const recede::Termination&) override {
    return {};
  }
};
recede::ParamSchema no_params() { return {}; }
[[maybe_unused]] std::unique_ptr<recede::PluginObject> make_nothing(const recede::Params&,
                                                                    recede::Context&) {
  return std::make_unique<Nothing>();
}
[[maybe_unused]] std::unique_ptr<recede::PluginObject> make_throw(const recede::Params&,
                                                                  recede::Context&) {
  throw std::runtime_error("deliberate failure in the factory");
}

}  // namespace

#if BROKEN_CASE == 1
namespace {
const recede::Descriptor* wrong_abi() {
  static const recede::Descriptor d = [] {
    recede::Descriptor x =
        recede::make_descriptor(recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                                   .name = "broken_abi",
                                                   .description = "BROKEN: wrong ABI",
                                                   .schema = &no_params,
                                                   .create = &make_nothing});
    x.abi_version = RECEDE_ABI_VERSION + 99;
    return x;
  }();
  return &d;
}
}  // namespace
BOOST_DLL_ALIAS(wrong_abi, recede_plugin_broken_abi)
#elif BROKEN_CASE == 5
namespace {
// The descriptor of ABI 3: capabilities were a comma-separated string.
struct DescriptorAbi3 {
  std::uint32_t abi_version = 3;
  std::uint32_t descriptor_size = sizeof(DescriptorAbi3);
  std::uint64_t layout = 0;
  recede::Kind kind = recede::Kind::kPlanner;
  const char* name = "broken_old_abi";
  const char* version = "0.0.1";
  const char* description = "BROKEN: built against ABI 3";
  const char* capabilities = "deterministic";
  recede::SchemaFn schema = &no_params;
  recede::Factory create = &make_nothing;
};
const DescriptorAbi3* old_abi() {
  static const DescriptorAbi3 d;
  return &d;
}
}  // namespace
BOOST_DLL_ALIAS(old_abi, recede_plugin_broken_old_abi)
#elif BROKEN_CASE == 2
RECEDE_PLUGIN(broken_throw, (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                                .name = "broken_throw",
                                                .version = "0.0.1",
                                                .description = "BROKEN: the factory throws",
                                                .schema = &no_params,
                                                .create = &make_throw}))
#else
RECEDE_PLUGIN(broken_duplicate,
              (recede::PluginInfo{.kind = recede::Kind::kPlanner,
                                  .name = "broken_duplicate",
                                  .version = "0.0.1",
                                  .description = "BROKEN: exported by two libraries",
                                  .schema = &no_params,
                                  .create = &make_nothing}))
#endif
