// The only Boost.DLL include in recede: discovery, ABI checks and creation of plugins.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include <boost/dll/library_info.hpp>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <recede/abi_layout.hpp>
#include <recede/config.hpp>
#include <recede/planner.hpp>
#include <recede/registry.hpp>

#ifndef RECEDE_BUILD_CORE_DIR
#define RECEDE_BUILD_CORE_DIR ""
#endif
#ifndef RECEDE_BUILD_PLUGIN_DIR
#define RECEDE_BUILD_PLUGIN_DIR ""
#endif

namespace recede {

namespace fs = std::filesystem;

struct Registry::Library {
  fs::path path;
  boost::dll::shared_library handle;
};

Registry& Registry::instance() {
  static Registry registry;
  return registry;
}

namespace {
/// The names of the features in `bits`, e.g. "'moving_obstacles', 'path_cost'".
std::string feature_names(std::uint32_t bits) {
  std::string out;
  for (Feature f : kAllFeatures)
    if ((bits & static_cast<std::uint32_t>(f)) != 0)
      out += (out.empty() ? "'" : ", '") + std::string(to_string(f)) + "'";
  return out;
}
}  // namespace

std::vector<fs::path> Registry::default_search_path() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("RECEDE_PLUGIN_PATH")) {
    std::string s(env);
    std::size_t start = 0;
    while (start <= s.size()) {
      const auto colon = s.find(':', start);
      const std::string part =
          s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      if (!part.empty()) out.emplace_back(part);
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
  }
  // Where is this librecede_core? Build tree -> the build plugin folder; else the install layout
  // <prefix>/lib/librecede_core.so -> <prefix>/lib/recede/plugins (relocatable).
  std::error_code ec;
  const fs::path core_dir = fs::path(boost::dll::this_line_location().string()).parent_path();
  const fs::path build_core(RECEDE_BUILD_CORE_DIR);
  if (!build_core.empty() && fs::equivalent(core_dir, build_core, ec)) {
    out.emplace_back(RECEDE_BUILD_PLUGIN_DIR);
  } else {
    out.push_back(core_dir / "recede" / "plugins");
  }
  return out;
}

