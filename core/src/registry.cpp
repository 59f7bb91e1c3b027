// The only Boost.DLL include in recede: discovery, ABI checks and creation of plugins.
#include <algorithm>
#include <cstdlib>
#include <set>
#include <sstream>

#include <boost/dll/library_info.hpp>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <recede/abi_layout.hpp>
#include <recede/config.hpp>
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

bool PluginRecord::has_capability(std::string_view capability) const {
  std::string_view caps = capabilities;
  while (!caps.empty()) {
    const auto comma = caps.find(',');
    std::string_view item = caps.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item == capability) return true;
    if (comma == std::string_view::npos) break;
    caps.remove_prefix(comma + 1);
  }
  return false;
}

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
}  // namespace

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
  if (!fs::is_regular_file(canonical, ec))
    throw PluginError("not a file (or it does not exist)", "", path.string());
  std::vector<std::string> symbols;
  try {
    boost::dll::library_info info(boost::dll::fs::path(canonical.string()),
                                  /*throw_if_not_native=*/true);
    for (auto& s : info.symbols("boostdll"))
      if (s.rfind(kPrefix, 0) == 0) symbols.push_back(s);
  } catch (const std::exception& e) {
    throw PluginError(std::string("not a loadable shared library: ") + e.what(), "",
                      canonical.string());
  }
  if (symbols.empty()) {
    if (explicit_request)
      throw PluginError("the library exports no recede plugins (no recede_plugin_* alias)", "",
                        canonical.string());
    return;
  }
  std::sort(symbols.begin(), symbols.end());
  auto lib = std::make_shared<Library>();
  lib->path = canonical;
  try {
    lib->handle.load(boost::dll::fs::path(canonical.string()), boost::dll::load_mode::rtld_now);
  } catch (const std::exception& e) {
    throw PluginError(std::string("failed to load: ") + e.what(), "", canonical.string());
  }
  std::vector<PluginRecord> found;
  for (const auto& sym : symbols) {
    using DescriptorFn = const Descriptor*();
    const Descriptor* d = nullptr;
    try {
      d = lib->handle.get_alias<DescriptorFn>(sym)();
    } catch (const std::exception& e) {
      throw PluginError("cannot read descriptor '" + sym + "': " + e.what(), "",
                        canonical.string());
    }
    const std::string id = sym.substr(std::string(kPrefix).size());
    if (d == nullptr) throw PluginError("descriptor '" + sym + "' is null", id, canonical.string());
    if (d->abi_version != kAbiVersion)
      throw PluginError("ABI mismatch: the plugin was built against recede ABI " +
                            std::to_string(d->abi_version) + ", this core has ABI " +
                            std::to_string(kAbiVersion) + "; rebuild the plugin against this SDK",
                        id, canonical.string());
    if (d->descriptor_size != sizeof(Descriptor) || d->layout != layout_tag())
      throw PluginError("layout mismatch (descriptor size " + std::to_string(d->descriptor_size) +
                            " vs " + std::to_string(sizeof(Descriptor)) +
                            ", layout tag differs: built with another compiler "
                            "or standard library?); rebuild the plugin against this SDK",
                        id, canonical.string());
    const int kind = static_cast<int>(d->kind);
    if (kind < 0 || kind > static_cast<int>(Kind::kSimulator))
      throw PluginError("invalid kind value " + std::to_string(kind), id, canonical.string());
    if (d->name == nullptr || *d->name == '\0' || d->create == nullptr || d->schema == nullptr ||
        d->version == nullptr || d->description == nullptr || d->capabilities == nullptr)
      throw PluginError(
          "incomplete descriptor (name, version, description, capabilities, schema and create "
          "are all required)",
          id, canonical.string());
    PluginRecord r;
    r.kind = d->kind;
    r.name = d->name;
    r.version = d->version;
    r.description = d->description;
    r.capabilities = d->capabilities;
    r.library = canonical;
    r.symbol = sym;
    r.descriptor = d;
    for (const auto& other : records_) {
      if (other.kind == r.kind && other.name == r.name)
        throw PluginError(std::string("duplicate ") + to_string(r.kind) + " plugin '" + r.name +
                              "': exported by " + other.library.string() + " and by " +
                              canonical.string(),
                          r.name, canonical.string());
    }
    for (const auto& other : found) {
      if (other.kind == r.kind && other.name == r.name)
        throw PluginError(std::string("duplicate ") + to_string(r.kind) + " plugin '" + r.name +
                              "' exported twice by the same library",
                          r.name, canonical.string());
    }
    found.push_back(std::move(r));
  }
  libraries_.push_back(lib);
  for (auto& r : found) {
    if (added != nullptr) added->push_back(r);
    records_.push_back(std::move(r));
  }
}

void Registry::scan(const std::vector<fs::path>& extra_paths) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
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
  msg += " (searched: " + describe_paths(default_search_path()) + ")";
  throw PluginError(msg, std::string(name));
}

ParamSchema Registry::schema(Kind kind, std::string_view name) const {
  const PluginRecord& r = find(kind, name);
  try {
    return r.descriptor->schema();
  } catch (const std::exception& e) {
    throw PluginError(std::string("schema() threw: ") + e.what(), r.name, r.library.string());
  }
}

std::unique_ptr<PluginObject> Registry::create_object(const PluginRecord& record,
                                                      const ConfigNode& params, Context& context,
                                                      std::shared_ptr<const void>& library) {
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    for (const auto& lib : libraries_) {
      std::error_code ec;
      if (fs::equivalent(lib->path, record.library, ec)) library = lib;
    }
  }
  const Params validated = validate_params(schema(record.kind, record.name), params, record.name);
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
}

}  // namespace recede
