#include "commands.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <recede/config.hpp>
#include <recede/pipeline.hpp>
#include <recede/registry.hpp>
#include <recede/version.hpp>

#include "isolation.hpp"

namespace recede::cli {

namespace {
bool env_is_one(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && std::string(v) == "1";
}
}  // namespace

void set_plugin_path_trust(bool allow_flag, const std::vector<std::string>& cli_paths) {
  if (allow_flag || env_is_one("RECEDE_ALLOW_CONFIG_PLUGIN_PATHS")) return;
  Registry::instance().restrict_extra_paths({cli_paths.begin(), cli_paths.end()});
}

void check_config_plugin_paths(const ConfigNode& config) {
  const ConfigNode* pp = config.find("plugin_paths");
  if (pp == nullptr || pp->is_null() || Registry::instance().config_plugin_paths_allowed()) return;
  if (pp->is_sequence() && pp->elements().empty()) return;
  pp->fail(
      "the config names plugin folders, and loading a library runs its code: pass "
      "--allow-config-plugin-paths (or set RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1) if you trust "
      "this config as you would a program");
}

bool absolute_output_allowed(bool allow_flag) {
  return allow_flag || env_is_one("RECEDE_ALLOW_ABSOLUTE_OUTPUT");
}

int run(const RunArgs& args) {
  const ConfigNode config = load_run_config(args.config, args.overrides, args.out_dir);
  check_config_plugin_paths(config);
  RunOptions options;
  options.out_dir = args.out_dir;
  options.seed = args.seed;
  options.quiet = args.quiet;
  Registry::instance().set_output_policy(
      {options.out_dir, false, absolute_output_allowed(args.allow_absolute_output)});
  auto in_process = [&] {
    const RunOutcome outcome = run_pipeline(config, options);
    std::cout << (outcome.success ? "success" : "FAILED") << ": " << outcome.message << "\n";
    std::cout << "results in " << args.out_dir
              << "/ (metrics.json, trajectory.csv, config.resolved.yaml)\n";
    return static_cast<int>(outcome.exit_code);
  };
  if (isolation_disabled(args.no_isolation)) return in_process();
  return run_isolated(in_process, options.out_dir);
}

int validate(const std::string& config, const std::vector<std::string>& overrides) {
  const ConfigNode node = load_config(config, overrides);
  check_config_plugin_paths(node);
  Registry::instance().set_output_policy({{}, true, false});  // validate writes nothing
  validate_pipeline_config(node);
  std::cout << config << ": valid\n";
  return 0;
}

namespace {

/// Shortest text that reads back to the same double ("1e+06", "0.005"); with `integer`, whole
/// numbers below 2^53 in full ("9007199254740992").
std::string number_text(double v, bool integer) {
  if (integer && std::isfinite(v) && v == std::trunc(v) && std::abs(v) <= 9007199254740992.0)
    return std::to_string(static_cast<std::int64_t>(v));
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// A real in shortest form, whole numbers with ".0" so they read as reals ("1.0", not "1").
std::string real_text(double v) {
  const std::string t = number_text(v, false);
  return t.find_first_not_of("-0123456789") == std::string::npos ? t + ".0" : t;
}

std::string bounds_text(const ParamSpec& s) {
  const bool integer = s.type == ParamType::kInt;
  std::string out = "[";  // appended piecewise: GCC 12 warns (-Wrestrict) on "[" + string
  out += number_text(s.min, integer);
  out += ", ";
  out += number_text(s.max, integer);
  return out + "]";
}

bool is_numeric(ParamType type) {
  return type == ParamType::kReal || type == ParamType::kInt || type == ParamType::kRealVector;
}

std::string range_text(const ParamSpec& s) {
  if (s.type == ParamType::kChoice) {
    std::string out;
    for (const auto& c : s.choices) out += (out.empty() ? "" : "|") + c;
    return out;
  }
  return is_numeric(s.type) ? bounds_text(s) : "";
}

/// The default as the tables show it: reals in shortest round-trip form, "" for an empty string.
std::string default_text(const ParamSpec& s) {
  if (s.required && s.default_value.empty()) return "";
  if (s.default_value.empty()) return "\"\"";
  if (s.type == ParamType::kReal) {
    const std::string& t = s.default_value;
    double v = 0.0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc() && r.ptr == t.data() + t.size()) return real_text(v);
  }
  return s.default_value;
}

/// Text for a Markdown table cell: `|` escaped, line breaks as spaces, `<` as an entity (so
/// "<name>" is not read as HTML) and `*` escaped (so "RRT*, BIT*" is not emphasis).
std::string md_text(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '|' || c == '*' || c == '\\') out += '\\';
    if (c == '<') {
      out += "&lt;";
    } else {
      out += (c == '\n' || c == '\r') ? ' ' : c;
    }
  }
  return out;
}

