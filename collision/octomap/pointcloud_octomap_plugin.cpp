// scene: pointcloud_octomap — a point cloud (PLY or XYZ text) turned into an OctoMap octree by
// ray casting from a sensor origin (occupied end points, free cells along each ray). The octree
// is written to a .bt/.ot file (the Scene is a value type: the octree travels as a file path).
// Where it may be written follows the Registry's OutputPolicy: `output` relative to the run's
// output folder (default <out>/octomap/<cloud stem>.bt), never out of it; an absolute `output`
// only when allowed explicitly; without an output folder, a private temporary folder (mkdtemp);
// in a dry run (`recede validate`) nothing.
#include <recede/error.hpp>
#include <recede/octomap/octree_io.hpp>
#include <recede/octomap/scene_params.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/registry.hpp>
#include <recede/scene_source.hpp>

namespace {

namespace fs = std::filesystem;

class PointCloudScene final : public recede::SceneSource {
 public:
  PointCloudScene(fs::path cloud, recede::collision::PointCloudOctreeOptions options,
                  fs::path output, recede::Pose X_WO, std::string name)
      : cloud_(std::move(cloud)),
        options_(options),
        output_(std::move(output)),
        X_WO_(X_WO),
        name_(std::move(name)) {}

  recede::Scene load() override {
    const auto points = recede::collision::read_point_cloud(cloud_);  // ConfigError naming it
    std::shared_ptr<octomap::OcTree> tree;
    try {
      tree = recede::collision::octree_from_point_cloud(points, options_);
    } catch (const std::invalid_argument& e) {
      throw recede::ConfigError(std::string("cannot build an octree: ") + e.what(),
                                {cloud_.string(), 0, 0});
    }
    const recede::OutputPolicy policy = recede::Registry::instance().output_policy();
    const fs::path out = target(policy);
    if (!policy.dry_run) recede::collision::save_octree(*tree, out);
    recede::Obstacle o;
    o.name = name_;
    o.shape.type = recede::ShapeType::kOctree;
    o.shape.file = out.empty() ? std::string() : fs::absolute(out).lexically_normal().string();
    o.X_WO = X_WO_;
    return recede::Scene({o});
  }

 private:
  /// The file to write (create() has refused what the policy forbids); empty in a dry run
  /// without an output folder.
  fs::path target(const recede::OutputPolicy& policy) const {
    return recede::collision::resolve_output(policy, output_,
                                             fs::path("octomap") / (cloud_.stem().string() + ".bt"),
                                             "recede_octomap_");
  }

  fs::path cloud_;
  recede::collision::PointCloudOctreeOptions options_;
  fs::path output_;
  recede::Pose X_WO_;
  std::string name_;
};

struct PointCloudOctomapOptions {
  fs::path cloud;
  recede::collision::CloudOctreeParams octree;
  std::string output;
  recede::collision::FramePoseParams pose;
  std::string name = "pointcloud";
};

recede::ParamBinding<PointCloudOctomapOptions> binding() {
  using O = PointCloudOctomapOptions;
  return recede::ParamBinding<O>()
      .path("cloud", &O::cloud,
            "point cloud: .ply (ascii/binary) or .xyz/.txt ('x y z' per line) [m]", true)
      .nested(&O::octree, recede::collision::cloud_octree_binding())
      .string("output", &O::output,
              "octree file (.bt/.ot) relative to the run's output folder (empty: "
              "octomap/<cloud stem>.bt); absolute only with --allow-absolute-output")
      .nested(&O::pose, recede::collision::frame_pose_binding("cloud frame"))
      .string("name", &O::name, "obstacle name (appears in distance results)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const PointCloudOctomapOptions o = binding().bind(p);
  if (!fs::exists(o.cloud))
    p.fail("cloud", "point cloud file '" + o.cloud.string() + "' does not exist");
  const recede::collision::PointCloudOctreeOptions octree =
      recede::collision::cloud_octree_options(o.octree, p);
  return std::make_unique<PointCloudScene>(
      o.cloud, octree, recede::collision::checked_output_param(p, "output", o.output, true),
      recede::collision::frame_pose(o.pose, p), o.name);
}

}  // namespace

RECEDE_PLUGIN(pointcloud_octomap,
              (recede::PluginInfo{.kind = recede::Kind::kScene,
                                  .name = "pointcloud_octomap",
                                  .version = "1.1.0",
                                  .description = "point cloud (PLY/XYZ) -> ray-cast OctoMap octree",
                                  .properties = recede::Property::kOctree,
                                  .schema = &schema,
                                  .create = &create}))
