#pragma once
// Test/bench helpers: Franka Panda limits and seeded random jerk-MPC problems.

#include <random>

#include <Eigen/Core>

#include "recede/mpc/jerk_qp.hpp"

namespace recede::mpc::testing {

inline constexpr int kPandaDof = 7;

/// Panda problem at rest → rest with Q = I (per joint), R = r_weight, h = t_f_s / horizon.
JerkQpProblem panda_problem(const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal,
                            double t_f_s, int horizon, double r_weight = 1e-6);

/// Random start and goal, each joint drawn independently; the displacement of each joint is
/// limited so that a rest-to-rest move in t_f_s respects velocity and acceleration limits
/// with margin (so the problem is feasible for N ≥ 10).
JerkQpProblem random_panda_problem(std::mt19937_64& rng, double t_f_s, int horizon);

/// Random start/goal without the displacement limit.
JerkQpProblem random_panda_problem_unrestricted(std::mt19937_64& rng, double t_f_s, int horizon);

}  // namespace recede::mpc::testing
