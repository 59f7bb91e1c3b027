#pragma once
// Scene: obstacles in the robot base frame W. A value type; collision backends build their own
// acceleration structures from it.
#include <filesystem>
#include <string>
#include <vector>

#include <recede/geometry.hpp>

namespace recede {

class ConfigNode;

struct Obstacle {
  std::string name;
  Shape shape;
  Pose X_WO;  ///< pose of the obstacle's centre frame in the base frame
};

class Scene final {
 public:
  Scene() = default;
  explicit Scene(std::vector<Obstacle> obstacles);
  const std::vector<Obstacle>& obstacles() const noexcept { return obstacles_; }
  void add(Obstacle obstacle);
  bool empty() const noexcept { return obstacles_.empty(); }

 private:
  std::vector<Obstacle> obstacles_;
};

/// Parses a sequence of obstacles:
///   - {name: a, type: box, size: [x,y,z], position: [x,y,z], orientation_xyzw: [0,0,0,1]}
///   - {type: cylinder|capsule, radius: r, length: l, ...}, {type: sphere, radius: r, ...}
///   - {type: mesh, mesh: file.stl, scale: [1,1,1], ...}
/// Errors are ConfigErrors at the offending key.
std::vector<Obstacle> parse_obstacles(const ConfigNode& sequence);

/// A scene file: a map with `obstacles:` (and optional `frame: base`).
Scene load_scene_file(const std::filesystem::path& file);

}  // namespace recede
