#include "child_process.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <iostream>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <recede/error.hpp>

namespace recede::cli {

namespace {

void silence_output() {
  const int null = open("/dev/null", O_WRONLY);
  if (null < 0) return;
  dup2(null, STDOUT_FILENO);
  dup2(null, STDERR_FILENO);
  close(null);
}

[[noreturn]] void child_main(const ChildBody& body, int fd, bool silence, pid_t parent) {
  // A child outliving its parent (killed by a test runner, say) would go on running plugin code.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(1);
  if (silence) silence_output();
  std::string out;
  try {
    out = body(fd);
  } catch (const std::exception& e) {
    out = std::string("ERROR\t1\t") + e.what();
  }
  write_all(fd, out + "\n");
  close(fd);
  std::cout.flush();
  std::cerr.flush();
  _exit(0);
}

/// Milliseconds until `deadline` for poll() (-1: none).
int poll_ms(Clock::time_point deadline) {
  if (deadline == Clock::time_point::max()) return -1;
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  return static_cast<int>(std::max<long long>(0, std::min<long long>(left.count(), 1 << 30)));
}

/// Reads the child's pipe until EOF or the deadline (then SIGKILLs it).
void collect(int fd, pid_t pid, const Deadline& deadline, ChildOutput& r) {
  Clock::time_point until = deadline("");
  char buf[4096];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int ready = poll(&p, 1, poll_ms(until));
    if (ready == 0) {
      r.timed_out = true;
      kill(pid, SIGKILL);
      return;
    }
    if (ready < 0) {
      if (errno == EINTR) continue;
      return;
    }
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) return;  // EOF: the child closed the pipe (exited or crashed)
    const std::string_view chunk(buf, static_cast<std::size_t>(n));
    r.text.append(chunk);
    until = deadline(chunk);
  }
}

}  // namespace

void write_all(int fd, std::string_view text) {
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = write(fd, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    off += static_cast<std::size_t>(n);
  }
}

ChildOutput run_child(const ChildBody& body, const Deadline& deadline, bool silence) {
  int fds[2];
  if (pipe(fds) != 0) throw Error(std::string("pipe: ") + std::strerror(errno), ExitCode::kError);
  std::cout.flush();
  std::cerr.flush();
  const auto t0 = Clock::now();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("fork: ") + std::strerror(errno), ExitCode::kError);
  if (pid == 0) {
    close(fds[0]);
    child_main(body, fds[1], silence, parent);
  }
  close(fds[1]);
  ChildOutput r;
  collect(fds[0], pid, deadline, r);
  close(fds[0]);
  while (waitpid(pid, &r.status, 0) < 0 && errno == EINTR) {
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

ChildOutput run_child(const std::function<std::string()>& body, double timeout_s, bool silence) {
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(timeout_s));
  return run_child([&](int) { return body(); }, [until](std::string_view) { return until; },
                   silence);
}

std::string signal_text(int sig) {
  const char* name = sig == SIGSEGV   ? "SIGSEGV"
                     : sig == SIGABRT ? "SIGABRT"
                     : sig == SIGBUS  ? "SIGBUS"
                     : sig == SIGFPE  ? "SIGFPE"
                     : sig == SIGILL  ? "SIGILL"
                     : sig == SIGKILL ? "SIGKILL"
                     : sig == SIGTERM ? "SIGTERM"
                                      : "signal";
  return std::string(name) + " (signal " + std::to_string(sig) + ", " + strsignal(sig) + ")";
}

}  // namespace recede::cli
