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
#include <fnmatch.h>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <sys/wait.h>

#include <recede/conformance/suite.hpp>
#include <recede/error.hpp>
#include <recede/registry.hpp>

#include "child_process.hpp"

#ifndef RECEDE_SOURCE_ROBOT_DIR
#define RECEDE_SOURCE_ROBOT_DIR ""
#endif
#ifndef RECEDE_SOURCE_FIXTURES_DIR
#define RECEDE_SOURCE_FIXTURES_DIR ""
#endif

namespace recede::cli {

namespace fs = std::filesystem;
namespace rc = recede::conformance;

namespace {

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

/// The scene fixtures: --scene-fixtures, else the installed <prefix>/share/recede/data/conformance,
/// else the source tree's data/conformance; empty when none exists.
fs::path find_fixtures_dir(const std::string& given) {
  if (!given.empty()) {
    if (!fs::is_directory(given))
      throw Error("--scene-fixtures '" + given + "' is not a folder", ExitCode::kUsage);
    return fs::absolute(given);
  }
  const fs::path installed =
      self_exe().parent_path() / ".." / "share" / "recede" / "data" / "conformance";
  if (fs::is_directory(installed)) return fs::weakly_canonical(installed);
  const fs::path source = RECEDE_SOURCE_FIXTURES_DIR;
  if (!source.empty() && fs::is_directory(source)) return source;
  return {};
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

/// The JUnit file for a run that ended before any case: one failed "load" case with the error.
void write_junit_error(const std::string& file, const std::string& target, const Error& error) {
  std::ofstream out(file);
  if (!out) return;  // the error being reported matters more than this file
  const std::string name = xml_escape(target.empty() ? "recede.conformance" : target);
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<testsuites name=\"recede.conformance\" tests=\"1\" failures=\"1\" skipped=\"0\" "
         "time=\"0\">\n"
      << "  <testsuite name=\"" << name
      << "\" tests=\"1\" failures=\"1\" skipped=\"0\" time=\"0\">\n"
      << "    <properties><property name=\"exit_code\" value=\""
      << static_cast<int>(error.exit_code()) << "\"/></properties>\n"
      << "    <testcase classname=\"" << name << "\" name=\"load\" time=\"0\"><failure message=\""
      << xml_escape(error.what()) << "\"/></testcase>\n"
      << "  </testsuite>\n</testsuites>\n";
}

/// Everything the cases share, from the arguments (usage errors are thrown here).
struct Setup {
  std::optional<Kind> kind;
  rc::SuiteOptions options;
  fs::path robot_dir;
};

Setup read_setup(const ConformanceArgs& args) {
  if (args.target.empty() == !args.all_builtin)
    throw Error("give a plugin library or name, or --all-builtin (not both)", ExitCode::kUsage);
  if (!(args.timeout_s > 0)) throw Error("--timeout-s must be > 0", ExitCode::kUsage);
  Setup s;
  if (!args.kind.empty()) {
    try {
      s.kind = kind_from_string(args.kind);
    } catch (const std::exception&) {
      throw Error(
          "--kind '" + args.kind + "': expected planner, controller, collision, scene or simulator",
          ExitCode::kUsage);
    }
  }
  for (const auto& kv : args.set_params) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error("--set '" + kv + "': expected NAME=VALUE", ExitCode::kUsage);
    s.options.set_params[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  s.robot_dir = find_robot_dir(args.robot_dir);
  s.options.scene_fixtures = find_fixtures_dir(args.scene_fixtures);
  return s;
}

/// In the probe child: the records the target names, as PLUGIN lines.
std::string probe_records(const ConformanceArgs& args, const std::optional<Kind>& kind) {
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
      out += std::string("PLUGIN\t") + to_string(r.kind) + "\t" + r.name + "\t" + r.capabilities() +
             "\t" + r.library.string() + "\n";
  if (out.empty())
    out = "ERROR\t3\tno " + (kind ? std::string(to_string(*kind)) + " " : std::string()) +
          "plugin matches '" + args.target + "'";
  return out;
}

/// Which plugins does the target name? Asked in a child; errors are thrown with their code.
std::vector<Subject> probe_subjects(const ConformanceArgs& args, const std::optional<Kind>& kind) {
  const ChildOutput probe = run_child(
      [&]() -> std::string {
        try {
          return probe_records(args, kind);
        } catch (const Error& e) {
          return "ERROR\t" + std::to_string(static_cast<int>(e.exit_code())) + "\t" +
                 one_line(e.what());
        }
      },
      args.timeout_s, !args.verbose);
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
      throw Error(f[2], static_cast<ExitCode>(code == 0 ? 3 : code));
    }
    if (f.size() >= 4 && f[0] == "PLUGIN")
      subjects.push_back({kind_from_string(f[1]), f[2], f[3], f.size() > 4 ? f[4] : ""});
  }
  if (subjects.empty()) throw PluginError("no plugins found", args.target);
  return subjects;
}

/// --filter is a glob on case names; `<kind>.<plugin>/<case>` also matches, but a `*` there does
/// not cross the '/', so that 'planner.*' selects the planner cases only.
bool selected(const std::string& filter, const std::string& id, const std::string& name) {
  if (filter.empty()) return true;
  return fnmatch(filter.c_str(), name.c_str(), 0) == 0 ||
         fnmatch(filter.c_str(), (id + "/" + name).c_str(), FNM_PATHNAME) == 0;
}

/// The row for a case from what its child left.
Row row_of(const ChildOutput& out, const ConformanceArgs& args, Row row) {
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
  return row;
}

/// One case in its own child, with a private scratch folder that plugins may write into.
Row run_one(const ConformanceArgs& args, const Setup& setup, const Subject& s, const rc::Case& c) {
  const std::string id = std::string(to_string(s.kind)) + "." + s.name;
  std::string tmpl = (fs::temp_directory_path() / "recede_conformance_XXXXXX").string();
  const char* scratch = mkdtemp(tmpl.data());
  rc::SuiteOptions o = setup.options;
  o.scratch_dir = scratch != nullptr ? fs::path(scratch) : fs::temp_directory_path();
  const ChildOutput out = run_child(
      [&]() -> std::string {
        Registry::instance().set_output_policy({o.scratch_dir, false, false});
        load_plugins(args);
        const PluginRecord& record = Registry::instance().find(s.kind, s.name);
        const RobotModel robot = RobotModel::load(rc::robot_files(setup.robot_dir));
        rc::Harness h(record, robot, o);
        const rc::CaseResult r = rc::run_case(c, h);
        return std::string("RESULT\t") + rc::to_string(r.outcome) + "\t" + one_line(r.message);
      },
      args.timeout_s, !args.verbose);
  std::error_code ec;
  if (scratch != nullptr) fs::remove_all(scratch, ec);
  return row_of(out, args, Row{id, c.name, rc::Outcome::kFail, "", out.wall_s});
}

void print_header(const Subject& s) {
  std::cout << "== " << to_string(s.kind) << " '" << s.name << "' (" << s.library << ")"
            << (s.capabilities.empty() ? "" : " capabilities: " + s.capabilities) << "\n";
  std::cout << "   " << std::left << std::setw(34) << "TEST" << std::setw(6) << "RESULT"
            << std::setw(9) << " TIME"
            << "MESSAGE\n";
}

void print_row(const Row& row) {
  char t[16];
  std::snprintf(t, sizeof t, "%7.2fs ", row.time_s);
  std::cout << "   " << std::left << std::setw(34) << row.test << std::setw(6)
            << rc::to_string(row.outcome) << t << row.message << "\n";
  std::cout.flush();
}

/// The applicable, selected cases of one plugin (listed only, with --list).
void run_subject(const ConformanceArgs& args, const Setup& setup, const Subject& s,
                 std::vector<Row>& rows) {
  const std::string id = std::string(to_string(s.kind)) + "." + s.name;
  print_header(s);
  const auto t_plugin = Clock::now();
  for (const rc::Case& c : rc::all_cases()) {
    if (!c.applies_to(s.kind) || !selected(args.filter, id, c.name)) continue;
    if (args.list) {
      std::cout << "   " << c.name << "\n";
      continue;
    }
    rows.push_back(run_one(args, setup, s, c));
    print_row(rows.back());
  }
  if (!args.list)
    std::cout << "   (" << id << ": "
              << std::chrono::duration<double>(Clock::now() - t_plugin).count() << " s)\n";
}

int run_suite(const ConformanceArgs& args) {
  const Setup setup = read_setup(args);
  const std::vector<Subject> subjects = probe_subjects(args, setup.kind);
  std::vector<Row> rows;
  for (const auto& s : subjects) run_subject(args, setup, s, rows);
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

}  // namespace

int conformance(const ConformanceArgs& args) {
  try {
    return run_suite(args);
  } catch (const Error& e) {
    if (!args.junit.empty() && !args.list) write_junit_error(args.junit, args.target, e);
    throw;
  }
}

}  // namespace recede::cli
