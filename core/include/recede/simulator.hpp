#pragma once
// Simulator: advances the robot state under Commands and reports limit violations as events.
#include <string>
#include <vector>

#include <recede/controller.hpp>
#include <recede/joint_limits.hpp>
#include <recede/plugin.hpp>
#include <recede/types.hpp>

namespace recede {

struct SimEvent {
  double t_s = 0.0;
  std::string kind;  ///< "position_limit", "velocity_limit", "acceleration_limit", "torque_limit",
                     ///< "divergence", ...
  int joint = -1;
  double value = 0.0;
  double limit = 0.0;
};

class Simulator : public PluginObject {
 public:
  ~Simulator() override;
  /// Sets the state at time t0_s; clears events.
  virtual void reset(const JointState& x0, double t0_s) = 0;
  /// Advances by dt_s under the command.
  virtual void step(const Command& command, double dt_s) = 0;
  virtual const JointState& state() const = 0;
  virtual double time_s() const = 0;
  /// Limit violations and other events since reset (the first of each kind per joint at least).
  virtual const std::vector<SimEvent>& events() const = 0;
  /// The jerk actually applied during the last step [rad/s^3] (for trajectory.csv).
  virtual JointVector applied_jerk() const = 0;
};

}  // namespace recede
