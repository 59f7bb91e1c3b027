#include "commands.hpp"

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <recede/config.hpp>
#include <recede/pipeline.hpp>
#include <recede/registry.hpp>
#include <recede/version.hpp>

namespace recede::cli {

int run(const RunArgs& args) {
  const ConfigNode config = load_config(args.config, args.overrides);
  RunOptions options;
  options.out_dir = args.out_dir;
  options.seed = args.seed;
  options.quiet = args.quiet;
  const RunOutcome outcome = run_pipeline(config, options);
  std::cout << (outcome.success ? "success" : "FAILED") << ": " << outcome.message << "\n";
  std::cout << "results in " << args.out_dir
            << "/ (metrics.json, trajectory.csv, config.resolved.yaml)\n";
  return static_cast<int>(outcome.exit_code);
}

int validate(const std::string& config, const std::vector<std::string>& overrides) {
  const ConfigNode node = load_config(config, overrides);
  validate_pipeline_config(node);
  std::cout << config << ": valid\n";
  return 0;
}

namespace {
std::string range_text(const ParamSpec& s) {
  if (s.type == ParamType::kChoice) {
    std::string out;
    for (const auto& c : s.choices) out += (out.empty() ? "" : "|") + c;
    return out;
  }
  if (s.type != ParamType::kReal && s.type != ParamType::kInt && s.type != ParamType::kRealVector)
    return "";
  std::ostringstream os;
  os << "[" << s.min << ", " << s.max << "]";
  return os.str();
}
}  // namespace

int plugins(const std::string& name, const std::vector<std::string>& paths) {
  Registry& registry = Registry::instance();
  std::vector<std::filesystem::path> extra(paths.begin(), paths.end());
  registry.scan(extra);
  const std::vector<PluginRecord> all = registry.list();
  if (name.empty()) {
    std::size_t nw = 22, lw = 46;  // column widths: the longest entry plus a space
    for (const auto& r : all) {
      nw = std::max(nw, r.name.size() + 1);
      lw = std::max(lw, r.library.string().size() + 1);
    }
    const int name_w = static_cast<int>(nw), lib_w = static_cast<int>(lw);
    std::cout << std::left << std::setw(11) << "KIND" << std::setw(name_w) << "NAME" << std::setw(9)
              << "VERSION" << std::setw(lib_w) << "LIBRARY"
              << "DESCRIPTION\n";
    for (const auto& r : all)
      std::cout << std::left << std::setw(11) << to_string(r.kind) << std::setw(name_w) << r.name
                << std::setw(9) << r.version << std::setw(lib_w) << r.library.string()
                << r.description << "\n";
    std::cout << all.size() << " plugins (recede " << RECEDE_VERSION_STRING << ", plugin ABI "
              << RECEDE_ABI_VERSION << ")\n";
    return 0;
  }
  int shown = 0;
  for (const auto& r : all) {
    if (r.name != name) continue;
    ++shown;
    std::cout << to_string(r.kind) << " '" << r.name << "' " << r.version << " — " << r.description
              << "\n"
              << "  library: " << r.library.string() << "\n"
              << "  capabilities: " << (r.capabilities.empty() ? "(none)" : r.capabilities) << "\n"
              << "  parameters:\n";
    const ParamSchema schema = registry.schema(r.kind, r.name);
    if (schema.specs().empty()) std::cout << "    (none)\n";
    std::size_t name_width = 24;  // the longest name plus a space, so columns never run together
    for (const auto& s : schema.specs()) name_width = std::max(name_width, s.name.size() + 1);
    for (const auto& s : schema.specs()) {
      std::cout << "    " << std::left << std::setw(static_cast<int>(name_width)) << s.name
                << std::setw(8) << to_string(s.type) << " default " << std::setw(12)
                << (s.required                ? "(required)"
                    : s.default_value.empty() ? "\"\""
                                              : s.default_value)
                << " unit " << std::setw(8) << (s.unit.empty() ? "-" : s.unit) << " range "
                << std::setw(22) << range_text(s) << " " << s.doc << "\n";
    }
  }
  if (shown == 0) {
    std::vector<std::string> names;
    for (const auto& r : all) names.push_back(r.name);
    std::string msg = "no plugin named '" + name + "'";
    const std::string guess = closest_match(name, names);
    if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
    throw PluginError(msg, name);
  }
  return 0;
}

}  // namespace recede::cli
