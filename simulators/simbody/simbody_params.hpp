#pragma once
// Parameters of the `simbody` simulator plugin: the schema, and their translation into
// SimbodyOptions with the checks that need the robot (vector lengths, command mode).
#include <string>
#include <vector>

#include <recede/param_binding.hpp>
#include <recede/params.hpp>
#include <recede/robot_model.hpp>

#include "simbody_simulator.hpp"

namespace recede::sim {

/// The parameters: SimbodyOptions's fields that a parameter sets as is, plus the YAML form of
/// those whose representation differs (mode from its name, per-joint vectors sized to the robot,
/// gravity as a 3-vector), which simbody_options() converts.
struct SimbodyParams : SimbodyOptions {
  std::string command_mode = "position_velocity_acceleration";
  // Panda defaults: libfranka's joint impedance example stiffness; damping near critical where
  // the 1 kHz zero-order-hold bound (Kd dt / M < 2, M without motor inertia) allows it: the light
  // distal joints, and joints 1 + 3, whose anti-phase mode has M ~ 0.02 kg m^2 when q2 ~ 0
  // (docs/simbody.md).
  std::vector<double> kp_nm_per_rad = {600, 600, 600, 600, 250, 150, 50};
  std::vector<double> kd_nm_s_per_rad = {15, 50, 15, 40, 6, 5, 2};
  std::vector<double> damping_nm_s_per_rad = {0};
  std::vector<double> gravity_m_per_s2 = {0, 0, -9.81};
};

ParamBinding<SimbodyParams> simbody_binding();
ParamSchema simbody_schema();
/// Throws ConfigError (Params::fail) naming the parameter: `torque` command mode, gains or damping
/// whose length is neither 1 nor the robot's dof.
SimbodyOptions simbody_options(const Params& params, const RobotModel& robot);

}  // namespace recede::sim
