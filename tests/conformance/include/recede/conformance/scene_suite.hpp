#pragma once
// Scene-source cases (for plugins that read a file: a path parameter): the reference scenes load
// with the right obstacles; a malformed file gives a ConfigError with a position.
#include <recede/conformance/common_suite.hpp>

namespace recede::conformance {

/// The first path parameter of the subject, or "" (then the file cases are skipped).
inline std::string scene_path_param(Harness& h) {
  const ParamSchema sch = h.schema();
  for (const auto& s : sch.specs())
    if (s.type == ParamType::kPath) return s.name;
  return {};
}

inline Scene load_scene_with(Harness& h, const std::string& param,
                             const std::filesystem::path& file) {
  ConfigNode p = h.default_params(file);
  p.set(param, ConfigNode::make_scalar(file.string(), {"<conformance>", 0, 0}, param));
  auto source = h.make<SceneSource>(p);
  return source->load();
}

inline CaseResult case_scene_reference_files(Harness& h) {
  const std::string param = scene_path_param(h);
  if (param.empty()) return skip("no path parameter: not a file-based scene source");
  int count = 0;
  for (SceneId id : {SceneId::kEmpty, SceneId::kBoxes, SceneId::kShelf, SceneId::kClosed}) {
    const Scene want = reference_scene(id);
    const auto file = h.scratch(std::string(to_string(id)) + ".yaml");
    write_scene_file(want, file);
    const Scene got = load_scene_with(h, param, file);
    if (got.obstacles().size() != want.obstacles().size())
      return fail(std::string(to_string(id)) + ": " + std::to_string(got.obstacles().size()) +
                  " obstacles, expected " + std::to_string(want.obstacles().size()));
    for (std::size_t i = 0; i < want.obstacles().size(); ++i) {
      const Obstacle& a = got.obstacles()[i];
      const Obstacle& b = want.obstacles()[i];
      if (a.shape.type != b.shape.type || (a.X_WO.p - b.X_WO.p).norm() > 1e-6 ||
          (a.X_WO.R - b.X_WO.R).norm() > 1e-6 || (a.shape.size - b.shape.size).norm() > 1e-6 ||
          std::abs(a.shape.radius - b.shape.radius) > 1e-6)
        return fail(std::string(to_string(id)) + ": obstacle " + std::to_string(i) + " ('" +
                    b.name + "') differs");
    }
    count += static_cast<int>(want.obstacles().size());
  }
  return pass(std::to_string(count) + " obstacles in 4 reference files");
}

inline CaseResult case_scene_malformed(Harness& h) {
  const std::string param = scene_path_param(h);
  if (param.empty()) return skip("no path parameter: not a file-based scene source");
  const std::vector<std::pair<std::string, std::string>> files = {
      {"syntax", "obstacles:\n  - {name: a, type: box, size: [0.1, 0.1, 0.1]\n  - oops: [\n"},
      {"negative_size",
       "obstacles:\n  - {name: a, type: box, size: [0.1, -0.1, 0.1], position: [0, 0, 0]}\n"},
      {"unknown_type", "obstacles:\n  - name: a\n    type: teapot\n    position: [0, 0, 0]\n"}};
  for (const auto& [name, text] : files) {
    const auto file = h.scratch("malformed_" + name + ".yaml");
    std::ofstream(file) << text;
    try {
      (void)load_scene_with(h, param, file);
      return fail("malformed file '" + name + "' was accepted");
    } catch (const ConfigError& e) {
      if (e.mark().line <= 0)
        return fail("malformed file '" + name + "': ConfigError without a line: " + e.what());
    } catch (const std::exception& e) {
      return fail("malformed file '" + name + "': not a ConfigError: " + e.what());
    }
  }
  return pass("3 malformed files refused with ConfigError file:line");
}

inline CaseResult case_scene_determinism(Harness& h) {
  const std::string param = scene_path_param(h);
  if (param.empty()) return skip("no path parameter");
  const auto file = h.scratch("shelf.yaml");
  write_scene_file(reference_scene(SceneId::kShelf), file);
  const Scene a = load_scene_with(h, param, file), b = load_scene_with(h, param, file);
  if (a.obstacles().size() != b.obstacles().size()) return fail("two loads differ");
  for (std::size_t i = 0; i < a.obstacles().size(); ++i)
    if (a.obstacles()[i].X_WO.p != b.obstacles()[i].X_WO.p) return fail("two loads differ");
  return pass();
}

}  // namespace recede::conformance
