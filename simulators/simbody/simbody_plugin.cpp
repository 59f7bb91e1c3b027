// simulator: simbody — descriptor and factory only (C++20; Simbody stays in simbody_backend.cpp).
#include <recede/context.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "simbody_params.hpp"
#include "simbody_simulator.hpp"

namespace {

recede::ParamSchema schema() { return recede::sim::simbody_schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  return std::make_unique<recede::sim::SimbodySimulator>(
      context.robot(), recede::sim::simbody_options(p, context.robot()));
}

}  // namespace

RECEDE_PLUGIN(simbody,
              (recede::PluginInfo{
                  .kind = recede::Kind::kSimulator,
                  .name = "simbody",
                  .version = "1.0.0",
                  .description = "Simbody multibody dynamics with joint-level "
                                 "position/velocity/computed-torque control",
                  .properties = recede::Property::kDeterministic | recede::Property::kDynamic,
                  .schema = &schema,
                  .create = &create}))
