#pragma once
// The optional plugin features as types: features_of<T>() derives a class's FeatureSet at compile
// time (what PluginInfo::features takes), features_in() the FeatureSet of a created object, and
// require_feature<F>() asks for one that a call site cannot do without.
#include <string>
#include <string_view>
#include <type_traits>

#include <recede/collision.hpp>
#include <recede/controller.hpp>
#include <recede/error.hpp>
#include <recede/plugin.hpp>
#include <recede/scene_stream.hpp>

namespace recede {

namespace detail {
struct FeatureAccess {
  static constexpr FeatureSet make(std::uint32_t bits) noexcept { return FeatureSet(bits); }
};
template <class T, class... F>
constexpr FeatureSet features_among() noexcept {
  std::uint32_t bits = 0;
  ((bits |= std::is_base_of_v<F, T> ? static_cast<std::uint32_t>(F::kFeature) : 0u), ...);
  return FeatureAccess::make(bits);
}
}  // namespace detail

/// The features plugin class T implements (the feature interfaces it derives from).
template <class T>
constexpr FeatureSet features_of() noexcept {
  static_assert(std::is_base_of_v<PluginObject, T>, "features_of<T>: T must be a plugin class");
  return detail::features_among<T, SceneUpdates, MovingObstacles, PathCost>();
}

/// The features `object` implements, asked by type.
FeatureSet features_in(const PluginObject& object) noexcept;

/// feature<F>(object), or PluginError "<who> does not implement <feature>" when it has none.
template <class F>
F& require_feature(PluginObject& object, std::string_view who) {
  if (F* f = feature<F>(object)) return *f;
  throw PluginError(std::string(who) + " does not implement the feature '" +
                    to_string(F::kFeature) + "'");
}

}  // namespace recede
