// A run's output folder: every file written atomically, metrics.json saying "run in progress"
// until the run's own replaces it.
#include "outputs.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <system_error>
#include <unistd.h>

#include <nlohmann/json.hpp>

namespace recede {

namespace fs = std::filesystem;

namespace {

/// A temporary name beside `file` (hidden, unique to this process and moment).
fs::path temporary_name(const fs::path& file) {
  const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
  // Appended piece by piece: GCC 12 reports a false -Wrestrict on `"." + std::string`.
  std::string name = ".";
  name.append(file.filename().string())
      .append(".")
      .append(std::to_string(::getpid()))
      .append(".")
      .append(std::to_string(ticks))
      .append(".tmp");
  return file.parent_path() / name;
}

[[noreturn]] void write_failed(const fs::path& file, const std::string& why) {
  throw Error("cannot write '" + file.string() + "': " + why, ExitCode::kUsage);
}

std::string errno_text() { return errno != 0 ? std::strerror(errno) : "I/O error"; }

}  // namespace

namespace pipeline {

/// A run's files, each atomically, metrics.json last (until then it says "run in progress").
void write_run_outputs(const fs::path& dir, const RunOutcome& out, const ConfigNode& resolved,
                       const Trajectory& trajectory, const RobotModel& robot,
                       const std::string& events_csv) {
  write_file_atomic(dir / "config.resolved.yaml", resolved.to_yaml());
  write_trajectory_csv(dir / "trajectory.csv", trajectory, robot.joint_names());
  if (!events_csv.empty()) write_file_atomic(dir / "events.csv", events_csv);
  write_file_atomic(dir / "metrics.json", out.metrics_json + "\n");
}

void record_failure(const fs::path& out_dir, const std::string& message, ExitCode code) noexcept {
  if (out_dir.empty()) return;
  try {
    write_failure_metrics(out_dir, message, static_cast<int>(code));
  } catch (...) {  // NOLINT(bugprone-empty-catch): the original error is rethrown by the caller
  }
}

}  // namespace pipeline

void write_file_atomic(const fs::path& file, const std::function<void(std::ostream&)>& write) {
  const fs::path tmp = temporary_name(file);
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    errno = 0;
    if (!out) write_failed(file, "cannot create a temporary file beside it: " + errno_text());
    write(out);
    out.flush();
    if (!out) write_failed(file, errno_text());
    out.close();
    if (!out) write_failed(file, errno_text());
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec) write_failed(file, "cannot rename the temporary file into place: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void write_file_atomic(const fs::path& file, std::string_view content) {
  write_file_atomic(file, [content](std::ostream& os) {
    os.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

PartialFile::PartialFile(fs::path file)
    : file_(std::move(file)), partial_(file_.string() + ".partial") {
  errno = 0;
  out_.open(partial_, std::ios::binary | std::ios::trunc);
  if (!out_) write_failed(partial_, errno_text());
}

void PartialFile::check() {
  if (!out_) write_failed(partial_, errno_text());
}

void PartialFile::commit() {
  out_.flush();
  check();
  out_.close();
  check();
  std::error_code ec;
  fs::rename(partial_, file_, ec);
  if (ec)
    write_failed(file_, "cannot rename " + partial_.string() + " into place: " + ec.message());
}

void create_output_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw Error("output folder '" + dir.string() + "' (--out) cannot be created" +
                    (ec ? ": " + ec.message() : ": a file of that name is in the way"),
                ExitCode::kUsage);
}

void begin_run_output(const fs::path& out_dir) {
  if (out_dir.empty()) return;
  create_output_folder(out_dir);
  std::error_code ec;
  const nlohmann::json m = {{"success", false},
                            {"message", "run in progress"},
                            {"error", "run in progress"},
                            {"exit_code", nullptr}};
  write_file_atomic(out_dir / "metrics.json", m.dump(2) + "\n");
  for (const char* stale : {"trajectory.csv", "config.resolved.yaml", "events.csv"})
    fs::remove(out_dir / stale, ec);  // a previous run's: they would not match this metrics.json
}

void write_failure_metrics(const fs::path& out_dir, const std::string& message, int exit_code) {
  const nlohmann::json m = {
      {"success", false}, {"message", message}, {"error", message}, {"exit_code", exit_code}};
  write_file_atomic(out_dir / "metrics.json", m.dump(2) + "\n");
}

ConfigNode load_run_config(const fs::path& file, const std::vector<std::string>& overrides,
                           const fs::path& out_dir) {
  begin_run_output(out_dir);
  try {
    return load_config(file, overrides);
  } catch (const Error& e) {
    pipeline::record_failure(out_dir, e.what(), e.exit_code());
    throw;
  }
}

}  // namespace recede
