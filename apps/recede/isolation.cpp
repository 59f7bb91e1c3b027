#include "isolation.hpp"

#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>
#include <sys/wait.h>

#include <recede/error.hpp>
#include <recede/pipeline.hpp>
#include <recede/registry.hpp>

#include "child_process.hpp"

namespace recede::cli {

namespace fs = std::filesystem;

namespace {

/// The parent's view of the child: the stage in progress (from STAGE lines) and the exit code
/// (from the EXIT line), with the deadline that follows from them.
class Supervisor {
 public:
  Clock::time_point update(std::string_view chunk) {
    pending_.append(chunk);
    for (auto nl = pending_.find('\n'); nl != std::string::npos; nl = pending_.find('\n')) {
      line(pending_.substr(0, nl));
      pending_.erase(0, nl + 1);
    }
    if (!(budget_s_ > 0)) return Clock::time_point::max();
    const double limit = budget_s_ + grace_s(budget_s_);
    return started_ +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limit));
  }
  std::optional<int> exit_code() const { return exit_code_; }
  const std::string& stage() const { return stage_; }
  const std::string& last_stage() const { return last_stage_; }
  double budget_s() const { return budget_s_; }

 private:
  /// "STAGE\t<budget_s>\t<elapsed_s>\t<text>" or "EXIT\t<code>".
  void line(const std::string& l) {
    if (l.rfind("EXIT\t", 0) == 0) exit_code_ = std::atoi(l.c_str() + 5);
    if (l.rfind("STAGE\t", 0) != 0) return;
    const auto t1 = l.find('\t', 6);
    const auto t2 = t1 == std::string::npos ? t1 : l.find('\t', t1 + 1);
    if (t2 == std::string::npos) return;
    budget_s_ = std::atof(l.substr(6, t1 - 6).c_str());
    const double elapsed_s = std::atof(l.substr(t1 + 1, t2 - t1 - 1).c_str());
    stage_ = l.substr(t2 + 1);
    if (!stage_.empty()) last_stage_ = stage_;
    started_ = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(elapsed_s));
  }
  std::string pending_;
  std::string stage_, last_stage_;
  double budget_s_ = 0.0;
  Clock::time_point started_ = Clock::now();
  std::optional<int> exit_code_;
};

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Where the child was: the stage in progress, else the last one that ended.
std::string where(const Supervisor& s) {
  if (!s.stage().empty()) return " in " + s.stage();
  if (!s.last_stage().empty()) return " (the call is not known; after " + s.last_stage() + ")";
  return " (the call is not known)";
}

std::string fault_message(const ChildOutput& out, const Supervisor& s) {
  if (out.timed_out)
    return "stopped at the time limit: " + s.stage() + " did not return within its time limit " +
           number(s.budget_s()) + " s + " + number(grace_s(s.budget_s())) +
           " s grace (the run process was killed)";
  if (WIFSIGNALED(out.status))
    return "a plugin crashed" + where(s) + ": " + signal_text(WTERMSIG(out.status));
  return "the run process exited (status " + std::to_string(WEXITSTATUS(out.status)) +
         ") without a result" + where(s);
}

/// The child: marks stages on the pipe, runs, reports the exit code (errors printed as main does).
std::string child(const std::function<int()>& run, int fd) {
  Registry::instance().set_stage_listener(
      [fd](std::string_view stage, double budget_s, double elapsed_s) {
        std::string text(stage);
        for (char& c : text)
          if (c == '\n' || c == '\t') c = ' ';
        write_all(fd, "STAGE\t" + number(budget_s) + "\t" + number(elapsed_s) + "\t" + text + "\n");
      });
  int code = 0;
  try {
    code = run();
  } catch (const Error& e) {
    std::cerr << "recede: error: " << e.what() << "\n";
    code = static_cast<int>(e.exit_code());
  } catch (const std::exception& e) {
    std::cerr << "recede: internal error: " << e.what() << "\n";
    code = static_cast<int>(ExitCode::kError);
  }
  return "EXIT\t" + std::to_string(code);
}

}  // namespace

double grace_s(double budget_s) { return std::max(1.0, 0.5 * budget_s); }

bool isolation_disabled(bool no_isolation_flag) {
  const char* env = std::getenv("RECEDE_NO_ISOLATION");
  return no_isolation_flag || (env != nullptr && std::string(env) == "1");
}

int run_isolated(const std::function<int()>& run, const fs::path& out_dir) {
  Supervisor supervisor;
  const ChildOutput out =
      run_child([&](int fd) { return child(run, fd); },
                [&](std::string_view chunk) { return supervisor.update(chunk); },
                /*silence=*/false);
  if (const auto code = supervisor.exit_code(); code && !out.timed_out) return *code;
  const std::string message = fault_message(out, supervisor);
  try {
    if (!out_dir.empty())
      write_failure_metrics(out_dir, message, static_cast<int>(ExitCode::kPluginFault));
  } catch (const Error& e) {  // the fault is the result; a metrics file that fails is a warning
    std::cerr << "recede: warning: " << e.what() << "\n";
  }
  std::cout << "FAILED: " << message << "\n";
  if (!out_dir.empty()) std::cout << "results in " << out_dir.string() << "/ (metrics.json)\n";
  std::cerr << "recede: error: " << message << "\n";
  return static_cast<int>(ExitCode::kPluginFault);
}

}  // namespace recede::cli
