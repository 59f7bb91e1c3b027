// collision: fcl — descriptor and factory only.
#include <recede/context.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "fcl_backend.hpp"

namespace {

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.real("padding_m", 0.0, "m", 0.0, 0.5,
         "safety margin around every robot body (primitives inflated, meshes by distance)");
  s.node("link_padding_m", "extra margin per link, {link_name: metres}, added to padding_m");
  s.boolean("self_collision", true, "check robot self-collision (non-allowed link pairs)");
  s.boolean(
      "self_padding", false,
      "apply padding to self-collision pairs too (default: padding is a margin to obstacles)");
  s.boolean("use_meshes", true, "use mesh collision geometry of the robot as BVHs");
  s.real("occupancy_threshold", 0.5, "", 0.5, 0.999,
         "octree cells with occupancy probability >= this are obstacles");
  s.real("max_step_m", 0.0, "m", 0.0, 1.0,
         "motion checks: max Cartesian displacement of any robot point between samples (0: off)");
  s.choice("narrow_phase", "gjk", {"gjk", "fcl"},
           "primitive pairs: recede's allocation-free GJK/EPA, or FCL's libccd (allocates; use it "
           "for an independent check)");
  return s;
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  recede::collision::FclOptions o;
  o.padding_m = p.get_real("padding_m");
  o.self_collision = p.get_bool("self_collision");
  o.self_padding = p.get_bool("self_padding");
  o.use_meshes = p.get_bool("use_meshes");
  o.occupancy_threshold = p.get_real("occupancy_threshold");
  o.max_step_m = p.get_real("max_step_m");
  o.narrow_phase = p.get_string("narrow_phase") == "fcl"
                       ? recede::collision::FclOptions::NarrowPhase::kFcl
                       : recede::collision::FclOptions::NarrowPhase::kGjk;
  const recede::ConfigNode& lp = p.get_node("link_padding_m");
  if (lp.is_map()) {
    for (const auto& [link, value] : lp.items()) {
      if (context.robot().link_index(link) < 0) {
        std::vector<std::string> names;
        for (const auto& l : context.robot().links()) names.push_back(l.name);
        const std::string near = recede::closest_match(link, names);
        value.fail("link_padding_m: the robot has no link '" + link + "'" +
                   (near.empty() ? "" : " (did you mean '" + near + "'?)"));
      }
      const double m = value.as_double();
      if (!(m >= 0) || m > 0.5) value.fail("link_padding_m: padding must be in [0, 0.5] m");
      o.link_padding_m[link] = m;
    }
  }
  return std::make_unique<recede::collision::FclChecker>(context.robot(), context.scene(), o);
}

}  // namespace

RECEDE_PLUGIN(fcl,
              (recede::PluginInfo{
                  .kind = recede::Kind::kCollision,
                  .name = "fcl",
                  .version = "1.3.0",
                  .description = "FCL 0.7: primitives, meshes and OctoMap octrees; self-collision",
                  .properties = recede::Property::kSelfCollision | recede::Property::kMeshes |
                                recede::Property::kOctree | recede::Property::kPadding,
                  .features = recede::features_of<recede::collision::FclChecker>(),
                  .schema = &schema,
                  .create = &create}))
