#include <recede/error.hpp>
#include <string_view>

namespace recede {

std::string SourceMark::str() const {
  std::string s(file.empty() ? std::string_view("<unknown>") : std::string_view(file));
  if (line > 0) {
    s.append(":").append(std::to_string(line));
    if (column > 0) s.append(":").append(std::to_string(column));
  }
  return s;
}

namespace {
std::string config_message(const std::string& message, const SourceMark& mark,
                           const std::string& key) {
  std::string s = mark.str() + ": ";
  if (!key.empty()) s += "key '" + key + "': ";
  return s + message;
}
std::string plugin_message(const std::string& message, const std::string& plugin,
                           const std::string& library) {
  std::string s;
  if (!plugin.empty()) s += "plugin '" + plugin + "'";
  if (!library.empty())
    s += (s.empty() ? "library " : " (library ") + library + (plugin.empty() ? "" : ")");
  if (!s.empty()) s += ": ";
  return s + message;
}
}  // namespace

ConfigError::ConfigError(const std::string& message, SourceMark mark, std::string key_path)
    : Error(config_message(message, mark, key_path), ExitCode::kUsage),
      mark_(std::move(mark)),
      key_path_(std::move(key_path)),
      detail_(message) {}

PluginError::PluginError(const std::string& message, std::string plugin, std::string library)
    : Error(plugin_message(message, plugin, library), ExitCode::kPlugin),
      plugin_(std::move(plugin)),
      library_(std::move(library)) {}

}  // namespace recede
