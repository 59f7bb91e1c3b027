#pragma once
// SceneUpdates: the optional feature of a scene plugin whose world changes during a run (a sensor
// stream, e.g. point clouds inserted into an OctoMap). The plugin class derives from SceneSource
// and SceneUpdates; the online loop then polls update() every check period (docs/online.md).
#include <optional>

#include <recede/scene_source.hpp>

namespace recede {

class SceneUpdates {
 public:
  static constexpr Feature kFeature = Feature::kSceneUpdates;
  virtual ~SceneUpdates();
  /// The scene as known at t_s [s since the start of execution, non-decreasing between calls]
  /// when it changed since the previous call (SceneSource::load() is the scene at t = 0), else
  /// nullopt. Data that cannot be read at its time throws TaskError with the reason: the run
  /// stops safely and records it. Errors that can be found before the run belong in the plugin's
  /// create().
  virtual std::optional<Scene> update(double t_s) = 0;
};

}  // namespace recede
