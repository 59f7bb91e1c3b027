#pragma once
// Internal to the core: the pre-execution check of a run on a static scene. Before the arm moves,
// a second instance of the controller is rolled out on the exact triple integrator and its motion
// is checked against the scene without the planner's padding, so a plan the controller would
// track into an obstacle (corner cutting between waypoints) is re-planned instead of executed.
#include <string>

#include <recede/collision.hpp>
#include <recede/controller.hpp>

namespace recede::preflight {

/// The first collision of a predicted motion, if any.
struct Hit {
  bool collides = false;
  double t_s = 0.0;         ///< predicted time of the first colliding sample [s]
  std::string bodies;       ///< the colliding pair ("a and b"), for messages
  std::size_t checked = 0;  ///< configurations checked
  double duration_s = 0.0;  ///< predicted duration of the motion [s]
};

/// Starts `controller` (an instance that does not execute) on `task`, rolls it out on the triple
/// integrator (first-order hold on jerk, task.control_period_s) for at most `max_steps` periods or
/// until it reports finished/failed, and checks the motion with `checker`: every sample (one per
/// control period: the configurations a validator of the executed run checks), and the straight
/// segment between two samples more than `resolution_rad` apart in some joint, at that resolution
/// [rad]. Throws TaskError when the controller refuses the task (as start() does).
Hit check_predicted_motion(Controller& controller, const ControlTask& task,
                           CollisionChecker& checker, double resolution_rad, long max_steps);

}  // namespace recede::preflight
