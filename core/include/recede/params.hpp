#pragma once
// Plugin parameters: one ParamSchema declaration gives validation, defaults, ranges, units and the
// `recede plugins NAME` listing. Params holds values already checked against the schema.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <recede/config.hpp>

namespace recede {

enum class ParamType { kBool, kInt, kReal, kString, kPath, kRealVector, kChoice, kNode };
const char* to_string(ParamType type) noexcept;

/// One parameter: name, type, default (YAML text; empty with required=true means no default),
/// unit (SI, e.g. "s", "rad", "m"), inclusive range for numbers (and for every vector entry),
/// allowed values for kChoice, and a one-line description.
struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kReal;
  std::string default_value;
  std::string unit;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;
  std::string doc;
  bool required = false;
  /// For kRealVector: required length (0 = any).
  int length = 0;
};

class ParamSchema final {
 public:
  ParamSchema& add(ParamSpec spec);
  ParamSchema& real(std::string name, double def, std::string unit, double min, double max,
                    std::string doc);
  ParamSchema& integer(std::string name, std::int64_t def, double min, double max, std::string doc);
  ParamSchema& boolean(std::string name, bool def, std::string doc);
  ParamSchema& string(std::string name, std::string def, std::string doc);
  ParamSchema& path(std::string name, std::string def, std::string doc, bool required = false);
  ParamSchema& choice(std::string name, std::string def, std::vector<std::string> choices,
                      std::string doc);
  ParamSchema& reals(std::string name, std::string def_yaml, std::string unit, double min,
                     double max, std::string doc, int length = 0);
  /// A free-form sub-tree (e.g. an inner plugin's parameters), checked by the plugin itself.
  ParamSchema& node(std::string name, std::string doc);

  /// A parameter that no longer exists: a config that still sets it gets a ConfigError naming it
  /// with `message` (e.g. that it had no effect, or what replaces it). Not one of specs().
  ParamSchema& removed(std::string name, std::string message);

  const std::vector<ParamSpec>& specs() const noexcept { return specs_; }
  const ParamSpec* find(std::string_view name) const;
  /// The message of a removed() parameter; nullptr when `name` was not removed.
  const std::string* removed_message(std::string_view name) const;

 private:
  std::vector<ParamSpec> specs_;
  std::vector<std::pair<std::string, std::string>> removed_;  ///< name, message
};

using ParamValue =
    std::variant<bool, std::int64_t, double, std::string, std::vector<double>, ConfigNode>;

/// Validated parameter values. Getters throw std::logic_error on a name the schema lacks or a
/// type mismatch (a plugin bug, not a user error).
class Params final {
 public:
  bool get_bool(std::string_view name) const;
  std::int64_t get_int(std::string_view name) const;
  double get_real(std::string_view name) const;
  const std::string& get_string(std::string_view name) const;  // kString, kChoice, kPath
  std::filesystem::path get_path(std::string_view name) const;
  const std::vector<double>& get_reals(std::string_view name) const;
  const ConfigNode& get_node(std::string_view name) const;
  bool was_set(std::string_view name) const;  // given in the config (not defaulted)
  /// Where the value came from (the default's mark is the params block).
  const SourceMark& mark(std::string_view name) const;
  /// ConfigError for a semantic problem with one parameter (plugin-side checks).
  [[noreturn]] void fail(std::string_view name, const std::string& message) const;
  const std::string& plugin() const noexcept { return plugin_; }
  /// The values as YAML (for config.resolved.yaml).
  ConfigNode to_node() const;

 private:
  struct Entry {
    ParamValue value;
    SourceMark mark;
    std::string path;
    bool set = false;
  };
  const Entry& entry(std::string_view name) const;
  std::map<std::string, Entry, std::less<>> values_;
  std::string plugin_;
  friend Params validate_params(const ParamSchema&, const ConfigNode&, std::string_view);
};

/// Checks `params` (a map or null) against `schema`: unknown keys (with "did you mean"), removed
/// keys (with their message), wrong types, out-of-range or non-finite numbers, missing required
/// values. Errors are ConfigError naming file:line:column, the key path and the plugin.
Params validate_params(const ParamSchema& schema, const ConfigNode& params,
                       std::string_view plugin_name);

}  // namespace recede
