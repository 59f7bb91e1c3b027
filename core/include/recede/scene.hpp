#pragma once
// Scene: obstacles in the robot base frame W. A value type; collision backends build their own
// acceleration structures from it. Obstacles may move (ObstacleMotion): Scene::poses_at(t) gives
// their poses at time t [s] since the start of the run; X_WO is the pose at t = 0.
#include <filesystem>
#include <string>
#include <vector>

#include <recede/geometry.hpp>

namespace recede {

class ConfigNode;

/// A pose at a time [s] (base frame).
struct TimedPose {
  double t_s = 0.0;
  Pose X_WO;
};

/// How an obstacle moves. kConstantVelocity: X_WO translated by velocity_m_s * t. kWaypoints:
/// position interpolated linearly and orientation by slerp between waypoints with strictly
/// increasing t_s; before the first / after the last the end pose holds, or with `cyclic` the
/// motion repeats with period t_last - t_first.
struct ObstacleMotion {
  enum class Type { kStatic, kConstantVelocity, kWaypoints };
  Type type = Type::kStatic;
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  std::vector<TimedPose> waypoints;
  bool cyclic = false;
};

struct Obstacle {
  std::string name;
  Shape shape;
  Pose X_WO;  ///< pose of the obstacle's centre frame in the base frame (at t = 0 when moving)
  ObstacleMotion motion;
  /// Pose at time t_s [s] (X_WO when static).
  Pose pose_at(double t_s) const;
  /// Upper bound on the speed of any point of the obstacle [m/s] (0 when static).
  double max_speed_m_s() const;
};

class Scene final {
 public:
  Scene() = default;
  explicit Scene(std::vector<Obstacle> obstacles);
  const std::vector<Obstacle>& obstacles() const noexcept { return obstacles_; }
  void add(Obstacle obstacle);
  bool empty() const noexcept { return obstacles_.empty(); }
  /// True when any obstacle moves.
  bool dynamic() const noexcept;
  /// Every obstacle's pose at t_s [s], in obstacles() order.
  std::vector<Pose> poses_at(double t_s) const;

 private:
  std::vector<Obstacle> obstacles_;
};

/// Bounds on every obstacle number that reaches a collision backend or the online loop (they are
/// in docs/config_reference.md): box sides, radii and lengths in (0, kMaxObstacleExtentM] m, mesh
/// scale in (0, kMaxObstacleScale], each position coordinate within +-kMaxObstaclePositionM m,
/// waypoint times within +-kMaxWaypointTimeS s, speed (Obstacle::max_speed_m_s) at most
/// kMaxObstacleSpeedMS m/s.
inline constexpr double kMaxObstacleExtentM = 1e3;
inline constexpr double kMaxObstacleScale = 1e3;
inline constexpr double kMaxObstaclePositionM = 1e4;
inline constexpr double kMaxWaypointTimeS = 1e6;
inline constexpr double kMaxObstacleSpeedMS = 100.0;

/// "" when the obstacle is within the bounds above, else what is out of range.
std::string obstacle_bounds_error(const Obstacle& obstacle);

/// Parses a sequence of obstacles:
///   - {name: a, type: box, size: [x,y,z], position: [x,y,z], orientation_xyzw: [0,0,0,1]}
///   - {type: cylinder|capsule, radius: r, length: l, ...}, {type: sphere, radius: r, ...}
///   - {type: mesh, mesh: file.stl, scale: [1,1,1], ...}
/// Moving obstacles add `velocity_m_s: [vx, vy, vz]`, or `waypoints: [{t_s: 0, position: [...],
/// orientation_xyzw: [...]}, ...]` (strictly increasing t_s) with optional `cyclic: true`.
/// Errors (also a number outside the bounds above) are ConfigErrors at the offending key.
std::vector<Obstacle> parse_obstacles(const ConfigNode& sequence);

/// A scene file: a map with `obstacles:` (and optional `frame: base`).
Scene load_scene_file(const std::filesystem::path& file);

}  // namespace recede
