// `recede conformance`: the runner around the installed suite headers.
//
// Isolation: fork() without exec(). The parent never loads a plugin: it parses the arguments,
// then forks one child to probe the target (load the library, list its plugins) and one child
// per case. Each child loads the registry, the reference robot and the plugin itself, runs one
// case and writes one line to a pipe. The parent is single-threaded when it forks, so the child
// is a clean copy; this is cheaper than exec and needs no hidden subcommand. A child that
// crashes (signal), aborts, exits without a result, or outlives --timeout-s (then SIGKILLed) is a
// FAIL naming the signal or the timeout, and the suite goes on.
#include "conformance.hpp"

#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <fnmatch.h>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <poll.h>
#include <signal.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include <recede/conformance/suite.hpp>
#include <recede/error.hpp>
#include <recede/registry.hpp>

#ifndef RECEDE_SOURCE_ROBOT_DIR
#define RECEDE_SOURCE_ROBOT_DIR ""
#endif

namespace recede::cli {

namespace fs = std::filesystem;
namespace rc = recede::conformance;

namespace {

struct ChildOutput {
  std::string text;
  bool timed_out = false;
  int status = 0;  // waitpid status
  double wall_s = 0.0;
};

/// Forks; the child runs `body` (which writes to the fd) and _exits; the parent collects.
template <class Body>
ChildOutput run_child(Body body, double timeout_s, bool verbose) {
  int fds[2];
  if (pipe(fds) != 0) throw Error(std::string("pipe: ") + std::strerror(errno), ExitCode::kError);
  std::cout.flush();
  std::cerr.flush();
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("fork: ") + std::strerror(errno), ExitCode::kError);
  if (pid == 0) {
    close(fds[0]);
    if (!verbose) {
      const int null = open("/dev/null", O_WRONLY);
      if (null >= 0) {
        dup2(null, STDOUT_FILENO);
        dup2(null, STDERR_FILENO);
        close(null);
      }
    }
    std::string out;
    try {
      out = body();
    } catch (const std::exception& e) {
      out = std::string("ERROR\t1\t") + e.what();
    }
    out += "\n";
    std::size_t off = 0;
    while (off < out.size()) {
      const ssize_t n = write(fds[1], out.data() + off, out.size() - off);
      if (n <= 0) break;
      off += static_cast<std::size_t>(n);
    }
    close(fds[1]);
    std::cout.flush();
    _exit(0);
  }
  close(fds[1]);
  ChildOutput r;
  char buf[4096];
  for (;;) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int wait_ms = static_cast<int>(std::max(0.0, timeout_s - elapsed) * 1000.0);
    pollfd p{fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, wait_ms);
    if (ready == 0) {
      r.timed_out = true;
      kill(pid, SIGKILL);
      break;
    }
    if (ready < 0) {
      if (errno == EINTR) continue;
      break;
    }
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;  // EOF: the child closed the pipe (exited or crashed)
    r.text.append(buf, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  waitpid(pid, &r.status, 0);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string signal_text(int sig) {
  const char* name = sig == SIGSEGV   ? "SIGSEGV"
                     : sig == SIGABRT ? "SIGABRT"
                     : sig == SIGBUS  ? "SIGBUS"
                     : sig == SIGFPE  ? "SIGFPE"
                     : sig == SIGILL  ? "SIGILL"
                     : sig == SIGKILL ? "SIGKILL"
                                      : "signal";
  return std::string(name) + " (signal " + std::to_string(sig) + ", " + strsignal(sig) + ")";
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\t' || c == '\r') c = ' ';
  return s;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  return out;
}

fs::path self_exe() {
  std::error_code ec;
  return fs::read_symlink("/proc/self/exe", ec);
}

fs::path find_robot_dir(const std::string& given) {
  if (!given.empty()) {
    if (!fs::is_directory(given))
      throw Error("--robot '" + given + "' is not a folder", ExitCode::kUsage);
    return given;
  }
  if (const char* env = std::getenv("RECEDE_CONFORMANCE_ROBOT")) return env;
  const fs::path installed =
      self_exe().parent_path() / ".." / "share" / "recede" / "robots" / "panda";
  if (fs::is_directory(installed)) return fs::weakly_canonical(installed);
  const fs::path source = RECEDE_SOURCE_ROBOT_DIR;
  if (!source.empty() && fs::is_directory(source)) return source;
  throw Error(
      "no reference robot: pass --robot DIR (a folder with the Panda's URDF, limits.yaml, SRDF)",
      ExitCode::kUsage);
}

bool looks_like_path(const std::string& t) {
  return t.find('/') != std::string::npos ||
         (t.size() > 3 && t.compare(t.size() - 3, 3, ".so") == 0) || fs::exists(t);
}

struct Subject {
  Kind kind;
  std::string name, capabilities, library;
};

/// In a child: scans the plugin folders and loads the target library (if a path).
void load_plugins(const ConformanceArgs& args) {
  Registry& reg = Registry::instance();
  std::vector<fs::path> extra(args.plugin_paths.begin(), args.plugin_paths.end());
  reg.scan(extra);
  if (!args.all_builtin && looks_like_path(args.target)) reg.load_library(args.target);
}

struct Row {
  std::string plugin, test;
  rc::Outcome outcome;
  std::string message;
  double time_s;
};

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += (static_cast<unsigned char>(c) < 0x20 && c != '\n') ? ' ' : c;
    }
  }
  return o;
}

