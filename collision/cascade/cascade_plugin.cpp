// collision: cascade — descriptor and factory only (the checker is cascade_checker.*).
#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/plugin_export.hpp>

#include "cascade_checker.hpp"

namespace {

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.string(
      "fast", "spheres",
      "collision plugin asked first; must be conservative w.r.t. `exact` (its 'free' is final)");
  recede::ParamSpec fast_params;
  fast_params.name = "fast_params";
  fast_params.type = recede::ParamType::kNode;
  fast_params.required = true;
  fast_params.doc =
      "parameters of the fast plugin (a map, validated against its schema; required: spheres "
      "needs {model: FILE}, give {} for a plugin without required parameters)";
  s.add(fast_params);
  s.string("exact", "fcl", "collision plugin that decides where the fast one reports a collision");
  s.node("exact_params", "parameters of the exact plugin (a map, validated against its schema)");
  return s;
}

recede::PluginPtr<recede::CollisionChecker> make_inner(const recede::Params& p,
                                                       recede::Context& context,
                                                       const char* name_key,
                                                       const char* params_key) {
  const std::string& name = p.get_string(name_key);
  if (name == "cascade") p.fail(name_key, "cascade cannot nest itself");
  const recede::ConfigNode& params = p.get_node(params_key);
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
  auto fast = make_inner(p, context, "fast", "fast_params");
  auto exact = make_inner(p, context, "exact", "exact_params");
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
