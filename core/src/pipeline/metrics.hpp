#pragma once
// Internal to the pipeline: the sections of metrics.json and the run's verdict.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <recede/config.hpp>
#include <recede/controller.hpp>
#include <recede/pipeline.hpp>
#include <recede/planner.hpp>
#include <recede/simulator.hpp>
#include <recede/validator.hpp>

#include "../online.hpp"
#include "setup.hpp"

namespace recede::pipeline {

/// A number, or null when not finite (JSON has no infinity).
nlohmann::json json_number(double v);

/// A ConfigNode as JSON: maps and lists as such, numbers and booleans typed, other scalars as
/// strings.
nlohmann::json node_json(const ConfigNode& n);

/// metrics.json before anything ran: what will validate the run, success false.
nlohmann::json initial_metrics(const Setup& s, nlohmann::json validated_by);

/// `plan`: the planner's result (the path length is added once the path is accepted).
nlohmann::json plan_metrics(const PlanResult& plan);

/// `controller`: how the controller ended and its step times.
nlohmann::json controller_metrics(ControlStatus status, const std::string& message,
                                  const std::vector<double>& step_times);

/// `simulator_events`: the simulator's limit events.
nlohmann::json simulator_events(const Simulator& simulator);

/// `validation`: the independent validation of the executed trajectory.
nlohmann::json validation_metrics(const Setup& s, const ValidationReport& report,
                                  const ConsistencyReport& consistency, nlohmann::json additional,
                                  double time_s);

/// `online`: the online loop's counts, settings and events.
nlohmann::json online_metrics(const online::LoopResult& lr, const online::Settings& settings,
                              double sample_dt_s);

/// events.csv of the online loop.
std::string online_events_csv(const std::vector<online::Event>& events);

/// The verdict into metrics.json and the outcome.
RunOutcome verdict(nlohmann::json& m, bool success, const std::string& message);

}  // namespace recede::pipeline
