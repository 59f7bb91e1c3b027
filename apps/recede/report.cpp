// `recede report`: checks its inputs, then runs the matplotlib script (report.hpp).
#include "report.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <recede/error.hpp>

#ifndef RECEDE_REPORT_SCRIPT
#define RECEDE_REPORT_SCRIPT ""
#endif

namespace recede::cli {

namespace fs = std::filesystem;

namespace {

/// The script: $RECEDE_REPORT_SCRIPT, the installed copy (<prefix>/share/recede), the source tree.
fs::path find_script() {
  std::error_code ec;
  if (const char* env = std::getenv("RECEDE_REPORT_SCRIPT"); env != nullptr && *env != '\0') {
    if (!fs::is_regular_file(env, ec))
      throw Error(std::string("report: RECEDE_REPORT_SCRIPT='") + env + "' is not a file");
    return env;
  }
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share/recede/recede_report.py";
    if (fs::is_regular_file(installed, ec)) return installed;
  }
  if (fs::is_regular_file(RECEDE_REPORT_SCRIPT, ec)) return RECEDE_REPORT_SCRIPT;
  throw Error("report: scripts/report/recede_report.py not found (set RECEDE_REPORT_SCRIPT)");
}

}  // namespace

int report(const ReportArgs& args) {
  std::error_code ec;
  for (const std::string& in : args.inputs)
    if (!fs::exists(in, ec)) throw Error("report: input '" + in + "' does not exist");
  if (args.out_dir.empty()) throw Error("report: --out DIR is required");
  const fs::path script = find_script();
  // Debian's interpreter (python3-matplotlib) first: a python3 earlier on PATH (pyenv, venv)
  // usually lacks matplotlib.
  const std::string python = fs::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "python3";
  std::vector<std::string> argv_s{python, script.string(), "--out", args.out_dir};
  for (const std::string& in : args.inputs) argv_s.push_back(in);
  std::vector<char*> argv;
  for (std::string& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) throw Error("report: fork failed", ExitCode::kError);
  if (pid == 0) {
    execvp(python.c_str(), argv.data());
    std::cerr << "recede: error: report: cannot run python3 (install python3-matplotlib)\n";
    _exit(127);
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) throw Error("report: waitpid failed", ExitCode::kError);
  if (!WIFEXITED(status)) throw Error("report: the plotting script was killed", ExitCode::kError);
  const int rc = WEXITSTATUS(status);
  if (rc == 127)
    throw Error("report: python3 not found (install python3-matplotlib)", ExitCode::kError);
  return rc;  // the script uses 0 / 2 (bad input) / 1
}

}  // namespace recede::cli