namespace {
constexpr const char* kPrefix = "recede_plugin_";

std::string describe_paths(const std::vector<fs::path>& paths) {
  std::string s;
  for (const auto& p : paths) s += (s.empty() ? "" : ", ") + p.string();
  return s.empty() ? "(none)" : s;
}

/// Why a library cannot be used; add_library() turns it into PluginError or a broken record.
struct Unusable {
  std::string message;
  std::string plugin;
};

/// A plugin name as the C identifier of its RECEDE_PLUGIN alias would spell it.
std::string alias_id(std::string_view name) {
  std::string id(name);
  for (char& c : id)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return id;
}

/// The problem with a spec's default ("" when it is valid): validated on its own, as a config
/// that leaves the parameter out would be.
std::string default_defect(const ParamSpec& s, std::string_view plugin) {
  ParamSchema one;
  one.add(s);
  ConfigNode m = ConfigNode::make_map({"<default>", 0, 0}, "");
  try {
    const SourceMark mark{"<default of " + s.name + ">", 0, 0};
    if (s.type == ParamType::kString || s.type == ParamType::kPath) {
      m.set(s.name, ConfigNode::make_scalar(s.default_value, mark, s.name));
    } else {
      m.set(s.name, parse_yaml(s.default_value, mark.file));
    }
    (void)validate_params(one, m, plugin);
  } catch (const ConfigError& e) {
    return e.detail();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

/// The plugins of a library as the alias names say (readable without loading it).
std::vector<std::string> aliases_of(const fs::path& canonical) {
  char magic[4] = {};
  std::ifstream(canonical, std::ios::binary).read(magic, sizeof magic);
  if (std::string_view(magic, sizeof magic) != std::string_view("\x7f"
                                                                "ELF",
                                                                4))
    throw Unusable{"not a loadable shared library: not an ELF file", ""};
  std::vector<std::string> symbols;
  try {
    boost::dll::library_info info(boost::dll::fs::path(canonical.string()),
                                  /*throw_if_not_native=*/true);
    for (auto& s : info.symbols("boostdll"))
      if (s.rfind(kPrefix, 0) == 0) symbols.push_back(s);
  } catch (const std::exception& e) {
    throw Unusable{std::string("not a loadable shared library: ") + e.what(), ""};
  }
  std::sort(symbols.begin(), symbols.end());
  return symbols;
}

/// Checks one descriptor; throws Unusable naming the plugin id.
PluginRecord record_of(const Descriptor* d, const std::string& sym, const fs::path& canonical) {
  const std::string id = sym.substr(std::string(kPrefix).size());
  if (d == nullptr) throw Unusable{"descriptor '" + sym + "' is null", id};
  if (d->abi_version != kAbiVersion)
    throw Unusable{"ABI mismatch: the plugin was built against recede ABI " +
                       std::to_string(d->abi_version) + ", this core has ABI " +
                       std::to_string(kAbiVersion) + "; rebuild the plugin against this SDK",
                   id};
  if (d->descriptor_size != sizeof(Descriptor) || d->layout != layout_tag())
    throw Unusable{"layout mismatch (descriptor size " + std::to_string(d->descriptor_size) +
                       " vs " + std::to_string(sizeof(Descriptor)) +
                       ", layout tag differs: built with another compiler "
                       "or standard library?); rebuild the plugin against this SDK",
                   id};
  const int kind = static_cast<int>(d->kind);
  if (kind < 0 || kind > static_cast<int>(Kind::kSimulator))
    throw Unusable{"invalid kind value " + std::to_string(kind), id};
  if (d->name == nullptr || *d->name == '\0' || d->create == nullptr || d->schema == nullptr ||
      d->version == nullptr || d->description == nullptr)
    throw Unusable{
        "incomplete descriptor (name, version, description, schema and create are all required)",
        id};
  std::uint32_t known_features = 0, known_properties = 0;
  for (Feature f : kAllFeatures) known_features |= static_cast<std::uint32_t>(f);
  for (Property p : kAllProperties) known_properties |= static_cast<std::uint32_t>(p);
  if ((d->features.bits() & ~known_features) != 0 ||
      (d->properties.bits() & ~known_properties) != 0)
    throw Unusable{"invalid feature or property bits in the descriptor", id};
  PluginRecord r;
  r.kind = d->kind;
  r.name = d->name;
  r.version = d->version;
  r.description = d->description;
  r.properties = d->properties;
  r.features = d->features;
  r.library = canonical;
  r.symbol = sym;
  r.descriptor = d;
  return r;
}
}  // namespace

std::vector<std::string> schema_defects(const ParamSchema& schema, std::string_view plugin) {
  std::vector<std::string> out;
  for (const auto& s : schema.specs()) {
    const std::string where = "parameter '" + s.name + "'";
    if (!(s.min <= s.max)) out.push_back(where + ": min > max");
    if (s.type == ParamType::kChoice && s.choices.empty())
      out.push_back(where + ": a choice without choices");
    if (s.required || s.type == ParamType::kNode) continue;
    const std::string defect = default_defect(s, plugin);
    if (!defect.empty())
      out.push_back(where + ": default '" + s.default_value + "' is invalid: " + defect);
  }
  return out;
}

std::vector<PluginRecord> Registry::read_descriptors(Library& lib,
                                                     const std::vector<std::string>& symbols,
                                                     std::vector<std::string>& provides) const {
  std::vector<PluginRecord> found;
  for (const auto& sym : symbols) {
    using DescriptorFn = const Descriptor*();
    const Descriptor* d = nullptr;
    try {
      d = lib.handle.get_alias<DescriptorFn>(sym)();
    } catch (const std::exception& e) {
      throw Unusable{"cannot read descriptor '" + sym + "': " + e.what(), ""};
    }
    PluginRecord r = record_of(d, sym, lib.path);
    provides.push_back(r.name);
    for (const auto& other : found)
      if (other.kind == r.kind && other.name == r.name)
        throw Unusable{std::string("duplicate ") + to_string(r.kind) + " plugin '" + r.name +
                           "' exported twice by the same library",
                       r.name};
    found.push_back(std::move(r));
  }
  return found;
}

/// False for a kind and name already known: a scan keeps the first found (with a note), an
/// explicit load refuses it.
bool Registry::keep_record(const PluginRecord& r, bool explicit_request) const {
  for (const auto& other : records_) {
    if (other.kind != r.kind || other.name != r.name) continue;
    if (explicit_request)
      throw Unusable{std::string("duplicate ") + to_string(r.kind) + " plugin '" + r.name +
                         "': exported by " + other.library.string() + " and by " +
                         r.library.string(),
                     r.name};
    std::cerr << "recede: note: " << to_string(r.kind) << " plugin '" << r.name << "' of "
              << r.library.string() << " is ignored: " << other.library.string()
              << " provides it and comes first in the search order\n";
    return false;
  }
  return true;
}

void Registry::add_library(const fs::path& path, bool explicit_request,
                           std::vector<PluginRecord>* added) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(path, ec);
  for (const auto& lib : libraries_) {
    if (fs::equivalent(lib->path, canonical, ec)) {
      if (added != nullptr)
        for (const auto& r : records_)
          if (fs::equivalent(r.library, canonical, ec)) added->push_back(r);
      return;
    }
  }
  for (const auto& b : broken_)
    if (b.library == canonical) {
      if (explicit_request) throw PluginError(b.reason, "", canonical.string());
      return;
    }
  if (!fs::is_regular_file(canonical, ec))
    throw PluginError("not a file (or it does not exist)", "", path.string());
  std::vector<std::string> provides;
  try {
    const std::vector<std::string> symbols = aliases_of(canonical);
    if (symbols.empty()) {
      if (explicit_request)
        throw Unusable{"the library exports no recede plugins (no recede_plugin_* alias)", ""};
      return;
    }
    for (const auto& s : symbols) provides.push_back(s.substr(std::string(kPrefix).size()));
    auto lib = std::make_shared<Library>();
    lib->path = canonical;
    try {
      lib->handle.load(boost::dll::fs::path(canonical.string()), boost::dll::load_mode::rtld_now);
    } catch (const std::exception& e) {
      throw Unusable{std::string("failed to load: ") + e.what(), ""};
    }
    std::vector<PluginRecord> found = read_descriptors(*lib, symbols, provides);
    std::vector<PluginRecord> kept;
    for (auto& r : found)
      if (keep_record(r, explicit_request)) kept.push_back(std::move(r));
    libraries_.push_back(lib);
    for (auto& r : kept) {
      if (added != nullptr) added->push_back(r);
      records_.push_back(std::move(r));
    }
  } catch (const Unusable& u) {
    if (explicit_request) throw PluginError(u.message, u.plugin, canonical.string());
    const std::string reason = (u.plugin.empty() ? "" : "plugin '" + u.plugin + "': ") + u.message;
    std::cerr << "recede: warning: skipped plugin library " << canonical.string() << ": " << reason
              << "\n";
    broken_.push_back({canonical, reason, std::move(provides)});
  }
}

void Registry::check_extra_path(const fs::path& folder) const {
  if (!allowed_extra_) return;
  std::error_code ec;
  for (const auto& ok : *allowed_extra_)
    if (fs::equivalent(ok, folder, ec)) return;
  for (const auto& ok : default_search_path())
    if (fs::equivalent(ok, folder, ec)) return;
  throw Error("plugin folder '" + folder.string() +
                  "' comes from a config's 'plugin_paths': loading libraries from folders a "
                  "config names needs --allow-config-plugin-paths or "
                  "RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1 (their code runs as soon as they load)",
              ExitCode::kUsage);
}

void Registry::scan(const std::vector<fs::path>& extra_paths) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  for (const auto& p : extra_paths) check_extra_path(p);
  std::vector<fs::path> folders = extra_paths;
  for (auto& p : default_search_path()) folders.push_back(std::move(p));
  std::set<std::string> seen;
  for (const auto& folder : folders) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    const std::string key = fs::weakly_canonical(folder, ec).string();
    if (!seen.insert(key).second) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(folder, ec))
      if (entry.is_regular_file(ec) && entry.path().extension() == ".so")
        files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) add_library(f, false, nullptr);
  }
}

