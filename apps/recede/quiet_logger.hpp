#pragma once
// The logger of the CLI's tools (bench, sweep, experiment, regions), which create plugins outside
// a pipeline run (with a recede::RunContext).
#include <iostream>
#include <string>
#include <string_view>
#include <utility>

#include <recede/context.hpp>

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

}  // namespace recede::cli
