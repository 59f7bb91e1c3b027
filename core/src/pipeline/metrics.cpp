// metrics.json: its sections, assembled from the run's results.
#include "metrics.hpp"

#include <recede/statistics.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace recede::pipeline {

nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// A ConfigNode as JSON: maps and lists as such, numbers and booleans typed, other scalars as
/// strings.
nlohmann::json node_json(const ConfigNode& n) {
  if (n.is_null()) return nullptr;
  if (n.is_map()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : n.items()) j[k] = node_json(v);
    return j;
  }
  if (n.is_sequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& e : n.elements()) j.push_back(node_json(e));
    return j;
  }
  const std::string& t = n.scalar();
  if (t == "true" || t == "false") return t == "true";
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (!t.empty() && end == t.c_str() + t.size() && std::isfinite(v)) return v;
  return t;
}

/// metrics.json before anything ran: what will validate the run, success false.
nlohmann::json initial_metrics(const Setup& s, nlohmann::json validated_by) {
  nlohmann::json m;
  m["success"] = false;
  m["seed"] = s.seed;
  m["plugins"] = {{"planner", s.planner.plugin},
                  {"controller", s.controller.plugin},
                  {"collision", s.collision.plugin},
                  {"simulator", s.simulator.plugin},
                  {"validation_collision", s.validation_collision.plugin}};
  m["validated_by"] = std::move(validated_by);
  m["robot_collision_bodies"] = s.robot->num_collision_bodies();
  m["planning_time_s"] = 0.0;
  m["controller_time_s"] = 0.0;
  m["execution_time_s"] = 0.0;
  m["final_error_rad"] = nullptr;
  m["max_limit_violation"] = 0.0;
  m["min_clearance_m"] = nullptr;
  m["collision_free"] = false;
  return m;
}

nlohmann::json plan_metrics(const PlanResult& plan) {
  nlohmann::json j = {{"status", to_string(plan.status)},
                      {"waypoints", plan.path.size()},
                      {"collision_checks", plan.collision_checks},
                      {"message", plan.message}};
  for (const auto& [k, v] : plan.stats) j["stats"][k] = json_number(v);
  return j;
}

nlohmann::json controller_metrics(ControlStatus status, const std::string& message,
                                  const std::vector<double>& step_times) {
  return {{"status", to_string(status)},
          {"message", message},
          {"steps", step_times.size()},
          {"step_time_median_s", nearest_rank(step_times, 0.5, 0.0)},
          {"step_time_p99_s", nearest_rank(step_times, 0.99, 0.0)},
          {"step_time_max_s", nearest_rank(step_times, 1.0, 0.0)}};
}

nlohmann::json simulator_events(const Simulator& simulator) {
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : simulator.events())
    events.push_back({{"t_s", e.t_s},
                      {"kind", e.kind},
                      {"joint", e.joint},
                      {"value", e.value},
                      {"limit", e.limit}});
  return events;
}

nlohmann::json validation_metrics(const Setup& s, const ValidationReport& report,
                                  const ConsistencyReport& consistency, nlohmann::json additional,
                                  double time_s) {
  return {{"plugin", s.validation_collision.plugin},
          {"resolution_rad", s.validation.resolution_rad},
          {"configurations_checked", report.configurations_checked},
          {"within_limits", report.within_limits},
          {"consistent", consistency.consistent},
          {"first_violation", report.first_violation},
          {"additional", std::move(additional)},
          {"time_s", time_s}};
}

namespace {

nlohmann::json online_event(const online::Event& e) {
  nlohmann::json j = {{"t_s", e.t_s},
                      {"kind", e.kind},
                      {"detail", e.detail},
                      {"duration_s", e.duration_s},
                      {"ok", e.ok}};
  if (!e.reason.empty()) j["reason"] = e.reason;
  if (!e.from_state.empty()) j["from_state"] = e.from_state;
  if (!e.warm_start.empty()) j["warm_start"] = e.warm_start;
  if (std::isfinite(e.handover_t_s)) j["handover_t_s"] = e.handover_t_s;
  if (std::isfinite(e.handover_speed_rad_s)) j["speed_at_handover_rad_s"] = e.handover_speed_rad_s;
  if (std::isfinite(e.handover_jump)) j["handover_jump"] = e.handover_jump;
  return j;
}

}  // namespace

nlohmann::json online_metrics(const online::LoopResult& lr, const online::Settings& settings,
                              double sample_dt_s) {
  nlohmann::json ev = nlohmann::json::array();
  std::vector<double> replan_times;
  for (const auto& e : lr.events) {
    ev.push_back(online_event(e));
    if (e.kind == "replan") replan_times.push_back(e.duration_s);
  }
  const int replans_rest = lr.replans - lr.replans_moving;
  return {{"replans", lr.replans},
          {"replans_moving", lr.replans_moving},
          {"replans_rest", replans_rest},
          {"handovers_moving", lr.handovers_moving},
          {"moving_replan", settings.moving_replan},
          {"moving_replan_budget_s", settings.moving_budget_s()},
          {"escapes", lr.escapes},
          {"blocked", std::count_if(lr.events.begin(), lr.events.end(),
                                    [](const auto& e) { return e.kind == "blocked"; })},
          {"replan_time_median_s", json_number(nearest_rank(replan_times, 0.5, 0.0))},
          {"replan_time_p99_s", json_number(nearest_rank(replan_times, 0.99, 0.0))},
          {"safe_stop", lr.safe_stop},
          {"lookahead_s", settings.lookahead_s},
          {"replan_budget_s", settings.replan_budget_s},
          {"safety_margin_m", settings.safety_margin_m},
          {"timing_margin", settings.timing_margin},
          {"obstacle_sample_dt_s", sample_dt_s},
          {"events", ev}};
}

/// events.csv of the online loop.
std::string online_events_csv(const std::vector<online::Event>& events) {
  std::ostringstream csv;
  csv << "t_s,kind,ok,duration_s,detail,reason,from_state,warm_start,handover_t_s,"
         "speed_at_handover_rad_s,handover_jump\n";
  auto opt = [](double v) {
    std::ostringstream o;
    if (std::isfinite(v)) o << v;
    return o.str();
  };
  for (const auto& e : events)
    csv << e.t_s << "," << e.kind << "," << (e.ok ? 1 : 0) << "," << e.duration_s << ",\""
        << e.detail << "\",\"" << e.reason << "\"," << e.from_state << "," << e.warm_start << ","
        << opt(e.handover_t_s) << "," << opt(e.handover_speed_rad_s) << "," << opt(e.handover_jump)
        << "\n";
  return csv.str();
}

/// The verdict into metrics.json and the outcome.
RunOutcome verdict(nlohmann::json& m, bool success, const std::string& message) {
  m["success"] = success;
  m["message"] = message;
  m["error"] = success ? nlohmann::json(nullptr) : nlohmann::json(message);
  const ExitCode code = success ? ExitCode::kSuccess : ExitCode::kTaskFailed;
  m["exit_code"] = static_cast<int>(code);
  RunOutcome out;
  out.success = success;
  out.exit_code = code;
  out.message = message;
  out.metrics_json = m.dump(2);
  return out;
}

}  // namespace recede::pipeline