void write_junit(const std::string& file, const std::vector<Subject>& subjects,
                 const std::vector<Row>& rows) {
  std::ofstream out(file);
  if (!out) throw Error("cannot write the JUnit file '" + file + "'", ExitCode::kUsage);
  int fails = 0, skips = 0;
  double total = 0;
  for (const auto& r : rows) {
    fails += r.outcome == rc::Outcome::kFail;
    skips += r.outcome == rc::Outcome::kSkip;
    total += r.time_s;
  }
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<testsuites name=\"recede.conformance\" tests=\"" << rows.size() << "\" failures=\""
      << fails << "\" skipped=\"" << skips << "\" time=\"" << total << "\">\n";
  for (const auto& s : subjects) {
    const std::string id = std::string(to_string(s.kind)) + "." + s.name;
    int n = 0, f = 0, k = 0;
    double t = 0;
    for (const auto& r : rows)
      if (r.plugin == id)
        ++n, f += r.outcome == rc::Outcome::kFail, k += r.outcome == rc::Outcome::kSkip,
            t += r.time_s;
    out << "  <testsuite name=\"" << xml_escape(id) << "\" tests=\"" << n << "\" failures=\"" << f
        << "\" skipped=\"" << k << "\" time=\"" << t << "\">\n"
        << "    <properties><property name=\"library\" value=\"" << xml_escape(s.library) << "\"/>"
        << "<property name=\"capabilities\" value=\"" << xml_escape(s.capabilities)
        << "\"/></properties>\n";
    for (const auto& r : rows) {
      if (r.plugin != id) continue;
      out << "    <testcase classname=\"" << xml_escape(id) << "\" name=\"" << xml_escape(r.test)
          << "\" time=\"" << r.time_s << "\"";
      if (r.outcome == rc::Outcome::kPass) {
        out << "><system-out>" << xml_escape(r.message) << "</system-out></testcase>\n";
      } else if (r.outcome == rc::Outcome::kSkip) {
        out << "><skipped message=\"" << xml_escape(r.message) << "\"/></testcase>\n";
      } else {
        out << "><failure message=\"" << xml_escape(r.message) << "\"/></testcase>\n";
      }
    }
    out << "  </testsuite>\n";
  }
  out << "</testsuites>\n";
}

}  // namespace

