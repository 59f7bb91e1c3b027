// collision: spheres — descriptor and factory only.
#include <string>

#include <recede/context.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>

#include "spheres_backend.hpp"

namespace {

/// SpheresOptions plus the YAML form of extra_allowed_pairs, parsed into pairs in create().
struct SpheresParams : recede::collision::SpheresOptions {
  std::string extra_allowed_pairs;  ///< "A:B,C:D"; hides the parsed pairs of the base
};

recede::ParamBinding<SpheresParams> binding() {
  using O = SpheresParams;
  using Simd = recede::collision::SpheresOptions::Simd;
  return recede::ParamBinding<O>()
      .path("model", &O::model,
            "sphere model YAML (links: {LINK: [{center: [x,y,z], radius: r}]}, link frames, m)",
            true)
      .real("padding_m", &O::padding_m, "m", 0.0, 0.5, "inflate every robot sphere by this margin")
      .boolean("self_collision", &O::self_collision,
               "check robot self-collision (non-allowed link pairs)")
      .boolean("allow_missing_links", &O::allow_missing_links,
               "accept links with collision geometry but no spheres (else a config error)")
      .string("extra_allowed_pairs", &O::extra_allowed_pairs,
              "comma-separated LINK_A:LINK_B pairs not checked for self-collision (a relaxation "
              "for covering models fatter than the SRDF assumed)")
      .boolean("batched_motion", &O::batched_motion,
               "motion checks 16 (AVX-512) or 8 samples per kernel call (false: one double check "
               "per sample, the same verdicts; for comparisons)")
      .choice("simd", &O::simd,
              {{"auto", Simd::kAuto}, {"avx2", Simd::kAvx2}, {"portable", Simd::kPortable}},
              "float kernel: auto = the widest this CPU runs (AVX-512 16 lanes, AVX2 8, else "
              "portable), avx2 = at most AVX2, portable = baseline ISA (same verdicts; for "
              "comparisons)")
      .boolean("interval_certificates", &O::interval_certificates,
               "motion checks certify runs of fine samples at once with inflated spheres (false: "
               "every sample through the kernel; the same verdicts; for comparisons)")
      .boolean("obstacle_bvh", &O::obstacle_bvh,
               "a bounding-volume hierarchy over long obstacle lists (mesh surface boxes, octree "
               "leaves): link groups walk only the boxes near them (false: test every one; the "
               "same verdicts; for comparisons)")
      .real("mesh_voxel_m", &O::mesh_voxel_m, "m", 0.001, 1.0,
            "mesh obstacles become boxes hugging their surface: smallest box edge of the "
            "subdivision (larger: fewer, looser boxes)")
      .real("mesh_slab_m", &O::mesh_slab_m, "m", 0.0, 0.1,
            "mesh obstacles: a surface piece within this thickness of an axis plane is one box "
            "(0: only exactly axis-aligned faces)")
      .integer("cluster_spheres", &O::cluster_spheres, 1, 512,
               "kernel middle level: a link's spheres are tested in clusters of at most this "
               "many, each behind its bounding sphere (same verdicts; a speed setting)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  const SpheresParams params = binding().bind(p);
  recede::collision::SpheresOptions o = params;
  const std::string& pairs = params.extra_allowed_pairs;
  std::size_t start = 0;
  while (start < pairs.size()) {
    std::size_t end = pairs.find(',', start);
    if (end == std::string::npos) end = pairs.size();
    const std::string item = pairs.substr(start, end - start);
    const auto colon = item.find(':');
    if (colon == std::string::npos)
      p.fail("extra_allowed_pairs", "expected LINK_A:LINK_B, got '" + item + "'");
    o.extra_allowed_pairs.emplace_back(item.substr(0, colon), item.substr(colon + 1));
    start = end + 1;
  }
  return std::make_unique<recede::collision::SpheresChecker>(context.robot(), context.scene(), o);
}

}  // namespace

RECEDE_PLUGIN(spheres,
              (recede::PluginInfo{
                  .kind = recede::Kind::kCollision,
                  .name = "spheres",
                  .version = "1.0.0",
                  .description =
                      "robot as covering spheres vs primitive obstacles (SoA, batched, early exit)",
                  .properties = recede::Property::kSelfCollision | recede::Property::kBatch,
                  .schema = &schema,
                  .create = &create}))
