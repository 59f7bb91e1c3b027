#pragma once
// Basic value types shared by every recede interface. SI units: metres, radians, seconds.
#include <vector>

#include <Eigen/Core>

namespace recede {

/// Largest number of actuated joints recede supports (bounded sizes keep hot paths
/// allocation-free).
inline constexpr int kMaxDof = 16;

/// A joint-space vector (rad, rad/s, ...), at most kMaxDof entries, never heap-allocated.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;

/// A joint-space path: waypoints joined by straight segments, first = start, last = goal.
using Path = std::vector<JointVector>;

/// Rigid transform X_AB: the pose of frame B in frame A (rotation R_AB, translation p_AB [m]).
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();

  /// X_AC = X_AB * X_BC.
  Pose operator*(const Pose& X_BC) const { return {R * X_BC.R, R * X_BC.p + p}; }
  /// p_A = X_AB * p_B.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p_B) const { return R * p_B + p; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  /// From position [m] and unit quaternion (x, y, z, w); the quaternion is normalised.
  static Pose from_position_quaternion(const Eigen::Vector3d& p, double qx, double qy, double qz,
                                       double qw);
  /// From URDF-style xyz [m] and roll-pitch-yaw [rad] (R = Rz(yaw) Ry(pitch) Rx(roll)).
  static Pose from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);
};

/// Position, velocity and acceleration of every joint (rad, rad/s, rad/s^2).
struct JointState {
  JointVector q;
  JointVector qd;
  JointVector qdd;
  static JointState at_rest(const JointVector& q) {
    return {q, JointVector::Zero(q.size()), JointVector::Zero(q.size())};
  }
};

}  // namespace recede
