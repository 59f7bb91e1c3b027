#pragma once
// Registry: finds plugin libraries, reads their descriptors, and creates plugins by kind and name.
// The only global in recede. Search order: `plugin_paths` from the config, every folder in
// RECEDE_PLUGIN_PATH, then the build tree's plugin folder when the running core is the build-tree
// one, or the install prefix's plugin folder when it is the installed one. Within a folder, files
// are read in name order; when two libraries export the same kind and name, the first found wins.
// It also holds the process-wide settings plugins consult: where they may write files, and the
// plugin call in progress (for a supervising process).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <recede/plugin.hpp>

namespace recede {

class ConfigNode;
class Planner;

/// A plugin as listed: metadata only, nothing constructed.
struct PluginRecord {
  Kind kind = Kind::kPlanner;
  std::string name;
  std::string version;
  std::string description;
  Properties properties;
  FeatureSet features;  ///< of the plugin's class; every created object is checked against it
  std::filesystem::path library;
  std::string symbol;
  const Descriptor* descriptor = nullptr;
  bool has(Property property) const noexcept { return properties.has(property); }
  bool has(Feature feature) const noexcept { return features.has(feature); }
  /// The capability names (features, then properties), comma-separated; "" for none.
  std::string capabilities() const { return capability_list(features, properties); }
};

/// A library a scan skipped because it cannot be used, with the reason (`recede plugins` lists it).
struct BrokenLibrary {
  std::filesystem::path library;
  std::string reason;
  /// What it would have provided, as far as it could be read: the ids of its recede_plugin_*
  /// aliases and the names of the descriptors read before it failed.
  std::vector<std::string> provides;
};

/// Where plugins may write files; the front end sets it before it creates plugins.
struct OutputPolicy {
  std::filesystem::path out_dir;  ///< the run's output folder; empty: the command has none
  bool dry_run = false;           ///< write nothing (`recede validate`)
  bool allow_absolute = false;    ///< the user allowed outputs outside out_dir
};

/// Defects of a schema itself, one line each (empty: none): min > max, a choice without choices,
/// a default that its own declaration refuses (out of range, not a choice, wrong type).
std::vector<std::string> schema_defects(const ParamSchema& schema, std::string_view plugin);

class Registry final {
 public:
  /// The process-wide registry.
  static Registry& instance();

  /// Folders searched by default (RECEDE_PLUGIN_PATH, then the build or install folder).
  static std::vector<std::filesystem::path> default_search_path();

  /// Scans `extra_paths` (searched first) and the default folders. Each .so file that carries
  /// recede plugin aliases is loaded and its descriptors read. A library that cannot be used (not
  /// loadable, ABI or layout mismatch, an invalid descriptor) is skipped with a warning on stderr
  /// and listed by broken(); a kind and name found again later in the search order is ignored with
  /// a note. Throws Error (exit 2) for an extra folder that restrict_extra_paths() does not allow.
  /// Re-scanning is cheap and warns once per library.
  void scan(const std::vector<std::filesystem::path>& extra_paths = {});
  /// Loads one library file explicitly (conformance, tests). Throws PluginError if it is not a
  /// loadable library, has no recede plugins, fails a descriptor check or exports a name already
  /// known. Returns the records it added.
  std::vector<PluginRecord> load_library(const std::filesystem::path& library);

  std::vector<PluginRecord> list() const;
  std::vector<std::string> names(Kind kind) const;
  /// The libraries scans skipped, in the order found.
  std::vector<BrokenLibrary> broken() const;
  /// Throws PluginError "unknown <kind> 'x'; available: ...; did you mean 'y'?", naming the
  /// skipped libraries that might have provided it.
  const PluginRecord& find(Kind kind, std::string_view name) const;
  /// The text find() adds about skipped libraries for `name` ("" when none was skipped).
  std::string broken_hint(std::string_view name) const;

  /// Validates `params` against the plugin's schema (ConfigError on a bad value), then creates
  /// it. A factory that throws becomes PluginError naming the plugin (ConfigErrors pass through).
  template <class T>
  PluginPtr<T> create(Kind kind, std::string_view name, const ConfigNode& params,
                      class Context& context);
  /// The plugin's schema; PluginError (exit 3) when the schema has defects (schema_defects).
  ParamSchema schema(Kind kind, std::string_view name) const;
  /// The schema as declared, defects included (for listing it).
  ParamSchema declared_schema(Kind kind, std::string_view name) const;
  /// Forgets every library (objects already created keep theirs alive). For tests.
  void reset();

  /// From now on, scan() accepts extra folders only among `allowed` (and the default folders):
  /// the CLI passes its --plugin-path values, so that a config's `plugin_paths` needs an opt-in.
  void restrict_extra_paths(std::vector<std::filesystem::path> allowed);
  /// False after restrict_extra_paths(): folders a config names are refused.
  bool config_plugin_paths_allowed() const;

  void set_output_policy(OutputPolicy policy);
  OutputPolicy output_policy() const;

  /// Told whenever the stage in progress changes: its name, time limit [s] (0: none) and the time
  /// already spent in it [s]; "" when no stage is in progress. With a listener set, every
  /// planner the registry creates marks its plan() calls ("planner 'x' plan()", the
  /// Termination's limit), and top-level constructions mark "constructing <kind> 'x'".
  using StageListener =
      std::function<void(std::string_view stage, double budget_s, double elapsed_s)>;
  void set_stage_listener(StageListener listener);
  /// Marks a stage until the returned object is destroyed. Stages nest; the latest one still in
  /// progress is the current one (also across threads).
  class Stage final {
   public:
    Stage(Stage&&) = delete;
    Stage& operator=(Stage&&) = delete;
    ~Stage();

   private:
    friend class Registry;
    explicit Stage(std::uint64_t id) : id_(id) {}
    std::uint64_t id_;  // 0: nothing marked
  };
  [[nodiscard]] Stage begin_stage(std::string stage, double budget_s = 0.0);

 private:
  Registry() = default;
  struct Library;
  std::unique_ptr<PluginObject> create_object(const PluginRecord& record, const ConfigNode& params,
                                              Context& context,
                                              std::shared_ptr<const void>& library);
  void add_library(const std::filesystem::path& path, bool explicit_request,
                   std::vector<PluginRecord>* added);
  std::vector<PluginRecord> read_descriptors(Library& lib, const std::vector<std::string>& symbols,
                                             std::vector<std::string>& provides) const;
  bool keep_record(const PluginRecord& r, bool explicit_request) const;
  void check_extra_path(const std::filesystem::path& folder) const;
  void end_stage(std::uint64_t id);
  void notify_stage() const;
  /// `planner` itself, or (with a stage listener) a wrapper that marks its plan() calls.
  PluginPtr<Planner> supervised(PluginPtr<Planner> planner) const;
  struct StageEntry {
    std::uint64_t id;
    std::string text;
    double budget_s;
    std::chrono::steady_clock::time_point start;
  };
  mutable std::recursive_mutex mutex_;
  std::vector<std::shared_ptr<Library>> libraries_;
  std::vector<PluginRecord> records_;
  std::vector<BrokenLibrary> broken_;
  std::optional<std::vector<std::filesystem::path>> allowed_extra_;
  OutputPolicy output_policy_;
  StageListener stage_listener_;
  std::vector<StageEntry> stages_;
  std::uint64_t next_stage_id_ = 1;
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
  PluginPtr<T> out(std::unique_ptr<T>(typed), std::move(library), record.name);
  if constexpr (std::is_same_v<T, Planner>) return supervised(std::move(out));
  return out;
}

}  // namespace recede
