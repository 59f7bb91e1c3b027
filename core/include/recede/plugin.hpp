#pragma once
// The plugin contract. A plugin library exports one or more Descriptors with RECEDE_PLUGIN (see
// plugin_export.hpp). The registry reads a descriptor without constructing anything, refuses an
// ABI or layout mismatch before any create(), and wraps every created object in a PluginPtr that
// keeps the library loaded until the object is gone.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <recede/abi.hpp>
#include <recede/params.hpp>

namespace recede {

enum class Kind { kPlanner, kController, kCollision, kScene, kSimulator };
const char* to_string(Kind kind) noexcept;
/// Parses "planner", "controller", ...; throws std::invalid_argument otherwise.
Kind kind_from_string(std::string_view text);

/// Base of every object a plugin creates.
class PluginObject {
 public:
  virtual ~PluginObject();
  PluginObject() = default;
  PluginObject(const PluginObject&) = delete;
  PluginObject& operator=(const PluginObject&) = delete;
};

class Context;
using Factory = std::unique_ptr<PluginObject> (*)(const Params& params, Context& context);
using SchemaFn = ParamSchema (*)();

/// Everything the core knows about one plugin. Plain data with static storage in the plugin.
struct Descriptor {
  std::uint32_t abi_version = 0;      ///< RECEDE_ABI_VERSION the plugin was built against
  std::uint32_t descriptor_size = 0;  ///< sizeof(Descriptor) in the plugin
  std::uint64_t layout = 0;           ///< layout_tag() in the plugin (abi_layout.hpp)
  Kind kind = Kind::kPlanner;
  const char* name = "";         ///< unique within its kind, e.g. "direct", "mpc.tracking"
  const char* version = "";      ///< the plugin's own semantic version
  const char* description = "";  ///< one line
  /// Comma-separated capability flags, e.g. "thread_safe", "path_cost", "dynamic".
  const char* capabilities = "";
  SchemaFn schema = nullptr;
  Factory create = nullptr;
};

/// What a plugin author fills in (designated initialisers); RECEDE_PLUGIN adds the ABI fields.
struct PluginInfo {
  Kind kind = Kind::kPlanner;
  const char* name = "";
  const char* version = "1.0.0";
  const char* description = "";
  const char* capabilities = "";
  SchemaFn schema = nullptr;
  Factory create = nullptr;
};

/// Owns an object made by a plugin and keeps its library loaded: the object is destroyed first,
/// then the library reference is dropped. Move-only.
template <class T>
class PluginPtr final {
 public:
  PluginPtr() = default;
  PluginPtr(std::unique_ptr<T> object, std::shared_ptr<const void> library, std::string name)
      : library_(std::move(library)), object_(std::move(object)), name_(std::move(name)) {}
  PluginPtr(PluginPtr&&) noexcept = default;
  PluginPtr& operator=(PluginPtr&& other) noexcept {
    object_.reset();
    library_ = std::move(other.library_);
    object_ = std::move(other.object_);
    name_ = std::move(other.name_);
    return *this;
  }
  ~PluginPtr() { object_.reset(); }  // before library_ goes

  T* get() const noexcept { return object_.get(); }
  T* operator->() const noexcept { return object_.get(); }
  T& operator*() const noexcept { return *object_; }
  explicit operator bool() const noexcept { return static_cast<bool>(object_); }
  const std::string& name() const noexcept { return name_; }
  const std::shared_ptr<const void>& library() const noexcept { return library_; }
  /// Wraps another object from the same library (e.g. a clone) with the same lifetime guard.
  template <class U>
  PluginPtr<U> adopt(std::unique_ptr<U> object) const {
    return PluginPtr<U>(std::move(object), library_, name_);
  }

 private:
  std::shared_ptr<const void> library_;  // declared first: destroyed last
  std::unique_ptr<T> object_;
  std::string name_;
};

}  // namespace recede