std::vector<PluginRecord> Registry::load_library(const fs::path& library) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  std::vector<PluginRecord> added;
  add_library(library, true, &added);
  return added;
}

std::vector<PluginRecord> Registry::list() const {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  std::vector<PluginRecord> out = records_;
  std::sort(out.begin(), out.end(), [](const PluginRecord& a, const PluginRecord& b) {
    return a.kind != b.kind ? a.kind < b.kind : a.name < b.name;
  });
  return out;
}

std::vector<std::string> Registry::names(Kind kind) const {
  std::vector<std::string> out;
  for (const auto& r : list())
    if (r.kind == kind) out.push_back(r.name);
  return out;
}

std::vector<BrokenLibrary> Registry::broken() const {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  return broken_;
}

std::string Registry::broken_hint(std::string_view name) const {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  std::vector<const BrokenLibrary*> likely;
  for (const auto& b : broken_)
    for (const auto& p : b.provides)
      if (p == name || p == alias_id(name)) {
        likely.push_back(&b);
        break;
      }
  const bool named = !likely.empty();
  if (!named)
    for (const auto& b : broken_) likely.push_back(&b);
  if (likely.empty()) return "";
  std::string s = named ? "; it is probably in a plugin library that was skipped: "
                  : likely.size() == 1
                      ? "; 1 plugin library was skipped and might provide it: "
                      : "; " + std::to_string(likely.size()) +
                            " plugin libraries were skipped and might provide it: ";
  constexpr std::size_t kMaxListed = 5;
  for (std::size_t i = 0; i < likely.size() && i < kMaxListed; ++i)
    s += (i == 0 ? "" : "; ") + likely[i]->library.string() + " (" + likely[i]->reason + ")";
  if (likely.size() > kMaxListed) s += "; ...";
  return s;
}

