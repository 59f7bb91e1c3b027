// controller: scurve — descriptor and factory only.
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>

#include "scurve.hpp"

namespace {

struct SCurveOptions {
  double time_scale = 1.0;
};

recede::ParamBinding<SCurveOptions> binding() {
  return recede::ParamBinding<SCurveOptions>().real(
      "time_scale", &SCurveOptions::time_scale, "", 0.01, 1.0,
      "fraction of the velocity limit used (acceleration scales with its square, jerk with its "
      "cube)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const SCurveOptions o = binding().bind(p);
  return std::make_unique<recede::control::SCurveController>(o.time_scale);
}

}  // namespace

RECEDE_PLUGIN(scurve,
              (recede::PluginInfo{
                  .kind = recede::Kind::kController,
                  .name = "scurve",
                  .version = "1.0.0",
                  .description = "jerk-limited S-curve along each path segment, rest to rest",
                  .properties = recede::Property::kDeterministic | recede::Property::kPathTracking,
                  .schema = &schema,
                  .create = &create}))
