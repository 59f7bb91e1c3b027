#pragma once
// `recede validate-trajectory CONFIG TRAJECTORY.csv`: re-checks a trajectory (the CSV that
// `recede run` writes) independently, with a fresh `fcl` checker built from the config's robot
// (collision meshes where the URDF has them) and scene: collisions between samples (joint
// interpolation at validation.resolution_rad), minimum clearance, and position, velocity,
// acceleration and jerk limits, and that the columns agree with each other (positions,
// velocities, accelerations and jerk by finite differences: recede::check_consistency). Reports
// the first violation with its time. The CSV's header must name the robot's joints in order and
// its times start at 0.
// Exit codes: 0 valid, 4 a violation, 2 bad input (config, files, CSV, an option out of range).
// `recede self-collision CONFIG` lives here too: the same robot loading and fresh fcl checker.
#include <optional>
#include <string>
#include <vector>

namespace recede::cli {

struct ValidateTrajectoryArgs {
  std::string config;
  std::string trajectory;
  std::vector<std::string> overrides;
  /// Unset: validation.resolution_rad of the config (default 0.005); in [1e-5, 0.1] rad.
  std::optional<double> resolution_rad;
  /// Unset: validation.clearance_stride of the config (default 1); in [1, 1000000].
  std::optional<long> clearance_stride;
};

int validate_trajectory(const ValidateTrajectoryArgs& args);

/// `recede self-collision CONFIG`: how much of the joint box the config's robot model forbids by
/// self-collision alone (no scene), checked by the same fresh `fcl` checker: `samples` uniform
/// configurations within the position limits (seeded), the colliding fraction, and per link pair
/// how often it is the pair FCL reports. A model-quality figure for URDF authors (a covering
/// primitive model vs the meshes it covers). Exit 0; 2 on bad input.
struct SelfCollisionArgs {
  std::string config;
  std::vector<std::string> overrides;
  long samples = 20000;
  unsigned long long seed = 1;
};

int self_collision(const SelfCollisionArgs& args);

}  // namespace recede::cli
