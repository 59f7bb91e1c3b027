// collision: cascade — descriptor and factory only (the checker is cascade_checker.*).
#include <string>

#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>

#include "cascade_checker.hpp"

namespace {

struct CascadeOptions {
  std::string fast = "spheres";
  recede::ConfigNode fast_params;
  std::string exact = "fcl";
  recede::ConfigNode exact_params;
};

recede::ParamBinding<CascadeOptions> binding() {
  using O = CascadeOptions;
  return recede::ParamBinding<O>()
      .string("fast", &O::fast,
              "collision plugin asked first; must be conservative w.r.t. `exact` (its 'free' is "
              "final)")
      .node("fast_params", &O::fast_params,
            "parameters of the fast plugin (a map, validated against its schema; required: "
            "spheres needs {model: FILE}, give {} for a plugin without required parameters)",
            /*required=*/true)
      .string("exact", &O::exact,
              "collision plugin that decides where the fast one reports a collision")
      .node("exact_params", &O::exact_params,
            "parameters of the exact plugin (a map, validated against its schema)");
}

recede::ParamSchema schema() { return binding().schema(); }

recede::PluginPtr<recede::CollisionChecker> make_inner(
    const recede::Params& p, recede::Context& context, const std::string& name,
    const recede::ConfigNode& params, const char* name_key, const char* params_key) {
  if (name == "cascade") p.fail(name_key, "cascade cannot nest itself");
  if (!params.is_map() && !params.is_null())
    p.fail(params_key, "expected a map of the '" + name + "' plugin's parameters");
  try {
    auto checker = context.make_collision(name, params);
    if (!checker) p.fail(name_key, "the collision plugin '" + name + "' returned no checker");
    return checker;
  } catch (const recede::ConfigError& e) {
    p.fail(params_key, "the " + std::string(name_key) + " backend '" + name +
                           "' refused its parameters: " + e.what());
  } catch (const recede::PluginError& e) {
    p.fail(name_key, "no usable collision plugin '" + name + "': " + e.what());
  }
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  const CascadeOptions o = binding().bind(p);
  auto fast = make_inner(p, context, o.fast, o.fast_params, "fast", "fast_params");
  auto exact = make_inner(p, context, o.exact, o.exact_params, "exact", "exact_params");
  return std::make_unique<recede::collision::CascadeChecker>(std::move(fast), std::move(exact));
}

}  // namespace

RECEDE_PLUGIN(cascade,
              (recede::PluginInfo{
                  .kind = recede::Kind::kCollision,
                  .name = "cascade",
                  .version = "1.0.0",
                  .description = "a conservative fast backend (default spheres) first, an exact "
                                 "one (default fcl) where it reports a collision",
                  .properties = recede::Property::kSelfCollision,
                  .schema = &schema,
                  .create = &create}))
