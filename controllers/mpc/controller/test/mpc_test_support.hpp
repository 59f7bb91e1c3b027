#pragma once
// Test/bench helpers for the MPC controllers: Panda limits, default options, a closed-loop run
// on the exact kinematic model checked sample by sample.
#include <random>
#include <string>

#include "mpc_controller.hpp"

namespace recede::mpc::testing {

JointLimits panda_limits();
/// Options with Q = diag(q, qd, qdd) per joint and R = r for the Panda's 7 joints.
MpcOptions default_options(MpcMode mode, int horizon = 20, double q = 1.0, double qd = 1.0,
                           double qdd = 1.0, double r = 1e-6);
/// A configuration drawn uniformly and independently per joint within the position limits.
JointVector random_configuration(const JointLimits& limits, std::mt19937_64& rng);

struct ClosedLoop {
  ControlStatus status = ControlStatus::kRunning;
  JointState final_state;
  double worst_violation = 0.0;         ///< JointLimits::worst_violation over every 1 kHz sample
  double worst_jerk_ratio = 0.0;        ///< max |jerk| / jerk limit over every command
  double duration_s = 0.0;              ///< time of the kFinished step
  double max_path_deviation_rad = 0.0;  ///< max distance of q(t) to the path polyline (2-norm)
  long steps = 0;
};

/// Runs step() + exact integration until the controller stops (or max_s).
ClosedLoop run_closed_loop(Controller& c, const ControlTask& task, double max_s = 60.0);

/// Euclidean distance of q to the polyline through the path's waypoints.
double distance_to_path(const Path& path, const JointVector& q);

}  // namespace recede::mpc::testing