const PluginRecord& Registry::find(Kind kind, std::string_view name) const {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  for (const auto& r : records_)
    if (r.kind == kind && r.name == name) return r;
  const std::vector<std::string> available = names(kind);
  std::string msg =
      std::string("unknown ") + to_string(kind) + " '" + std::string(name) + "'; available: ";
  std::string list;
  for (const auto& n : available) list += (list.empty() ? "" : ", ") + n;
  msg += list.empty() ? "(none)" : list;
  const std::string guess = closest_match(name, available);
  if (!guess.empty()) msg += "; did you mean '" + guess + "'?";
  msg += broken_hint(name);
  msg += " (searched: " + describe_paths(default_search_path()) + ")";
  throw PluginError(msg, std::string(name));
}

ParamSchema Registry::declared_schema(Kind kind, std::string_view name) const {
  const PluginRecord& r = find(kind, name);
  try {
    return r.descriptor->schema();
  } catch (const std::exception& e) {
    throw PluginError(std::string("schema() threw: ") + e.what(), r.name, r.library.string());
  }
}

ParamSchema Registry::schema(Kind kind, std::string_view name) const {
  ParamSchema s = declared_schema(kind, name);
  const std::vector<std::string> defects = schema_defects(s, name);
  if (defects.empty()) return s;
  std::string msg =
      "the plugin's parameter schema is defective (a bug in the plugin, not in "
      "the config): ";
  for (std::size_t i = 0; i < defects.size(); ++i) msg += (i == 0 ? "" : "; ") + defects[i];
  const PluginRecord& r = find(kind, name);
  throw PluginError(msg, r.name, r.library.string());
}

