#pragma once
// Small helpers shared by the online loop's units: wall clock, message formatting, events.
#include <chrono>
#include <limits>
#include <string>
#include <vector>

#include "../online.hpp"

namespace recede::online {

using Clock = std::chrono::steady_clock;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Wall time [s] since t0.
inline double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// printf-style formatting of up to two numbers (messages of events).
std::string fmt(const char* f, double a, double b = 0.0);

/// Appends an event without the replan-only fields.
void add_event(std::vector<Event>& events, double t_s, std::string kind, std::string detail,
               double wall_s, bool ok);

/// Control periods per check period (at least 1).
long check_stride(const LoopInput& in);

/// Distance of q to the segment a-b; `u_out` (when given) receives the closest point's parameter.
double segment_distance(const JointVector& q, const JointVector& a, const JointVector& b,
                        double* u_out = nullptr);

/// max |a - b| over q, qd and qdd.
double max_jump(const JointState& a, const JointState& b);

}  // namespace recede::online
