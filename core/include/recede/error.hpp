#pragma once
// Errors thrown at recede's boundaries. Each carries the process exit code the CLI returns for it:
// 2 invalid usage or config, 3 plugin load error, 4 the task failed. 5 is the CLI's own: a plugin
// crashed or overran its time limit in an isolated `recede run`.
#include <stdexcept>
#include <string>

namespace recede {

enum class ExitCode : int {
  kSuccess = 0,
  kError = 1,
  kUsage = 2,
  kPlugin = 3,
  kTaskFailed = 4,
  kPluginFault = 5,
};

/// Base of every recede error.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, ExitCode code = ExitCode::kUsage)
      : std::runtime_error(message), code_(code) {}
  ExitCode exit_code() const noexcept { return code_; }

 private:
  ExitCode code_;
};

/// A position in a source file; line and column are 1-based, 0 means unknown.
struct SourceMark {
  std::string file;
  int line = 0;
  int column = 0;
  /// "file:line:column" (parts that are unknown are left out).
  std::string str() const;
};

/// Invalid configuration or input data: names the file, line, column and key path.
class ConfigError : public Error {
 public:
  ConfigError(const std::string& message, SourceMark mark, std::string key_path = {});
  const SourceMark& mark() const noexcept { return mark_; }
  const std::string& key_path() const noexcept { return key_path_; }
  /// The message without the position prefix.
  const std::string& detail() const noexcept { return detail_; }

 private:
  SourceMark mark_;
  std::string key_path_;
  std::string detail_;
};

/// A plugin that cannot be found, loaded, or constructed: names the plugin and the library.
class PluginError : public Error {
 public:
  PluginError(const std::string& message, std::string plugin = {}, std::string library = {});
  const std::string& plugin() const noexcept { return plugin_; }
  const std::string& library() const noexcept { return library_; }

 private:
  std::string plugin_;
  std::string library_;
};

/// The requested task cannot be done (start in collision, no plan, not converged, ...).
class TaskError : public Error {
 public:
  explicit TaskError(const std::string& message) : Error(message, ExitCode::kTaskFailed) {}
};

}  // namespace recede
