#pragma once
// Braking and constant-jerk commands on the triple integrator (brake_command is in online.hpp).
#include <vector>

#include "../online.hpp"

namespace recede::online {

/// Velocity and acceleration (numerically) zero.
bool at_rest(const JointState& x);

/// Constant jerk over one period: the references are the state it reaches.
void constant_jerk(const JointState& x, const JointVector& jerk, double dt_s, Command& out);

/// Brakes from x at time t_s with brake_command on the triple integrator, adding the samples
/// after x to `out`; returns the time the arm is at rest.
double add_brake(JointState x, double t_s, const JointLimits& limits, double dt_s,
                 TimedMotion& out);

/// Brakes from x with brake_command on the triple integrator, appending the states after x to
/// `out` until at rest and `out` holds at least min_size states (the brake continues at rest, as
/// the loop executes it).
void brake_states(JointState x, const JointLimits& limits, double dt_s, std::size_t min_size,
                  std::vector<JointState>& out);

}  // namespace recede::online
