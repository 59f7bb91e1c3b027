#pragma once
// Cases for every kind: metadata, ABI, parameter schema, default construction, refusal of invalid
// parameters, construct/destroy without memory growth. (Determinism is per kind: see the kind
// suites.)
#include <fstream>
#include <malloc.h>
#include <optional>
#include <regex>
#include <set>
#include <unistd.h>

#include <recede/abi_layout.hpp>
#include <recede/conformance/harness.hpp>

namespace recede::conformance {

/// Resident set size of this process [MB] (Linux /proc/self/statm).
inline double resident_mb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

/// One file of a scene plugin's own format, from a fixtures manifest.
struct SceneFixture {
  std::filesystem::path file;  ///< absolute, or relative to the working folder
  ConfigNode params;           ///< extra parameters for this file (a map, or null)
  int obstacles = -1;          ///< reference files: the obstacle count the scene must have
  /// Malformed files: where the error must point: "line" (ConfigError with a line) or "byte"
  /// (binary formats: the message names the byte offset, "byte N").
  std::string position = "line";
};

/// A scene plugin's fixtures manifest (fixtures.yaml):
///   reference: [{file: F, obstacles: N, params: {...}}, ...]   # must load, N obstacles
///   malformed: [{file: F, position: line|byte, params: {...}}, ...]  # ConfigError with a position
/// File paths are relative to the manifest's folder (absolute paths are kept).
struct SceneFixtures {
  std::filesystem::path manifest;
  std::vector<SceneFixture> reference, malformed;
};

/// The subject's manifest: <scene_fixtures>/<plugin name>/fixtures.yaml, else
/// <scene_fixtures>/fixtures.yaml; nullopt when neither exists (then the suite writes recede
/// scene YAML files). A manifest that exists but is invalid throws its ConfigError.
inline std::optional<SceneFixtures> scene_fixtures(const Harness& h) {
  namespace fs = std::filesystem;
  const fs::path root = h.options().scene_fixtures;
  if (root.empty()) return std::nullopt;
  fs::path manifest = root / h.subject().name / "fixtures.yaml";
  if (!fs::exists(manifest)) manifest = root / "fixtures.yaml";
  if (!fs::exists(manifest)) return std::nullopt;
  const ConfigNode doc = load_yaml_file(manifest);
  doc.require_keys_in({"reference", "malformed", "notes"}, "a scene fixtures manifest");
  SceneFixtures out;
  out.manifest = manifest;
  auto read = [&](const char* key, std::vector<SceneFixture>& list, bool reference) {
    const ConfigNode* seq = doc.find(key);
    if (seq == nullptr) return;
    for (const ConfigNode& e : seq->elements()) {
      e.require_keys_in({"file", "obstacles", "params", "position", "notes"}, "a scene fixture");
      SceneFixture f;
      const fs::path file = e.at("file").as_path();
      f.file = file.is_absolute() ? file : (manifest.parent_path() / file).lexically_normal();
      if (const ConfigNode* p = e.find("params")) {
        if (!p->is_map()) p->fail("params must be a map of the plugin's parameters");
        f.params = *p;
      }
      if (reference) {
        if (!e.has("obstacles"))
          e.fail("a reference fixture needs 'obstacles' (the expected count)");
        f.obstacles = static_cast<int>(e.at("obstacles").as_int());
      }
      if (const ConfigNode* p = e.find("position")) {
        f.position = p->scalar();
        if (f.position != "line" && f.position != "byte")
          p->fail("position: expected line or byte");
      }
      list.push_back(std::move(f));
    }
  };
  read("reference", out.reference, true);
  read("malformed", out.malformed, false);
  if (out.reference.empty())
    throw ConfigError("a scene fixtures manifest needs at least one reference file",
                      {manifest.string(), 0, 0});
  return out;
}

/// Parameters for constructing the subject: a scene plugin gets its first reference fixture (with
/// that fixture's parameters), or a reference scene file in recede's format.
inline ConfigNode subject_params(Harness& h) {
  std::filesystem::path file;
  ConfigNode extra;
  if (h.subject().kind == Kind::kScene) {
    if (const auto fx = scene_fixtures(h)) {
      file = fx->reference.front().file;
      extra = fx->reference.front().params;
    } else {
      file = h.scratch("boxes.yaml");
      write_scene_file(reference_scene(SceneId::kBoxes), file);
    }
  }
  ConfigNode m = h.default_params(file);
  if (extra.is_map())
    for (const auto& [k, v] : extra.items()) m.set(k, v);
  return m;
}

namespace detail {
template <class T>
bool make_typed(Harness& h, const ConfigNode& params, const Scene& scene) {
  PluginPtr<T> p = h.make<T>(params, scene);
  return static_cast<bool>(p);
}
}  // namespace detail

/// Creates and destroys the subject through its kind's interface; false if no object came back.
inline bool construct_once(Harness& h, const ConfigNode& params, const Scene& scene = {}) {
  switch (h.subject().kind) {
    case Kind::kPlanner:
      return detail::make_typed<Planner>(h, params, scene);
    case Kind::kController:
      return detail::make_typed<Controller>(h, params, scene);
    case Kind::kCollision:
      return detail::make_typed<CollisionChecker>(h, params, scene);
    case Kind::kScene:
      return detail::make_typed<SceneSource>(h, params, scene);
    case Kind::kSimulator:
      return detail::make_typed<Simulator>(h, params, scene);
  }
  return false;
}

inline CaseResult case_metadata(Harness& h) {
  const PluginRecord& r = h.subject();
  std::string problems;
  auto problem = [&](const std::string& p) { problems += (problems.empty() ? "" : "; ") + p; };
  if (!std::regex_match(r.name, std::regex("[a-z][a-z0-9_]*(\\.[A-Za-z0-9_]+)*")))
    problem("name '" + r.name + "' is not lower_snake_case (family.Member allowed)");
  if (!std::regex_match(r.version, std::regex("(0|[1-9][0-9]*)\\.(0|[1-9][0-9]*)\\.(0|[1-9][0-9]*)"
                                              "(-[0-9A-Za-z.-]+)?(\\+[0-9A-Za-z.-]+)?")))
    problem("version '" + r.version + "' is not a semantic version MAJOR.MINOR.PATCH");
  if (r.description.empty()) problem("empty description");
  ParamSchema schema;
  try {
    schema = r.descriptor->schema();
  } catch (const std::exception& e) {
    return fail(std::string("schema() threw: ") + e.what());
  }
  std::set<std::string> names;
  for (const auto& s : schema.specs()) {
    const std::string where = "parameter '" + s.name + "'";
    if (s.name.empty()) {
      problem("a parameter has no name");
      continue;
    }
    if (!names.insert(s.name).second) problem(where + " declared twice");
    if (!std::regex_match(s.name, std::regex("[a-z][a-z0-9_]*")))
      problem(where + ": name is not lower_snake_case");
    if (s.doc.empty()) problem(where + ": no doc line");
  }
  // Ranges, choices and defaults as the registry checks them (a defect is a plugin error there).
  for (const auto& d : schema_defects(schema, r.name)) problem(d);
  if (!problems.empty()) return fail(problems);
  return pass(std::to_string(schema.specs().size()) + " parameters, version " + r.version);
}

inline CaseResult case_abi(Harness& h) {
  const Descriptor* d = h.subject().descriptor;
  if (d->abi_version != kAbiVersion)
    return fail("ABI mismatch: plugin " + std::to_string(d->abi_version) + ", core " +
                std::to_string(kAbiVersion));
  if (d->descriptor_size != sizeof(Descriptor) || d->layout != layout_tag())
    return fail("layout mismatch (descriptor size or layout tag)");
  return pass("ABI " + std::to_string(d->abi_version));
}

inline CaseResult case_default_construct(Harness& h) {
  const ConfigNode params = subject_params(h);
  if (!construct_once(h, params)) return fail("the factory returned no object");
  return pass();
}

/// One invalid value per parameter: wrong type, out of range (each finite bound), plus an
/// unknown key. Each must be refused with a recede::Error whose message names the parameter.
inline CaseResult case_invalid_params(Harness& h) {
  const ConfigNode base = subject_params(h);
  struct Bad {
    std::string key, yaml, what;
  };
  std::vector<Bad> bad;
  auto num = [](double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  const ParamSchema sch = h.schema();
  for (const auto& s : sch.specs()) {
    switch (s.type) {
      case ParamType::kBool:
        bad.push_back({s.name, "not_a_bool", "wrong type"});
        break;
      case ParamType::kInt:
        bad.push_back({s.name, "not_a_number", "wrong type"});
        bad.push_back({s.name, "1.5", "not an integer"});
        break;
      case ParamType::kReal:
        bad.push_back({s.name, "not_a_number", "wrong type"});
        break;
      case ParamType::kRealVector:
        bad.push_back({s.name, "{a: 1}", "wrong type"});
        break;
      case ParamType::kChoice:
        bad.push_back({s.name, "no_such_choice_xyz", "not a choice"});
        break;
      case ParamType::kString:
      case ParamType::kPath:
        bad.push_back({s.name, "[1, 2]", "wrong type"});
        break;
      case ParamType::kNode:
        bad.push_back({s.name, "[1, 2]", "wrong type"});
        break;
    }
    const bool numeric = s.type == ParamType::kReal || s.type == ParamType::kInt;
    const bool vec = s.type == ParamType::kRealVector;
    const int n = s.length > 0 ? s.length : 1;
    auto value = [&](double v) {
      if (!vec) return num(v);
      std::string y = "[";
      for (int i = 0; i < n; ++i) y += (i ? ", " : "") + num(v);
      return y + "]";
    };
    if (numeric || vec) {
      const double span = std::isfinite(s.max - s.min) ? std::max(1.0, s.max - s.min) : 1.0;
      if (std::isfinite(s.min)) {
        double v = s.min - 0.5 * span;
        if (s.type == ParamType::kInt)
          v = std::abs(s.min) < 1e15 ? std::floor(s.min) - 1 : 2 * s.min;
        bad.push_back({s.name, value(v), "below its minimum"});
      }
      if (std::isfinite(s.max)) {
        double v = s.max + 0.5 * span;
        if (s.type == ParamType::kInt)
          v = std::abs(s.max) < 1e15 ? std::ceil(s.max) + 1 : 2 * s.max;
        bad.push_back({s.name, value(v), "above its maximum"});
      }
    }
  }
  bad.push_back({"no_such_parameter_xyz", "1", "unknown key"});
  int refused = 0;
  for (const auto& b : bad) {
    ConfigNode p = base;
    p.set(b.key, parse_yaml(b.yaml, "<conformance " + b.key + ">"));
    try {
      const bool made = construct_once(h, p);
      return fail("parameter '" + b.key + "' = " + b.yaml + " (" + b.what + ") was accepted" +
                  (made ? "" : " (no object, no error)"));
    } catch (const Error& e) {
      if (std::string(e.what()).find(b.key) == std::string::npos)
        return fail("parameter '" + b.key + "' = " + b.yaml + " (" + b.what +
                    ") was refused, but the message does not name it: " + e.what());
      ++refused;
    } catch (const std::exception& e) {
      return fail("parameter '" + b.key + "' = " + b.yaml + " (" + b.what +
                  ") threw a non-recede exception: " + e.what());
    }
  }
  return pass(std::to_string(refused) + " invalid values refused with the parameter named");
}

inline CaseResult case_lifecycle_memory(Harness& h) {
  const ConfigNode params = subject_params(h);
  const Scene scene = reference_scene(SceneId::kBoxes);
  for (int i = 0; i < 5; ++i)
    construct_once(h, params, scene);  // warm-up (caches, first-use allocations)
  malloc_trim(0);
  const double before = resident_mb();
  for (int i = 0; i < 100; ++i)
    if (!construct_once(h, params, scene)) return fail("the factory returned no object");
  malloc_trim(0);
  const double growth = resident_mb() - before;
  char msg[128];
  std::snprintf(msg, sizeof msg, "RSS growth after 100 construct/destroy: %.2f MB (limit %.1f MB)",
                growth, h.options().rss_growth_limit_mb);
  return growth > h.options().rss_growth_limit_mb ? fail(msg) : pass(msg);
}

}  // namespace recede::conformance
