// scene: octomap — one OctoMap octree file (.bt or .ot) as a Scene obstacle of type octree.
// The file is validated when the scene loads (ConfigError naming it); the Scene carries its
// absolute path, and collision backends (fcl) load it again for their own structures.
#include <recede/octomap/octree_io.hpp>
#include <recede/octomap/scene_params.hpp>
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

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.path("file", "", "OctoMap file: .bt (binary) or .ot (full, with log-odds)", true);
  recede::collision::add_frame_pose_params(s, "octree frame");
  s.string("name", "octomap", "obstacle name (appears in distance results)");
  return s;
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const std::filesystem::path file = p.get_path("file");
  if (!std::filesystem::exists(file))
    p.fail("file", "octree file '" + file.string() + "' does not exist");
  return std::make_unique<OctomapScene>(file, recede::collision::read_frame_pose(p),
                                        p.get_string("name"));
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
