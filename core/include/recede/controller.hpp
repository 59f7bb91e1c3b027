#pragma once
// Controller: turns a path into jerk commands at the control rate. step() is the real-time part:
// noexcept, no allocation after start(), status instead of exceptions.
#include <optional>
#include <string>

#include <recede/joint_limits.hpp>
#include <recede/plugin.hpp>
#include <recede/types.hpp>

namespace recede {

/// One control period's command. The jerk varies linearly from jerk_begin at t to jerk_end at
/// t + dt [rad/s^3]; the *_ref fields are the state the controller expects at t + dt (position,
/// velocity, acceleration references for simulators that track them). torque_Nm is the joint
/// torque [N m] over [t, t + dt] for a dynamic simulator in `torque` command mode; controllers
/// that do not command torque leave it empty (size 0).
struct Command {
  JointVector jerk_begin;
  JointVector jerk_end;
  JointVector q_ref;
  JointVector qd_ref;
  JointVector qdd_ref;
  JointVector torque_Nm{};  // default member initializer: 5-field aggregate inits stay warning-free
};

struct ControlTask {
  JointState start;  ///< current state (rad, rad/s, rad/s^2)
  Path path;         ///< waypoints; front() == start.q, back() == goal (reached at rest)
  const JointLimits* limits = nullptr;  ///< not owned
  double control_period_s = 1e-3;
};

enum class ControlStatus { kRunning, kFinished, kFailed };
const char* to_string(ControlStatus status) noexcept;

class Controller : public PluginObject {
 public:
  ~Controller() override;
  /// Prepares to execute the task. Throws TaskError when the task cannot be executed (goal
  /// outside the limits, infeasible timing, ...) with the reason.
  virtual void start(const ControlTask& task) = 0;
  /// Command for [t_s, t_s + dt]; kFinished once the goal is reached and held, kFailed when the
  /// controller cannot continue (see message()).
  virtual ControlStatus step(double t_s, const JointState& state, Command& out) noexcept = 0;
  /// Why the last step failed, or other human-readable status.
  virtual std::string message() const { return {}; }
  /// Optimal cost of executing the task, without executing it (for path scoring). Controllers
  /// with the "path_cost" capability implement it; others return nullopt.
  virtual std::optional<double> path_cost(const ControlTask& task) {
    (void)task;
    return std::nullopt;
  }
  /// Planned duration of the motion [s], when known after start().
  virtual std::optional<double> planned_duration_s() const { return std::nullopt; }
};

}  // namespace recede