/// A code span for a table cell ("" stays empty); only `|` needs escaping inside it.
std::string md_code(std::string_view text) {
  if (text.empty()) return "";
  if (text.find('`') != std::string_view::npos) return md_text(text);
  std::string out = "`";
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out + "`";
}

/// GitHub's heading anchor: lower case, spaces as '-', punctuation other than '-' and '_' dropped.
std::string md_anchor(std::string_view heading) {
  std::string out;
  for (const char c : heading) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '_') out += static_cast<char>(std::tolower(u));
    if (c == ' ') out += '-';
  }
  return out;
}

std::string md_heading(const PluginRecord& r) {
  return std::string(to_string(r.kind)) + " `" + r.name + "`";
}

std::string md_range(const ParamSpec& s) {
  if (s.type == ParamType::kChoice) {
    std::string out;
    for (const auto& c : s.choices) out += (out.empty() ? "" : ", ") + md_code(c);
    return out;
  }
  if (!is_numeric(s.type) || (std::isinf(s.min) && std::isinf(s.max))) return "";
  const std::string length = s.type == ParamType::kRealVector && s.length > 0
                                 ? ", " + std::to_string(s.length) + " values"
                                 : "";
  return bounds_text(s) + length;
}

void md_param_row(const ParamSpec& s, std::ostream& os) {
  os << "| " << md_code(s.name) << " | " << md_text(to_string(s.type)) << " | "
     << md_code(default_text(s)) << " | " << md_code(s.unit) << " | " << md_range(s) << " | "
     << (s.required ? "yes" : "") << " | " << md_text(s.doc) << " |\n";
}

void md_plugin(const PluginRecord& r, const ParamSchema& schema, std::ostream& os) {
  os << "### " << md_heading(r) << "\n\n"
     << md_text(r.description) << "\n\n"
     << "Library " << md_code(r.library.filename().string()) << ", version " << r.version
     << ", capabilities: " << (r.capabilities().empty() ? "(none)" : md_code(r.capabilities()))
     << ".\n\n";
  md_params(schema, os);
}

std::vector<ParamSchema> schemas_of(const std::vector<PluginRecord>& records,
                                    const Registry& registry) {
  std::vector<ParamSchema> out;
  out.reserve(records.size());
  for (const auto& r : records) out.push_back(registry.schema(r.kind, r.name));
  return out;
}

/// The plugin part of docs/config_reference.md: an index, then one section per plugin.
void md_plugins(const std::vector<PluginRecord>& all, const Registry& registry, std::ostream& os) {
  const std::vector<ParamSchema> schemas = schemas_of(all, registry);
  std::size_t parameters = 0;
  for (const auto& s : schemas) parameters += s.specs().size();
  os << "## Plugins\n\n"
     << all.size() << " plugins, " << parameters << " parameters, generated by "
     << "`recede plugins --markdown` from each plugin's `ParamSchema`, in the order planner, "
     << "controller, collision, scene, simulator, then by name. A plugin is chosen in a stage "
     << "section as `plugin: NAME` and configured with `params: {...}`; every key is checked "
     << "against the table before the pipeline runs. *default*: the value when the key is absent "
     << "(YAML); *range*: inclusive bounds (for `real[]`, of every entry); *required*: no "
     << "default, the key must be given.\n\n"
     << "| kind | plugin | parameters | description |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < all.size(); ++i)
    os << "| " << to_string(all[i].kind) << " | [" << md_code(all[i].name) << "](#"
       << md_anchor(md_heading(all[i])) << ") | " << schemas[i].specs().size() << " | "
       << md_text(all[i].description) << " |\n";
  os << "\n";
  for (std::size_t i = 0; i < all.size(); ++i) md_plugin(all[i], schemas[i], os);
}

