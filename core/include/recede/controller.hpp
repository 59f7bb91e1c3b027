#pragma once
// Controller: turns a path into jerk commands at the control rate. step() is the real-time part:
// noexcept, no allocation after start(), status instead of exceptions.
#include <optional>
#include <string>

#include <recede/joint_limits.hpp>
#include <recede/plugin.hpp>
#include <recede/types.hpp>

namespace recede {

/// One control period's command, [t, t + dt]. Build it with designated initialisers, or with
/// hold() / none(); a field left empty (size 0) is "not commanded".
struct Command {
  JointVector jerk_begin{};  ///< jerk at t [rad/s^3]; it varies linearly to jerk_end
  JointVector jerk_end{};    ///< jerk at t + dt [rad/s^3]
  JointVector q_ref{};       ///< position the controller expects at t + dt [rad]
  JointVector qd_ref{};      ///< velocity the controller expects at t + dt [rad/s]
  JointVector qdd_ref{};     ///< acceleration the controller expects at t + dt [rad/s^2]
  /// Joint torque over [t, t + dt] [N m], for a dynamic simulator in `torque` command mode;
  /// empty from controllers that do not command torque.
  JointVector torque_Nm{};

  /// Stay at rest at q: zero jerk, references q at zero velocity and acceleration, no torque.
  static Command hold(const JointVector& q) {
    const JointVector zero = JointVector::Zero(q.size());
    return Command{
        .jerk_begin = zero, .jerk_end = zero, .q_ref = q, .qd_ref = zero, .qdd_ref = zero};
  }
  /// Every field but torque_Nm zero and sized to `dof` (a buffer a controller writes into).
  static Command zeros(int dof) { return hold(JointVector::Zero(dof)); }
  /// No command at all (every field empty): for simulators that do not read one (passive mode).
  static Command none() { return Command{}; }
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
  /// Planned duration of the motion [s], when known after start().
  virtual std::optional<double> planned_duration_s() const { return std::nullopt; }
};

/// Optional feature of a controller: the cost of executing a task, without executing it (for
/// path scoring, e.g. best_of_k's scorer).
class PathCost {
 public:
  static constexpr Feature kFeature = Feature::kPathCost;
  virtual ~PathCost();
  /// Optimal cost of executing `task`; +infinity when the task cannot be executed. May leave the
  /// controller needing start() again before step().
  virtual double path_cost(const ControlTask& task) = 0;
};

}  // namespace recede
