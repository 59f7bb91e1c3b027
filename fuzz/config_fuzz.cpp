// Config text -> ConfigNode (parse_yaml), every typed accessor on every node, and load_config's
// own checks on the text as a file: comment lines "#set KEY=VALUE" in the input become --set
// overrides. Documents with `extends:` are parsed but not loaded (that would read other files).
// Only recede::Error may escape the readers. Built with RECEDE_FUZZ_ROUND_TRIP (the
// config_roundtrip target) it also checks that the emitted YAML parses back to the same text, as
// config.resolved.yaml must.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include <recede/config.hpp>
#include <recede/error.hpp>

#include "fuzz_common.hpp"

namespace {

using recede::ConfigNode;

/// Calls the converting accessors that fit each node's type; a bad value is a ConfigError.
void touch(const ConfigNode& n) {
  auto quiet = [](auto&& f) {
    try {
      f();
    } catch (const recede::Error&) {
    }
  };
  if (n.is_scalar()) {
    quiet([&] { (void)n.as_double(); });
    quiet([&] { (void)n.as_int(); });
    quiet([&] { (void)n.as_bool(); });
    quiet([&] { (void)n.as_path(); });
  } else if (n.is_sequence()) {
    quiet([&] { (void)n.as_double_vector(); });
    quiet([&] { (void)n.as_string_vector(); });
    for (const ConfigNode& e : n.elements()) touch(e);
  } else if (n.is_map()) {
    for (const auto& [key, child] : n.items()) touch(child);
  }
}

/// The checks a pipeline config's top level gets: known keys, with a suggestion for the others.
void check_top_level(const ConfigNode& root) {
  try {
    root.require_keys_in({"schema", "seed", "name", "robot", "planner", "controller", "collision",
                          "scene", "simulator", "task", "validation", "plugin_paths"},
                         "the config");
  } catch (const recede::Error&) {
  }
}

/// The "#set KEY=VALUE" comment lines of the input.
std::vector<std::string> overrides_in(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line) && out.size() < 8;)
    if (line.rfind("#set ", 0) == 0) out.push_back(line.substr(5));
  return out;
}

#ifdef RECEDE_FUZZ_ROUND_TRIP
/// Emitting and re-parsing must succeed and be stable (to_yaml of the re-parsed tree is the same).
void round_trip(const ConfigNode& node) {
  const std::string yaml = node.to_yaml();
  ConfigNode again;
  try {
    again = recede::parse_yaml(yaml, "<fuzz: emitted>");
  } catch (const recede::Error& e) {
    std::fprintf(stderr, "emitted YAML does not parse: %s\n---\n", e.what());
    std::fwrite(yaml.data(), 1, yaml.size(), stderr);  // may hold NUL bytes
    std::abort();
  }
  if (again.to_yaml() != yaml) {
    const std::string second = again.to_yaml();
    std::fprintf(stderr, "emitted YAML changes on re-parse:\n---\n");
    std::fwrite(yaml.data(), 1, yaml.size(), stderr);
    std::fprintf(stderr, "\n---\n");
    std::fwrite(second.data(), 1, second.size(), stderr);
    std::abort();
  }
}
#endif

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = recede::fuzz::as_text(data, size);
  ConfigNode node;
  try {
    node = recede::parse_yaml(text, "<fuzz>");
  } catch (const recede::Error&) {
    return 0;
  }
  touch(node);
  check_top_level(node);
#ifdef RECEDE_FUZZ_ROUND_TRIP
  round_trip(node);
#endif
  if (node.is_map() && node.has("extends")) return 0;
  const recede::fuzz::TempFile file(data, size, ".yaml");
  try {
    const ConfigNode loaded = recede::load_config(file.path(), overrides_in(text));
    touch(loaded);
    check_top_level(loaded);
  } catch (const recede::Error&) {
  }
  return 0;
}
