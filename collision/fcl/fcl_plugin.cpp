// collision: fcl — descriptor and factory only.
#include <recede/context.hpp>
#include <recede/plugin_export.hpp>

#include "fcl_backend.hpp"

namespace {

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.real("padding_m", 0.0, "m", 0.0, 0.5, "inflate every robot primitive by this margin");
  s.boolean("self_collision", true, "check robot self-collision (non-allowed link pairs)");
  s.boolean("use_meshes", true, "use mesh collision geometry of the robot as BVHs");
  return s;
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  recede::collision::FclOptions o;
  o.padding_m = p.get_real("padding_m");
  o.self_collision = p.get_bool("self_collision");
  o.use_meshes = p.get_bool("use_meshes");
  return std::make_unique<recede::collision::FclChecker>(context.robot(), context.scene(), o);
}

}  // namespace

RECEDE_PLUGIN(
    fcl, (recede::PluginInfo{
             .kind = recede::Kind::kCollision,
             .name = "fcl",
             .version = "1.0.0",
             .description = "FCL 0.7: primitives and meshes, robot-vs-scene and self-collision",
             .capabilities = "distance,self_collision,meshes",
             .schema = &schema,
             .create = &create}))
