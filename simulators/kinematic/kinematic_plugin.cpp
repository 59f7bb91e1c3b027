// simulator: kinematic — descriptor and factory only.
#include <recede/context.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "kinematic_simulator.hpp"

namespace {

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.real("limit_tolerance_rel", 1e-9, "", 0.0, 0.1,
         "relative tolerance before a limit violation is reported");
  return s;
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  return std::make_unique<recede::sim::KinematicSimulator>(context.robot().limits(),
                                                           p.get_real("limit_tolerance_rel"));
}

}  // namespace

RECEDE_PLUGIN(
    kinematic,
    (recede::PluginInfo{
        .kind = recede::Kind::kSimulator,
        .name = "kinematic",
        .version = "1.0.0",
        .description = "exact triple integrator per joint (jerk input, linear over a step)",
        .properties = recede::Property::kDeterministic | recede::Property::kKinematic,
        .schema = &schema,
        .create = &create}))
