// scene: octomap — one OctoMap octree file (.bt or .ot) as a Scene obstacle of type octree.
// The file is validated when the scene loads (ConfigError naming it); the Scene carries its
// absolute path, and collision backends (fcl) load it again for their own structures.
#include <recede/octomap/octree_io.hpp>
#include <recede/octomap/scene_params.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/scene_source.hpp>

namespace {

class OctomapScene final : public recede::SceneSource {
 public:
  OctomapScene(std::filesystem::path file, recede::Pose X_WO, std::string name)
      : file_(std::move(file)), X_WO_(X_WO), name_(std::move(name)) {}
  recede::Scene load() override {
    (void)recede::collision::load_octree(file_);  // throws ConfigError on a bad file
    recede::Obstacle o;
    o.name = name_;
    o.shape.type = recede::ShapeType::kOctree;
    o.shape.file = std::filesystem::absolute(file_).lexically_normal().string();
    o.X_WO = X_WO_;
    return recede::Scene({o});
  }

 private:
  std::filesystem::path file_;
  recede::Pose X_WO_;
  std::string name_;
};

struct OctomapOptions {
  std::filesystem::path file;
  recede::collision::FramePoseParams pose;
  std::string name = "octomap";
};

recede::ParamBinding<OctomapOptions> binding() {
  return recede::ParamBinding<OctomapOptions>()
      .path("file", &OctomapOptions::file,
            "OctoMap file: .bt (binary) or .ot (full, with log-odds)", true)
      .nested(&OctomapOptions::pose, recede::collision::frame_pose_binding("octree frame"))
      .string("name", &OctomapOptions::name, "obstacle name (appears in distance results)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const OctomapOptions o = binding().bind(p);
  if (!std::filesystem::exists(o.file))
    p.fail("file", "octree file '" + o.file.string() + "' does not exist");
  return std::make_unique<OctomapScene>(o.file, recede::collision::frame_pose(o.pose, p), o.name);
}

}  // namespace

RECEDE_PLUGIN(octomap,
              (recede::PluginInfo{.kind = recede::Kind::kScene,
                                  .name = "octomap",
                                  .version = "1.0.0",
                                  .description = "an OctoMap octree file (.bt/.ot) as one obstacle",
                                  .properties = recede::Property::kOctree,
                                  .schema = &schema,
                                  .create = &create}))
