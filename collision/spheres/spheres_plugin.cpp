// collision: spheres — descriptor and factory only.
#include <recede/context.hpp>
#include <recede/plugin_export.hpp>

#include "spheres_backend.hpp"

namespace {

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.path("model", "",
         "sphere model YAML (links: {LINK: [{center: [x,y,z], radius: r}]}, link frames, m)", true);
  s.real("padding_m", 0.0, "m", 0.0, 0.5, "inflate every robot sphere by this margin");
  s.boolean("self_collision", true, "check robot self-collision (non-allowed link pairs)");
  s.boolean("allow_missing_links", false,
            "accept links with collision geometry but no spheres (else a config error)");
  s.string("extra_allowed_pairs", "",
           "comma-separated LINK_A:LINK_B pairs not checked for self-collision (a relaxation "
           "for covering models fatter than the SRDF assumed)");
  s.boolean("batched_motion", true,
            "motion checks 16 (AVX-512) or 8 samples per kernel call (false: one double check per "
            "sample, the same verdicts; for comparisons)");
  s.choice("simd", "auto", {"auto", "avx2", "portable"},
           "float kernel: auto = the widest this CPU runs (AVX-512 16 lanes, AVX2 8, else "
           "portable), avx2 = at most AVX2, portable = baseline ISA (same verdicts; for "
           "comparisons)");
  s.boolean("interval_certificates", true,
            "motion checks certify runs of fine samples at once with inflated spheres (false: "
            "every sample through the kernel; the same verdicts; for comparisons)");
  s.boolean("obstacle_bvh", true,
            "a bounding-volume hierarchy over long obstacle lists (mesh surface boxes, octree "
            "leaves): link groups walk only the boxes near them (false: test every one; the same "
            "verdicts; for comparisons)");
  s.real("mesh_voxel_m", 0.02, "m", 0.001, 1.0,
         "mesh obstacles become boxes hugging their surface: smallest box edge of the "
         "subdivision (larger: fewer, looser boxes)");
  s.real("mesh_slab_m", 0.01, "m", 0.0, 0.1,
         "mesh obstacles: a surface piece within this thickness of an axis plane is one box (0: "
         "only exactly axis-aligned faces)");
  s.integer("cluster_spheres", 8, 1, 512,
            "kernel middle level: a link's spheres are tested in clusters of at most this many, "
            "each behind its bounding sphere (same verdicts; a speed setting)");
  return s;
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  recede::collision::SpheresOptions o;
  o.model = p.get_path("model");
  o.padding_m = p.get_real("padding_m");
  o.self_collision = p.get_bool("self_collision");
  o.allow_missing_links = p.get_bool("allow_missing_links");
  o.batched_motion = p.get_bool("batched_motion");
  o.interval_certificates = p.get_bool("interval_certificates");
  const std::string& simd = p.get_string("simd");
  using Simd = recede::collision::SpheresOptions::Simd;
  o.simd = simd == "avx2" ? Simd::kAvx2 : simd == "portable" ? Simd::kPortable : Simd::kAuto;
  o.obstacle_bvh = p.get_bool("obstacle_bvh");
  o.mesh_voxel_m = p.get_real("mesh_voxel_m");
  o.mesh_slab_m = p.get_real("mesh_slab_m");
  o.cluster_spheres = static_cast<int>(p.get_int("cluster_spheres"));
  const std::string& pairs = p.get_string("extra_allowed_pairs");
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
