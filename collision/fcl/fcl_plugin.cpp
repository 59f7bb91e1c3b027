// collision: fcl — descriptor and factory only.
#include <recede/context.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "fcl_backend.hpp"

namespace {

/// FclOptions plus the YAML form of link_padding_m, checked against the robot's links in create().
struct FclParams : recede::collision::FclOptions {
  recede::ConfigNode link_padding_m;  ///< {link_name: metres}; hides the checked map of the base
};

recede::ParamBinding<FclParams> binding() {
  using O = FclParams;
  using NarrowPhase = recede::collision::FclOptions::NarrowPhase;
  return recede::ParamBinding<O>()
      .real("padding_m", &O::padding_m, "m", 0.0, 0.5,
            "safety margin around every robot body (primitives inflated, meshes by distance)")
      .node("link_padding_m", &O::link_padding_m,
            "extra margin per link, {link_name: metres}, added to padding_m")
      .boolean("self_collision", &O::self_collision,
               "check robot self-collision (non-allowed link pairs)")
      .boolean(
          "self_padding", &O::self_padding,
          "apply padding to self-collision pairs too (default: padding is a margin to obstacles)")
      .boolean("use_meshes", &O::use_meshes, "use mesh collision geometry of the robot as BVHs")
      .real("occupancy_threshold", &O::occupancy_threshold, "", 0.5, 0.999,
            "octree cells with occupancy probability >= this are obstacles")
      .real("max_step_m", &O::max_step_m, "m", 0.0, 1.0,
            "motion checks: max Cartesian displacement of any robot point between samples (0: "
            "off)")
      .choice("narrow_phase", &O::narrow_phase,
              {{"gjk", NarrowPhase::kGjk}, {"fcl", NarrowPhase::kFcl}},
              "primitive pairs: recede's allocation-free GJK/EPA, or FCL's libccd (allocates; use "
              "it for an independent check)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  const FclParams params = binding().bind(p);
  recede::collision::FclOptions o = params;
  const recede::ConfigNode& lp = params.link_padding_m;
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
