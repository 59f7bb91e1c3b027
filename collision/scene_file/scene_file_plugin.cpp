// scene: scene_file — obstacles (primitives, meshes) from a recede scene YAML file.
#include <recede/plugin_export.hpp>
#include <recede/scene_source.hpp>

namespace {

class SceneFile final : public recede::SceneSource {
 public:
  explicit SceneFile(std::filesystem::path file) : file_(std::move(file)) {}
  recede::Scene load() override { return recede::load_scene_file(file_); }

 private:
  std::filesystem::path file_;
};

recede::ParamSchema schema() {
  recede::ParamSchema s;
  s.path("file", "",
         "scene YAML: {obstacles: [{type, size|radius|length, position, orientation_xyzw}]}", true);
  return s;
}

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const std::filesystem::path file = p.get_path("file");
  if (!std::filesystem::exists(file))
    p.fail("file", "scene file '" + file.string() + "' does not exist");
  return std::make_unique<SceneFile>(file);
}

}  // namespace

RECEDE_PLUGIN(scene_file,
              (recede::PluginInfo{.kind = recede::Kind::kScene,
                                  .name = "scene_file",
                                  .version = "1.0.0",
                                  .description = "obstacles from a recede scene YAML file",
                                  .schema = &schema,
                                  .create = &create}))
