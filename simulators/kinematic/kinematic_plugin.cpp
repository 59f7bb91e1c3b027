// simulator: kinematic — descriptor and factory only.
#include <recede/context.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "kinematic_simulator.hpp"

namespace {

struct KinematicOptions {
  double limit_tolerance_rel = 1e-9;
};

recede::ParamBinding<KinematicOptions> binding() {
  return recede::ParamBinding<KinematicOptions>().real(
      "limit_tolerance_rel", &KinematicOptions::limit_tolerance_rel, "", 0.0, 0.1,
      "relative tolerance before a limit violation is reported");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  const KinematicOptions o = binding().bind(p);
  return std::make_unique<recede::sim::KinematicSimulator>(context.robot().limits(),
                                                           o.limit_tolerance_rel);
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
