// scene: mbm — the obstacles of one MotionBenchMaker problem file (data/mbm/<family>/*.yaml).
#include <recede/mbm/problem.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/scene_source.hpp>

namespace {

class MbmScene final : public recede::SceneSource {
 public:
  explicit MbmScene(std::filesystem::path file) : file_(std::move(file)) {}
  recede::Scene load() override {
    return recede::mbm::problem_scene(recede::mbm::load_problem(file_));
  }

 private:
  std::filesystem::path file_;
};

struct MbmOptions {
  std::filesystem::path file;
};

recede::ParamBinding<MbmOptions> binding() {
  return recede::ParamBinding<MbmOptions>().path(
      "file", &MbmOptions::file,
      "MBM problem YAML (boxes: full sizes; cylinders along z; meshes relative to the mbm folder)",
      true);
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context&) {
  const MbmOptions o = binding().bind(p);
  if (!std::filesystem::exists(o.file))
    p.fail("file", "MBM problem file '" + o.file.string() + "' does not exist");
  return std::make_unique<MbmScene>(o.file);
}

}  // namespace

RECEDE_PLUGIN(mbm, (recede::PluginInfo{.kind = recede::Kind::kScene,
                                       .name = "mbm",
                                       .version = "1.0.0",
                                       .description = "obstacles of a MotionBenchMaker problem",
                                       .properties = recede::Property::kMeshes,
                                       .schema = &schema,
                                       .create = &create}))
