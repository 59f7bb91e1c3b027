#pragma once
// Internal to the pipeline: a run's files in its output folder.
#include <filesystem>
#include <string>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/pipeline.hpp>
#include <recede/robot_model.hpp>
#include <recede/trajectory.hpp>

namespace recede::pipeline {

/// A run's files, each atomically, metrics.json last (until then it says "run in progress").
void write_run_outputs(const std::filesystem::path& dir, const RunOutcome& out,
                       const ConfigNode& resolved, const Trajectory& trajectory,
                       const RobotModel& robot, const std::string& events_csv);

/// metrics.json after an error, when it can be written (a failure to write it must not hide the
/// error that is being reported). Nothing when out_dir is empty.
void record_failure(const std::filesystem::path& out_dir, const std::string& message,
                    ExitCode code) noexcept;

}  // namespace recede::pipeline
