#pragma once
// A time-stamped joint trajectory, as executed (one sample per control period).
#include <filesystem>
#include <vector>

#include <recede/types.hpp>

namespace recede {

struct TrajectorySample {
  double t_s = 0.0;
  JointVector q, qd, qdd, jerk;  ///< rad, rad/s, rad/s^2, rad/s^3
};

using Trajectory = std::vector<TrajectorySample>;

/// Writes the CSV (header row: t, q_<joint>..., qd_..., qdd_..., jerk_...).
void write_trajectory_csv(const std::filesystem::path& file, const Trajectory& trajectory,
                          const std::vector<std::string>& joint_names);
/// Reads a CSV written by write_trajectory_csv; ConfigError with file:line on malformed rows.
Trajectory read_trajectory_csv(const std::filesystem::path& file, int dof);

}  // namespace recede