std::unique_ptr<PluginObject> Registry::create_object(const PluginRecord& record,
                                                      const ConfigNode& params, Context& context,
                                                      std::shared_ptr<const void>& library) {
  bool top_level = false;
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    for (const auto& lib : libraries_) {
      std::error_code ec;
      if (fs::equivalent(lib->path, record.library, ec)) library = lib;
    }
    top_level = stages_.empty();
  }
  const Params validated = validate_params(schema(record.kind, record.name), params, record.name);
  // Construction is a stage of its own unless it happens inside one (e.g. a planner's plan()).
  const Stage stage = begin_stage(
      top_level ? std::string("constructing ") + to_string(record.kind) + " '" + record.name + "'"
                : std::string(),
      0.0);
  std::unique_ptr<PluginObject> object;
  try {
    object = record.descriptor->create(validated, context);
  } catch (const ConfigError&) {
    throw;
  } catch (const PluginError&) {
    throw;
  } catch (const TaskError&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginError(std::string("construction failed: ") + e.what(), record.name,
                      record.library.string());
  } catch (...) {
    throw PluginError("construction failed with a non-standard exception", record.name,
                      record.library.string());
  }
  if (!object)
    throw PluginError("factory returned no object", record.name, record.library.string());
  const FeatureSet implemented = features_in(*object);
  if (implemented != record.features) {
    const std::uint32_t extra = implemented.bits() & ~record.features.bits();
    const std::uint32_t missing = record.features.bits() & ~implemented.bits();
    throw PluginError(
        "the descriptor's features do not match the created object" +
            (extra != 0 ? "; the object implements " + feature_names(extra) + " undeclared" : "") +
            (missing != 0 ? "; declared but not implemented: " + feature_names(missing) : "") +
            " (set PluginInfo::features = recede::features_of<TheClass>())",
        record.name, record.library.string());
  }
  return object;
}

void throw_wrong_interface(const PluginRecord& record) {
  throw PluginError(std::string("the created object does not implement the ") +
                        to_string(record.kind) + " interface",
                    record.name, record.library.string());
}

void Registry::reset() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  records_.clear();
  libraries_.clear();
  broken_.clear();
}

void Registry::restrict_extra_paths(std::vector<fs::path> allowed) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  allowed_extra_ = std::move(allowed);
}

bool Registry::config_plugin_paths_allowed() const {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  return !allowed_extra_.has_value();
}

void Registry::set_output_policy(OutputPolicy policy) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  output_policy_ = std::move(policy);
}

OutputPolicy Registry::output_policy() const {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  return output_policy_;
}

void Registry::set_stage_listener(StageListener listener) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  stage_listener_ = std::move(listener);
}

void Registry::notify_stage() const {
  if (!stage_listener_) return;
  if (stages_.empty()) {
    stage_listener_("", 0.0, 0.0);
    return;
  }
  const StageEntry& e = stages_.back();
  stage_listener_(
      e.text, e.budget_s,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - e.start).count());
}

Registry::Stage Registry::begin_stage(std::string stage, double budget_s) {
  if (stage.empty()) return Stage(0);
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  const std::uint64_t id = next_stage_id_++;
  stages_.push_back({id, std::move(stage), budget_s, std::chrono::steady_clock::now()});
  notify_stage();
  return Stage(id);
}

void Registry::end_stage(std::uint64_t id) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  const auto it = std::find_if(stages_.begin(), stages_.end(),
                               [id](const StageEntry& e) { return e.id == id; });
  if (it == stages_.end()) return;
  stages_.erase(it);
  notify_stage();
}

Registry::Stage::~Stage() {
  if (id_ != 0) Registry::instance().end_stage(id_);
}

namespace {
/// A planner whose plan() calls are marked as stages, with the Termination's limit.
class StagedPlanner final : public Planner {
 public:
  explicit StagedPlanner(PluginPtr<Planner> inner) : inner_(std::move(inner)) {}
  PlanResult plan(const PlanningProblem& problem, const Termination& termination) override {
    const Registry::Stage stage = Registry::instance().begin_stage(
        "planner '" + inner_.name() + "' plan()", termination.time_limit_s());
    return inner_->plan(problem, termination);
  }
  void clear() override { inner_->clear(); }

 private:
  PluginPtr<Planner> inner_;
};
}  // namespace

PluginPtr<Planner> Registry::supervised(PluginPtr<Planner> planner) const {
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    if (!stage_listener_) return planner;
  }
  std::shared_ptr<const void> library = planner.library();
  std::string name = planner.name();
  return PluginPtr<Planner>(std::make_unique<StagedPlanner>(std::move(planner)), std::move(library),
                            std::move(name));
}

}  // namespace recede
