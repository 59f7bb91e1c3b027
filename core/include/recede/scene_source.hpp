#pragma once
// SceneSource: a scene plugin produces the obstacles of a run (from a file, a map, a sensor...).
#include <recede/plugin.hpp>
#include <recede/scene.hpp>

namespace recede {

class SceneSource : public PluginObject {
 public:
  ~SceneSource() override;
  /// The scene; errors in the source data are ConfigErrors naming the file and position.
  virtual Scene load() = 0;
};

}  // namespace recede
