#pragma once
// `recede report INPUT... --out DIR`: PNG + SVG plots and an index.html with summary tables, drawn
// with matplotlib (Debian's python3-matplotlib) by scripts/report/recede_report.py. Inputs: a run
// folder (trajectory.csv, metrics.json), a p2p experiment folder (trials.csv, summary.json), a
// `recede bench` folder (runs.csv) or a sweep folder / database (results.db), a Simbody
// control-mode folder. Exit codes: 0 done, 2 bad input, 1 the plotting tool failed.
#include <string>
#include <vector>

namespace recede::cli {

struct ReportArgs {
  std::vector<std::string> inputs;
  std::string out_dir;
};

int report(const ReportArgs& args);

}  // namespace recede::cli
