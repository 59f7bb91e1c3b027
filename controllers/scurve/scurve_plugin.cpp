// controller: scurve — descriptor and factory only.
#include <recede/plugin_export.hpp>

#include "scurve.hpp"

namespace {

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.real("time_scale", 1.0, "", 0.01, 1.0,
         "fraction of the velocity limit used (acceleration scales with its square, jerk with its "
         "cube)");
  return s;
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  return std::make_unique<recede::control::SCurveController>(p.get_real("time_scale"));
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
