// scene: scene_file — obstacles (primitives, meshes) from a recede scene YAML file.
#include <recede/param_binding.hpp>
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

struct SceneFileOptions {
  std::filesystem::path file;
};

recede::ParamBinding<SceneFileOptions> binding() {
  return recede::ParamBinding<SceneFileOptions>().path(
      "file", &SceneFileOptions::file,
      "scene YAML: {obstacles: [{type, size|radius|length, position, orientation_xyzw}]}", true);
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const SceneFileOptions o = binding().bind(p);
  if (!std::filesystem::exists(o.file))
    p.fail("file", "scene file '" + o.file.string() + "' does not exist");
  return std::make_unique<SceneFile>(o.file);
}

}  // namespace

RECEDE_PLUGIN(scene_file,
              (recede::PluginInfo{.kind = recede::Kind::kScene,
                                  .name = "scene_file",
                                  .version = "1.0.0",
                                  .description = "obstacles from a recede scene YAML file",
                                  .schema = &schema,
                                  .create = &create}))
