#pragma once
// Parameters of the `simbody` simulator plugin: the schema, and their translation into
// SimbodyOptions with the checks that need the robot (vector lengths, command mode).
#include <recede/params.hpp>
#include <recede/robot_model.hpp>

#include "simbody_simulator.hpp"

namespace recede::sim {

ParamSchema simbody_schema();
/// Throws ConfigError (Params::fail) naming the parameter: `torque` command mode, gains or damping
/// whose length is neither 1 nor the robot's dof.
SimbodyOptions simbody_options(const Params& params, const RobotModel& robot);

}  // namespace recede::sim
