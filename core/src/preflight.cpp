#include "preflight.hpp"

#include <recede/triple_integrator.hpp>

namespace recede::preflight {

Hit check_predicted_motion(Controller& controller, const ControlTask& task,
                           CollisionChecker& checker, double resolution_rad, long max_steps) {
  controller.start(task);
  const double dt = task.control_period_s;
  JointState x = task.start;
  // Sized: controllers write into the command's vectors (inline storage keeps size 0 otherwise).
  Command cmd = Command::hold(task.start.q);
  Hit hit;
  auto collides = [&](const JointVector& q, double t_s) {
    ++hit.checked;
    if (!checker.in_collision(q)) return false;
    const DistanceResult d = checker.distance(q);
    hit.collides = true;
    hit.t_s = t_s;
    hit.bodies = checker.body_name(d.body_a) + " and " + checker.body_name(d.body_b);
    return true;
  };
  if (collides(x.q, 0.0)) return hit;
  // Every sample is checked: they are the configurations the run's validator checks when the
  // simulator integrates the same model (kinematic), so a grazing contact between two sparser
  // checks cannot pass here and fail there. A step longer than the resolution also gets the
  // straight segment at that resolution.
  JointVector previous = x.q;
  long k = 0;
  for (; k < max_steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (controller.step(t, x, cmd) != ControlStatus::kRunning) break;
    integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, dt);
    const double t_next = t + dt;
    if (collides(x.q, t_next)) return hit;
    if ((x.q - previous).cwiseAbs().maxCoeff() > resolution_rad) {
      ++hit.checked;
      if (!checker.motion_valid(previous, x.q, resolution_rad)) {
        hit.collides = true;  // a sample between the two collides
        hit.t_s = t_next;
        hit.bodies = "(between samples)";
        return hit;
      }
    }
    previous = x.q;
  }
  hit.duration_s = static_cast<double>(k) * dt;
  return hit;
}

}  // namespace recede::preflight
