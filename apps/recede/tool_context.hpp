#pragma once
// The plugin context and logger of the CLI's tools (bench, sweep, experiment, regions), which
// create plugins outside a pipeline run.
#include <cstdint>
#include <iostream>
#include <string>
#include <string_view>
#include <utility>

#include <recede/context.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace recede::cli {

/// Warnings and errors only, on stderr with the tool's name; plugins' info lines would drown a
/// tool's progress output.
class QuietLogger final : public Logger {
 public:
  explicit QuietLogger(std::string tool = "recede") : tool_(std::move(tool)) {}
  void log(LogLevel level, std::string_view message) override {
    if (level < LogLevel::kWarning) return;
    std::cerr << "[" << tool_ << (level == LogLevel::kWarning ? " warning" : " error") << "] "
              << message << "\n";
  }

 private:
  std::string tool_;
};

/// A robot, a scene the tool may swap between problems, a seed and a logger; none owned.
class ToolContext final : public Context {
 public:
  ToolContext(const RobotModel& robot, const Scene& scene, std::uint64_t seed, Logger& logger)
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

}  // namespace recede::cli
