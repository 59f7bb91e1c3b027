#pragma once
// Per-joint limits: position [rad], velocity [rad/s], acceleration [rad/s^2], jerk [rad/s^3],
// effort [N m]. Checked when built: lower < upper, every bound finite and positive.
#include <string>
#include <vector>

#include <recede/types.hpp>

namespace recede {

class ConfigNode;

class JointLimits final {
 public:
  JointLimits() = default;
  JointLimits(JointVector lower, JointVector upper, JointVector velocity, JointVector acceleration,
              JointVector jerk, JointVector effort = {});
  /// From a limits YAML node (`joints: {name: {lower, upper, velocity, acceleration, jerk,
  /// torque}}`) for the given joint order; missing joints or values are ConfigErrors.
  static JointLimits from_config(const ConfigNode& node, const std::vector<std::string>& joints);

  int dof() const noexcept { return static_cast<int>(lower_.size()); }
  const JointVector& lower() const noexcept { return lower_; }
  const JointVector& upper() const noexcept { return upper_; }
  const JointVector& velocity() const noexcept { return velocity_; }
  const JointVector& acceleration() const noexcept { return acceleration_; }
  const JointVector& jerk() const noexcept { return jerk_; }
  const JointVector& effort() const noexcept { return effort_; }

  /// lower - tol <= q <= upper + tol for every joint.
  bool contains(const JointVector& q, double tol_rad = 1e-9) const;
  /// Largest violation over position, velocity, acceleration (0 when within), each relative to
  /// its limit (position: absolute rad beyond the bound divided by the range).
  double worst_violation(const JointState& x) const;

 private:
  JointVector lower_, upper_, velocity_, acceleration_, jerk_, effort_;
};

}  // namespace recede
