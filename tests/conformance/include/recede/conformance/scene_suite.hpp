#pragma once
// Scene-source cases (for plugins that read a file: a path parameter). Without fixtures the suite
// writes recede scene YAML files: the reference scenes must load with the right obstacles, and a
// malformed file must give a ConfigError with a line. A plugin that reads another format (an MBM
// problem, an OctoMap .bt, a point cloud) is given its own files by a fixtures manifest
// (`recede conformance --scene-fixtures DIR`, see SceneFixtures in common_suite.hpp): each
// reference file must load with the stated obstacle count and well-formed obstacles, each
// malformed file must give a ConfigError naming the file and a position (a line, or for binary
// formats a byte offset).
#include <regex>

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
                             const std::filesystem::path& file, const ConfigNode& extra = {}) {
  ConfigNode p = h.default_params(file);
  p.set(param, ConfigNode::make_scalar(file.string(), {"<conformance>", 0, 0}, param));
  if (extra.is_map())
    for (const auto& [k, v] : extra.items()) p.set(k, v);
  auto source = h.make<SceneSource>(p);
  return source->load();
}

/// Empty when every obstacle is well-formed (finite pose, rotation, positive sizes, files exist).
inline std::string check_obstacles(const Scene& scene) {
  for (std::size_t i = 0; i < scene.obstacles().size(); ++i) {
    const Obstacle& o = scene.obstacles()[i];
    const std::string who = "obstacle " + std::to_string(i) + " ('" + o.name + "')";
    if (!o.X_WO.p.allFinite() || !o.X_WO.R.allFinite() ||
        (o.X_WO.R * o.X_WO.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6)
      return who + ": pose is not finite or not a rotation";
    switch (o.shape.type) {
      case ShapeType::kBox:
        if (!(o.shape.size.minCoeff() > 0)) return who + ": box size not positive";
        break;
      case ShapeType::kSphere:
        if (!(o.shape.radius > 0)) return who + ": sphere radius not positive";
        break;
      case ShapeType::kCylinder:
      case ShapeType::kCapsule:
        if (!(o.shape.radius > 0) || !(o.shape.length > 0))
          return who + ": radius or length not positive";
        break;
      default:
        if (o.shape.file.empty() || !std::filesystem::exists(o.shape.file))
          return who + ": its file '" + o.shape.file + "' does not exist";
        break;
    }
  }
  return {};
}

inline CaseResult case_scene_reference_files(Harness& h) {
  const std::string param = scene_path_param(h);
  if (param.empty()) return skip("no path parameter: not a file-based scene source");
  if (const auto fx = scene_fixtures(h)) {
    int count = 0;
    for (const SceneFixture& f : fx->reference) {
      Scene got;
      try {
        got = load_scene_with(h, param, f.file, f.params);
      } catch (const std::exception& e) {
        return fail("reference fixture '" + f.file.string() + "' did not load: " + e.what());
      }
      if (static_cast<int>(got.obstacles().size()) != f.obstacles)
        return fail("reference fixture '" + f.file.string() +
                    "': " + std::to_string(got.obstacles().size()) +
                    " obstacles, the manifest says " + std::to_string(f.obstacles));
      const std::string bad = check_obstacles(got);
      if (!bad.empty()) return fail("reference fixture '" + f.file.string() + "': " + bad);
      count += f.obstacles;
    }
    return pass(std::to_string(count) + " obstacles in " + std::to_string(fx->reference.size()) +
                " reference fixtures (" + fx->manifest.string() + ")");
  }
  int count = 0;
  for (SceneId id : {SceneId::kEmpty, SceneId::kBoxes, SceneId::kShelf, SceneId::kClosed}) {
    const Scene want = reference_scene(id);
    const auto file = h.scratch(std::string(to_string(id)) + ".yaml");
    write_scene_file(want, file);
    Scene got;
    try {
      got = load_scene_with(h, param, file);
    } catch (const std::exception& e) {
      return fail(std::string("recede scene file '") + to_string(id) + ".yaml' did not load (a " +
                  "plugin that reads another format needs --scene-fixtures): " + e.what());
    }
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

/// Empty when `e` is the error a malformed `file` must give (names it, with a position).
inline std::string check_malformed_error(const ConfigError& e, const std::filesystem::path& file,
                                         const std::string& position) {
  const std::string what = e.what();
  const std::string name = file.filename().string();
  if (e.mark().file.find(name) == std::string::npos && what.find(name) == std::string::npos)
    return "the error does not name the file: " + what;
  if (position == "byte") {
    if (e.mark().line <= 0 && !std::regex_search(what, std::regex("byte [0-9]+")))
      return "the error gives neither a line nor a byte offset: " + what;
  } else if (e.mark().line <= 0) {
    return "ConfigError without a line: " + what;
  }
  return {};
}

inline CaseResult case_scene_malformed(Harness& h) {
  const std::string param = scene_path_param(h);
  if (param.empty()) return skip("no path parameter: not a file-based scene source");
  std::vector<SceneFixture> files;
  const auto fx = scene_fixtures(h);
  if (fx) {
    if (fx->malformed.empty())
      return fail("the fixtures manifest '" + fx->manifest.string() + "' lists no malformed files");
    files = fx->malformed;
  } else {
    const std::vector<std::pair<std::string, std::string>> texts = {
        {"syntax", "obstacles:\n  - {name: a, type: box, size: [0.1, 0.1, 0.1]\n  - oops: [\n"},
        {"negative_size",
         "obstacles:\n  - {name: a, type: box, size: [0.1, -0.1, 0.1], position: [0, 0, 0]}\n"},
        {"unknown_type", "obstacles:\n  - name: a\n    type: teapot\n    position: [0, 0, 0]\n"}};
    for (const auto& [name, text] : texts) {
      SceneFixture f;
      f.file = h.scratch("malformed_" + name + ".yaml");
      std::ofstream(f.file) << text;
      files.push_back(f);
    }
  }
  for (const SceneFixture& f : files) {
    const std::string name = f.file.filename().string();
    try {
      (void)load_scene_with(h, param, f.file, f.params);
      return fail("malformed file '" + name + "' was accepted");
    } catch (const ConfigError& e) {
      const std::string bad = check_malformed_error(e, f.file, f.position);
      if (!bad.empty()) return fail("malformed file '" + name + "': " + bad);
    } catch (const std::exception& e) {
      return fail("malformed file '" + name + "': not a ConfigError: " + e.what());
    }
  }
  return pass(std::to_string(files.size()) + " malformed files refused with ConfigError naming " +
              "the file and a position" + (fx ? " (" + fx->manifest.string() + ")" : ""));
}

inline bool same_obstacle(const Obstacle& a, const Obstacle& b) {
  return a.name == b.name && a.shape.type == b.shape.type && a.X_WO.p == b.X_WO.p &&
         a.X_WO.R == b.X_WO.R && a.shape.size == b.shape.size && a.shape.radius == b.shape.radius &&
         a.shape.length == b.shape.length && a.shape.file == b.shape.file;
}

inline CaseResult case_scene_determinism(Harness& h) {
  const std::string param = scene_path_param(h);
  if (param.empty()) return skip("no path parameter");
  std::filesystem::path file;
  ConfigNode extra;
  if (const auto fx = scene_fixtures(h)) {
    file = fx->reference.front().file;
    extra = fx->reference.front().params;
  } else {
    file = h.scratch("shelf.yaml");
    write_scene_file(reference_scene(SceneId::kShelf), file);
  }
  const Scene a = load_scene_with(h, param, file, extra),
              b = load_scene_with(h, param, file, extra);
  if (a.obstacles().size() != b.obstacles().size()) return fail("two loads differ");
  for (std::size_t i = 0; i < a.obstacles().size(); ++i)
    if (!same_obstacle(a.obstacles()[i], b.obstacles()[i]))
      return fail("two loads differ at obstacle " + std::to_string(i));
  return pass(std::to_string(a.obstacles().size()) + " identical obstacles in two loads");
}

}  // namespace recede::conformance
