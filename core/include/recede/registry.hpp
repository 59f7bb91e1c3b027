#pragma once
// Registry: finds plugin libraries, reads their descriptors, and creates plugins by kind and name.
// The only global in recede. Search order: `plugin_paths` from the config, every folder in
// RECEDE_PLUGIN_PATH, then the build tree's plugin folder when the running core is the build-tree
// one, or the install prefix's plugin folder when it is the installed one.
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <recede/plugin.hpp>

namespace recede {

class ConfigNode;

/// A plugin as listed: metadata only, nothing constructed.
struct PluginRecord {
  Kind kind = Kind::kPlanner;
  std::string name;
  std::string version;
  std::string description;
  std::string capabilities;
  std::filesystem::path library;
  std::string symbol;
  const Descriptor* descriptor = nullptr;
  bool has_capability(std::string_view capability) const;
};

class Registry final {
 public:
  /// The process-wide registry.
  static Registry& instance();

  /// Folders searched by default (RECEDE_PLUGIN_PATH, then the build or install folder).
  static std::vector<std::filesystem::path> default_search_path();

  /// Scans `extra_paths` (searched first) and the default folders. Each .so file that carries
  /// recede plugin aliases is loaded and its descriptors read. Throws PluginError when a library
  /// fails to load (path + loader message), a descriptor's ABI or layout differs (both versions +
  /// path), or two libraries export the same kind and name (both paths). Re-scanning is cheap.
  void scan(const std::vector<std::filesystem::path>& extra_paths = {});
  /// Loads one library file explicitly (conformance, tests). Throws PluginError if it is not a
  /// loadable library or has no recede plugins. Returns the records it added.
  std::vector<PluginRecord> load_library(const std::filesystem::path& library);

  std::vector<PluginRecord> list() const;
  std::vector<std::string> names(Kind kind) const;
  /// Throws PluginError "unknown <kind> 'x'; available: ...; did you mean 'y'?".
  const PluginRecord& find(Kind kind, std::string_view name) const;

  /// Validates `params` against the plugin's schema (ConfigError on a bad value), then creates
  /// it. A factory that throws becomes PluginError naming the plugin (ConfigErrors pass through).
  template <class T>
  PluginPtr<T> create(Kind kind, std::string_view name, const ConfigNode& params,
                      class Context& context);
  ParamSchema schema(Kind kind, std::string_view name) const;
  /// Forgets every library (objects already created keep theirs alive). For tests.
  void reset();

 private:
  Registry() = default;
  struct Library;
  std::unique_ptr<PluginObject> create_object(const PluginRecord& record, const ConfigNode& params,
                                              Context& context,
                                              std::shared_ptr<const void>& library);
  void add_library(const std::filesystem::path& path, bool explicit_request,
                   std::vector<PluginRecord>* added);
  mutable std::recursive_mutex mutex_;
  std::vector<std::shared_ptr<Library>> libraries_;
  std::vector<PluginRecord> records_;
};

/// Thrown as PluginError when a created object is not of the interface its kind promises.
[[noreturn]] void throw_wrong_interface(const PluginRecord& record);

template <class T>
PluginPtr<T> Registry::create(Kind kind, std::string_view name, const ConfigNode& params,
                              Context& context) {
  const PluginRecord& record = find(kind, name);
  std::shared_ptr<const void> library;
  std::unique_ptr<PluginObject> object = create_object(record, params, context, library);
  T* typed = dynamic_cast<T*>(object.get());
  if (typed == nullptr) throw_wrong_interface(record);
  object.release();  // ownership moves to the typed pointer
  return PluginPtr<T>(std::unique_ptr<T>(typed), std::move(library), record.name);
}

}  // namespace recede