int conformance(const ConformanceArgs& args) {
  if (args.target.empty() == !args.all_builtin)
    throw Error("give a plugin library or name, or --all-builtin (not both)", ExitCode::kUsage);
  if (!(args.timeout_s > 0)) throw Error("--timeout-s must be > 0", ExitCode::kUsage);
  std::optional<Kind> kind;
  if (!args.kind.empty()) {
    try {
      kind = kind_from_string(args.kind);
    } catch (const std::exception&) {
      throw Error(
          "--kind '" + args.kind + "': expected planner, controller, collision, scene or simulator",
          ExitCode::kUsage);
    }
  }
  rc::SuiteOptions options;
  for (const auto& kv : args.set_params) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("--set '" + kv + "': expected NAME=VALUE", ExitCode::kUsage);
    options.set_params[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  const fs::path robot_dir = find_robot_dir(args.robot_dir);
  if (!args.scene_fixtures.empty()) {
    if (!fs::is_directory(args.scene_fixtures))
      throw Error("--scene-fixtures '" + args.scene_fixtures + "' is not a folder",
                  ExitCode::kUsage);
    options.scene_fixtures = fs::absolute(args.scene_fixtures);
  }

  // 1. Probe in a child: which plugins does the target name?
  const ChildOutput probe = run_child(
      [&]() -> std::string {
        try {
          load_plugins(args);
          Registry& reg = Registry::instance();
          std::vector<PluginRecord> records;
          if (args.all_builtin) {
            records = reg.list();
          } else if (looks_like_path(args.target)) {
            const fs::path lib = fs::weakly_canonical(args.target);
            for (const auto& r : reg.list())
              if (fs::equivalent(r.library, lib)) records.push_back(r);
          } else {
            for (const auto& r : reg.list())
              if (r.name == args.target) records.push_back(r);
            if (records.empty())
              (void)reg.find(kind.value_or(Kind::kPlanner), args.target);  // throws, did-you-mean
          }
          std::string out;
          for (const auto& r : records)
            if (!kind || r.kind == *kind)
              out += std::string("PLUGIN\t") + to_string(r.kind) + "\t" + r.name + "\t" +
                     r.capabilities + "\t" + r.library.string() + "\n";
          if (out.empty())
            out = "ERROR\t3\tno " + (kind ? std::string(to_string(*kind)) + " " : std::string()) +
                  "plugin matches '" + args.target + "'";
          return out;
        } catch (const Error& e) {
          return "ERROR\t" + std::to_string(static_cast<int>(e.exit_code())) + "\t" +
                 one_line(e.what());
        }
      },
      args.timeout_s, false);
  if (probe.timed_out) throw PluginError("loading the plugin library timed out", args.target);
  if (WIFSIGNALED(probe.status))
    throw PluginError(
        "the plugin library crashed while loading: " + signal_text(WTERMSIG(probe.status)),
        args.target);
  std::vector<Subject> subjects;
  for (const auto& line : split(probe.text, '\n')) {
    const auto f = split(line, '\t');
    if (f.size() >= 3 && f[0] == "ERROR") {
      const int code = std::atoi(f[1].c_str());
      std::cerr << "recede conformance: " << f[2] << "\n";
      return code == 0 ? 3 : code;
    }
    if (f.size() >= 4 && f[0] == "PLUGIN")
      subjects.push_back({kind_from_string(f[1]), f[2], f[3], f.size() > 4 ? f[4] : ""});
  }
  if (subjects.empty()) {
    std::cerr << "recede conformance: no plugins found\n";
    return 3;
  }

  // 2. One child per (plugin, case).
  std::vector<Row> rows;
  const auto& cases = rc::all_cases();
  for (const auto& s : subjects) {
    const std::string id = std::string(to_string(s.kind)) + "." + s.name;
    std::cout << "== " << to_string(s.kind) << " '" << s.name << "' (" << s.library << ")"
              << (s.capabilities.empty() ? "" : " capabilities: " + s.capabilities) << "\n";
    std::cout << "   " << std::left << std::setw(34) << "TEST" << std::setw(6) << "RESULT"
              << std::setw(9) << " TIME"
              << "MESSAGE\n";
    const auto t_plugin = std::chrono::steady_clock::now();
    for (std::size_t ci = 0; ci < cases.size(); ++ci) {
      const rc::Case& c = cases[ci];
      if (!c.applies_to(s.kind)) continue;
      if (!args.filter.empty() && fnmatch(args.filter.c_str(), c.name.c_str(), 0) != 0 &&
          fnmatch(args.filter.c_str(), (id + "/" + c.name).c_str(), 0) != 0)
        continue;
      if (args.list) {
        std::cout << "   " << c.name << "\n";
        continue;
      }
      char tmpl[] = "/tmp/recede_conformance_XXXXXX";
      const char* scratch = mkdtemp(tmpl);
      rc::SuiteOptions o = options;
      o.scratch_dir = scratch != nullptr ? fs::path(scratch) : fs::temp_directory_path();
      const ChildOutput out = run_child(
          [&]() -> std::string {
            load_plugins(args);
            const PluginRecord& record = Registry::instance().find(s.kind, s.name);
            const RobotModel robot = RobotModel::load(rc::robot_files(robot_dir));
            rc::Harness h(record, robot, o);
            const rc::CaseResult r = rc::run_case(c, h);
            return std::string("RESULT\t") + rc::to_string(r.outcome) + "\t" + one_line(r.message);
          },
          args.timeout_s, args.verbose);
      std::error_code ec;
      if (scratch != nullptr) fs::remove_all(scratch, ec);
      Row row{id, c.name, rc::Outcome::kFail, "", out.wall_s};
      const auto f = split(out.text.substr(0, out.text.find('\n')), '\t');
      if (out.timed_out) {
        row.message =
            "timeout: no result after " + std::to_string(args.timeout_s) + " s (child killed)";
      } else if (WIFSIGNALED(out.status)) {
        row.message = "crashed: " + signal_text(WTERMSIG(out.status));
      } else if (f.size() >= 2 && f[0] == "RESULT") {
        row.outcome = f[1] == "PASS"   ? rc::Outcome::kPass
                      : f[1] == "SKIP" ? rc::Outcome::kSkip
                                       : rc::Outcome::kFail;
        row.message = f.size() > 2 ? f[2] : "";
      } else if (f.size() >= 3 && f[0] == "ERROR") {
        row.message = "setup error: " + f[2];
      } else {
        row.message = "the child exited (status " + std::to_string(WEXITSTATUS(out.status)) +
                      ") without a result";
      }
      char t[16];
      std::snprintf(t, sizeof t, "%7.2fs ", row.time_s);
      std::cout << "   " << std::left << std::setw(34) << c.name << std::setw(6)
                << rc::to_string(row.outcome) << t << row.message << "\n";
      std::cout.flush();
      rows.push_back(row);
    }
    if (!args.list)
      std::cout
          << "   (" << id << ": "
          << std::chrono::duration<double>(std::chrono::steady_clock::now() - t_plugin).count()
          << " s)\n";
  }
  if (args.list) return 0;
  int fails = 0, passes = 0, skips = 0;
  for (const auto& r : rows) {
    fails += r.outcome == rc::Outcome::kFail;
    passes += r.outcome == rc::Outcome::kPass;
    skips += r.outcome == rc::Outcome::kSkip;
  }
  std::cout << passes << " passed, " << fails << " failed, " << skips << " skipped ("
            << subjects.size() << " plugin" << (subjects.size() == 1 ? "" : "s") << ")\n";
  if (!args.junit.empty()) write_junit(args.junit, subjects, rows);
  if (rows.empty()) {
    std::cerr << "recede conformance: no case matches the filter '" << args.filter << "'\n";
    return static_cast<int>(ExitCode::kUsage);
  }
  return fails == 0 ? 0 : 1;
}

}  // namespace recede::cli
