#pragma once
// The plugin contract. A plugin library exports one or more Descriptors with RECEDE_PLUGIN (see
// plugin_export.hpp). The registry reads a descriptor without constructing anything, refuses an
// ABI or layout mismatch before any create(), and wraps every created object in a PluginPtr that
// keeps the library loaded until the object is gone. Optional behaviour is typed: a Feature is an
// interface the plugin class also derives from (asked for with feature<F>()), a Property a flag.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>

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

/// Optional interfaces a plugin class may implement besides its kind's interface; each is a small
/// abstract class (SceneUpdates, MovingObstacles, PathCost) with `static constexpr Feature
/// kFeature`. The core asks for them by type (feature<F>()); the descriptor's FeatureSet is
/// derived from the class (features_of<T>() in features.hpp), never written by hand.
enum class Feature : std::uint32_t {
  kSceneUpdates = 1u << 0,     ///< scene: the world changes during a run (scene_stream.hpp)
  kMovingObstacles = 1u << 1,  ///< collision: obstacles move without a rebuild (collision.hpp)
  kPathCost = 1u << 2,         ///< controller: cost of a task without executing it
};
inline constexpr Feature kAllFeatures[] = {Feature::kSceneUpdates, Feature::kMovingObstacles,
                                           Feature::kPathCost};
/// "scene_updates", "moving_obstacles", "path_cost".
const char* to_string(Feature feature) noexcept;

namespace detail {
struct FeatureAccess;
}  // namespace detail

/// The features of a plugin class. Only features_of<T>() and features_in() make one, so a set
/// always describes a real class.
class FeatureSet final {
 public:
  constexpr FeatureSet() noexcept = default;
  constexpr bool has(Feature f) const noexcept {
    return (bits_ & static_cast<std::uint32_t>(f)) != 0;
  }
  constexpr std::uint32_t bits() const noexcept { return bits_; }
  constexpr bool operator==(const FeatureSet&) const noexcept = default;

 private:
  friend struct detail::FeatureAccess;
  constexpr explicit FeatureSet(std::uint32_t bits) noexcept : bits_(bits) {}
  std::uint32_t bits_ = 0;
};

/// Facts about a plugin that are not interfaces, declared in PluginInfo::properties and combined
/// with `|`. The conformance suite and the core act on some of them (noted).
enum class Property : std::uint32_t {
  kDeterministic = 1u << 0,  ///< the same inputs and seed give the same result (conformance)
  kSeeded = 1u << 1,         ///< randomised, reproducible from the seed
  kThreads = 1u << 2,        ///< uses several threads
  /// planner: solves the conformance wall and narrow-passage problems within their limits
  kProbabilisticallyComplete = 1u << 3,
  kAnytime = 1u << 4,        ///< planner: improves its solution until the time limit
  kOptimizing = 1u << 5,     ///< planner: minimises path cost
  kThreadSafe = 1u << 6,     ///< collision: concurrent queries on one object (conformance)
  kSelfCollision = 1u << 7,  ///< collision: checks robot self-collision
  kMeshes = 1u << 8,         ///< collision, scene: mesh obstacles
  kOctree = 1u << 9,         ///< collision, scene: octree obstacles
  kPadding = 1u << 10,       ///< collision: pads the robot geometry
  kBatch = 1u << 11,         ///< collision: batched queries
  kConservative = 1u << 12,  ///< collision: may report contact where there is none, never less
  kPathTracking = 1u << 13,  ///< controller: follows the path's geometry, not only its waypoints
  kDynamic = 1u << 14,       ///< simulator: integrates dynamics (the core records applied jerk)
  kKinematic = 1u << 15,     ///< simulator: integrates the commanded jerk exactly
};
inline constexpr Property kAllProperties[] = {
    Property::kDeterministic, Property::kSeeded,
    Property::kThreads,       Property::kProbabilisticallyComplete,
    Property::kAnytime,       Property::kOptimizing,
    Property::kThreadSafe,    Property::kSelfCollision,
    Property::kMeshes,        Property::kOctree,
    Property::kPadding,       Property::kBatch,
    Property::kConservative,  Property::kPathTracking,
    Property::kDynamic,       Property::kKinematic,
};
/// "deterministic", "seeded", ... (the names `recede plugins` lists).
const char* to_string(Property property) noexcept;

/// A set of Property flags.
class Properties final {
 public:
  constexpr Properties() noexcept = default;
  constexpr Properties(Property p) noexcept : bits_(static_cast<std::uint32_t>(p)) {}  // NOLINT
  constexpr bool has(Property p) const noexcept {
    return (bits_ & static_cast<std::uint32_t>(p)) != 0;
  }
  constexpr std::uint32_t bits() const noexcept { return bits_; }
  constexpr Properties operator|(Properties other) const noexcept {
    Properties out;
    out.bits_ = bits_ | other.bits_;
    return out;
  }
  constexpr bool operator==(const Properties&) const noexcept = default;

 private:
  std::uint32_t bits_ = 0;
};
constexpr Properties operator|(Property a, Property b) noexcept { return Properties(a) | b; }

/// The capability names of a plugin, comma-separated: its features, then its properties, each in
/// declaration order (what `recede plugins` and the conformance reports show).
std::string capability_list(FeatureSet features, Properties properties);

/// The optional interface F of `object` (F::kFeature names it), or null when its class does not
/// implement it. The one way the core and plugins ask for a feature.
template <class F>
F* feature(PluginObject& object) noexcept {
  static_assert(std::is_same_v<decltype(F::kFeature), const Feature>, "F is no feature interface");
  return dynamic_cast<F*>(&object);
}
template <class F>
const F* feature(const PluginObject& object) noexcept {
  static_assert(std::is_same_v<decltype(F::kFeature), const Feature>, "F is no feature interface");
  return dynamic_cast<const F*>(&object);
}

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
  Properties properties{};       ///< declared flags
  FeatureSet features{};         ///< the optional interfaces of the class create() makes
  SchemaFn schema = nullptr;
  Factory create = nullptr;
};

/// What a plugin author fills in (designated initialisers); RECEDE_PLUGIN adds the ABI fields.
struct PluginInfo {
  Kind kind = Kind::kPlanner;
  const char* name = "";
  const char* version = "1.0.0";
  const char* description = "";
  Properties properties{};  ///< e.g. Property::kDeterministic | Property::kSeeded
  /// recede::features_of<Class>() of the class create() makes (the registry checks every created
  /// object against it); leave it out when the class implements no Feature.
  FeatureSet features{};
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