void print_list(const std::vector<PluginRecord>& all, std::ostream& os) {
  std::size_t nw = 22, lw = 46;  // column widths: the longest entry plus a space
  for (const auto& r : all) {
    nw = std::max(nw, r.name.size() + 1);
    lw = std::max(lw, r.library.string().size() + 1);
  }
  const int name_w = static_cast<int>(nw), lib_w = static_cast<int>(lw);
  os << std::left << std::setw(11) << "KIND" << std::setw(name_w) << "NAME" << std::setw(9)
     << "VERSION" << std::setw(lib_w) << "LIBRARY"
     << "DESCRIPTION\n";
  for (const auto& r : all)
    os << std::left << std::setw(11) << to_string(r.kind) << std::setw(name_w) << r.name
       << std::setw(9) << r.version << std::setw(lib_w) << r.library.string() << r.description
       << "\n";
  os << all.size() << " plugins (recede " << RECEDE_VERSION_STRING << ", plugin ABI "
     << RECEDE_ABI_VERSION << ")\n";
}

/// The libraries the scan skipped, with the reason (nothing when there are none).
void print_broken(const std::vector<BrokenLibrary>& broken, std::ostream& os) {
  if (broken.empty()) return;
  os << broken.size() << " plugin librar" << (broken.size() == 1 ? "y" : "ies")
     << " skipped (their plugins are not available):\n";
  for (const auto& b : broken) os << "  BROKEN " << b.library.string() << ": " << b.reason << "\n";
}

void print_plugin(const PluginRecord& r, const ParamSchema& schema, std::ostream& os) {
  os << to_string(r.kind) << " '" << r.name << "' " << r.version << " — " << r.description << "\n"
     << "  library: " << r.library.string() << "\n"
     << "  capabilities: " << (r.capabilities().empty() ? "(none)" : r.capabilities()) << "\n"
     << "  parameters:\n";
  print_params(schema, os);
}

}  // namespace

void print_params(const ParamSchema& schema, std::ostream& os) {
  if (schema.specs().empty()) os << "    (none)\n";
  std::size_t name_width = 24;  // the longest name plus a space, so columns never run together
  for (const auto& s : schema.specs()) name_width = std::max(name_width, s.name.size() + 1);
  for (const auto& s : schema.specs()) {
    os << "    " << std::left << std::setw(static_cast<int>(name_width)) << s.name << std::setw(8)
       << to_string(s.type) << " default " << std::setw(12)
       << (s.required ? "(required)" : default_text(s)) << " unit " << std::setw(8)
       << (s.unit.empty() ? "-" : s.unit) << " range " << std::setw(22) << range_text(s) << " "
       << s.doc << "\n";
  }
}

void md_params(const ParamSchema& schema, std::ostream& os) {
  if (schema.specs().empty()) {
    os << "No parameters.\n\n";
    return;
  }
  os << "| parameter | type | default | unit | range / choices | required | description |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& s : schema.specs()) md_param_row(s, os);
  os << "\n";
}

namespace {

/// The records named `name` (one per kind); PluginError with a suggestion when there is none.
std::vector<PluginRecord> records_named(const std::vector<PluginRecord>& all,
                                        const std::string& name) {
  std::vector<PluginRecord> out;
  std::vector<std::string> names;
  for (const auto& r : all) {
    if (r.name == name) out.push_back(r);
    names.push_back(r.name);
  }
  if (!out.empty()) return out;
  std::string msg = "no plugin named '" + name + "'";
  const std::string guess = closest_match(name, names);
  if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
  throw PluginError(msg + Registry::instance().broken_hint(name), name);
}

/// One plugin's entry; a defective schema is shown, then reported as a plugin error (exit 3).
void show_plugin(const PluginRecord& r, const Registry& registry, bool markdown) {
  const ParamSchema schema = registry.declared_schema(r.kind, r.name);
  if (markdown) {
    md_plugin(r, schema, std::cout);
  } else {
    print_plugin(r, schema, std::cout);
  }
  const std::vector<std::string> defects = schema_defects(schema, r.name);
  if (defects.empty()) return;
  std::cout.flush();
  for (const auto& d : defects) std::cerr << "  SCHEMA DEFECT: " << d << "\n";
  (void)registry.schema(r.kind, r.name);  // throws the PluginError naming every defect
}

}  // namespace

int plugins(const PluginsArgs& args) {
  Registry& registry = Registry::instance();
  registry.scan({args.plugin_paths.begin(), args.plugin_paths.end()});
  const std::vector<PluginRecord> all = registry.list();
  if (args.name.empty()) {
    if (args.markdown) {
      md_plugins(all, registry, std::cout);
    } else {
      print_list(all, std::cout);
      print_broken(registry.broken(), std::cout);
    }
    return 0;
  }
  for (const auto& r : records_named(all, args.name)) show_plugin(r, registry, args.markdown);
  return 0;
}

}  // namespace recede::cli
