#pragma once
// The `recede` subcommands, apart from CLI parsing (CLI11 stays in main.cpp).
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace recede {
class ConfigNode;
class ParamSchema;
}

namespace recede::cli {

struct RunArgs {
  std::string config;
  std::string out_dir = "out";
  std::vector<std::string> overrides;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
  bool no_isolation = false;           ///< run the pipeline in this process (isolation.hpp)
  bool allow_absolute_output = false;  ///< plugins may write outside the out folder
};

int run(const RunArgs& args);
int validate(const std::string& config, const std::vector<std::string>& overrides);

/// The trust boundary for a config's `plugin_paths` (folders whose libraries would be loaded):
/// without the opt-in (--allow-config-plugin-paths, RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1) the
/// Registry refuses extra folders other than `cli_paths` (the command's --plugin-path values).
void set_plugin_path_trust(bool allow_flag, const std::vector<std::string>& cli_paths);
/// ConfigError (exit 2) at the key when `config` names plugin folders without the opt-in.
void check_config_plugin_paths(const ConfigNode& config);
/// Whether absolute plugin outputs are allowed: the flag, or RECEDE_ALLOW_ABSOLUTE_OUTPUT=1.
bool absolute_output_allowed(bool allow_flag);
/// `recede plugins [NAME] [--markdown]`: the list, one plugin's schema, or (--markdown) the plugin
/// part of docs/config_reference.md (library file names only, so the text is machine-independent).
struct PluginsArgs {
  std::string name;  ///< empty = every plugin
  std::vector<std::string> plugin_paths;
  bool markdown = false;
};

int plugins(const PluginsArgs& args);

/// A parameter schema as `recede plugins NAME` lists it: one indented line per parameter.
void print_params(const ParamSchema& schema, std::ostream& os);
/// The same as a Markdown table (docs/config_reference.md).
void md_params(const ParamSchema& schema, std::ostream& os);

/// `recede schema [SECTION] [--markdown]`: the core's config sections, or one section's keys
/// (with --markdown: its table for docs/config_reference.md).
struct SchemaArgs {
  std::string section;  ///< empty = every section
  bool markdown = false;
};

int schema(const SchemaArgs& args);

}  // namespace recede::cli
