#pragma once
// A function run in a forked child process, so that a crash or a hang in plugin code ends the
// child, not recede. Used by `recede conformance` (one child per case) and `recede run` (the
// pipeline). fork() without exec(): the parent must be single-threaded and must not have loaded
// plugins, so the child is a clean copy.
#include <chrono>
#include <functional>
#include <string>
#include <string_view>

namespace recede::cli {

struct ChildOutput {
  std::string text;        ///< everything the child wrote to its pipe
  bool timed_out = false;  ///< the deadline passed: the child was SIGKILLed
  int status = 0;          ///< waitpid status
  double wall_s = 0.0;
};

using Clock = std::chrono::steady_clock;

/// The child's part: gets the write end of the pipe (for progress lines), returns its result
/// text. An exception becomes "ERROR\t1\t<what>". The child then _exits(0).
using ChildBody = std::function<std::string(int fd)>;
/// The parent's deadline, asked again after every chunk the child writes (`chunk`: the new
/// text); Clock::time_point::max() for none.
using Deadline = std::function<Clock::time_point(std::string_view chunk)>;

/// Forks and waits. `silence`: the child's stdout and stderr go to /dev/null.
ChildOutput run_child(const ChildBody& body, const Deadline& deadline, bool silence);
/// The same with a fixed time limit [s] from the start.
ChildOutput run_child(const std::function<std::string()>& body, double timeout_s, bool silence);

/// Writes all of `text` to `fd` (retrying short writes).
void write_all(int fd, std::string_view text);

/// "SIGSEGV (signal 11, Segmentation fault)".
std::string signal_text(int sig);

}  // namespace recede::cli
