#pragma once
// `recede run` in a child process: a plugin that crashes or hangs ends the child, and the parent
// writes metrics.json with the reason and exits with ExitCode::kPluginFault (5).
#include <filesystem>
#include <functional>
#include <string>

namespace recede::cli {

/// The extra time a stage gets past its own limit before it is stopped: max(1 s, 0.5 x limit).
double grace_s(double budget_s);

/// Runs `run` (which prints its own results and returns the exit code) in a child. The child
/// reports each stage the Registry marks (the plugin call in progress and its time limit); the
/// parent stops it (SIGKILL) when a stage outlives its limit plus grace_s(). On a signal, an
/// overrun or an exit without a result, the parent writes `out_dir`/metrics.json (success false,
/// the stage and the signal or "time limit") and returns 5.
int run_isolated(const std::function<int()>& run, const std::filesystem::path& out_dir);

/// Whether isolation is off: --no-isolation, or RECEDE_NO_ISOLATION=1.
bool isolation_disabled(bool no_isolation_flag);

}  // namespace recede::cli
