#pragma once
// Context: what a plugin's factory may use — the robot, the scene, a seed, a logger, and other
// plugins by name (a planner can make a controller to score paths). Valid for the plugin's life.
#include <cstdint>
#include <random>
#include <string>
#include <string_view>

#include <recede/plugin.hpp>

namespace recede {

class RobotModel;
class Scene;
class Planner;
class Controller;
class CollisionChecker;
class ConfigNode;

enum class LogLevel { kDebug, kInfo, kWarning, kError };

class Logger {
 public:
  virtual ~Logger();
  virtual void log(LogLevel level, std::string_view message) = 0;
  void info(std::string_view m) { log(LogLevel::kInfo, m); }
  void warn(std::string_view m) { log(LogLevel::kWarning, m); }
};

class Context {
 public:
  virtual ~Context();
  virtual const RobotModel& robot() const = 0;
  virtual const Scene& scene() const = 0;
  /// The run's seed (--seed); the same seed gives the same results.
  virtual std::uint64_t seed() const = 0;
  /// A generator seeded from the run seed and `stream` (e.g. the plugin name), so independent
  /// users get independent, reproducible streams.
  std::mt19937_64 make_rng(std::string_view stream) const;
  virtual Logger& logger() = 0;
  /// Creates another plugin by name through the process registry (Registry::instance());
  /// `params` is validated against its schema. Override only to create plugins differently.
  virtual PluginPtr<Planner> make_planner(std::string_view name, const ConfigNode& params);
  virtual PluginPtr<Controller> make_controller(std::string_view name, const ConfigNode& params);
  virtual PluginPtr<CollisionChecker> make_collision(std::string_view name,
                                                     const ConfigNode& params);
};

/// A Context over a robot, a scene, a seed and a logger that the caller owns and keeps alive for
/// the plugins' lives; the scene may be swapped (e.g. between benchmark problems). What a run
/// and the CLI's tools give their plugins.
class RunContext final : public Context {
 public:
  RunContext(const RobotModel& robot, const Scene& scene, std::uint64_t seed, Logger& logger)
      : robot_(robot), scene_(&scene), seed_(seed), logger_(logger) {}
  const RobotModel& robot() const override { return robot_; }
  const Scene& scene() const override { return *scene_; }
  void set_scene(const Scene& scene) { scene_ = &scene; }
  std::uint64_t seed() const override { return seed_; }
  Logger& logger() override { return logger_; }

 private:
  const RobotModel& robot_;
  const Scene* scene_;
  std::uint64_t seed_;
  Logger& logger_;
};

}  // namespace recede
