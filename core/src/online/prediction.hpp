#pragma once
// Where the arm will be and when: the shadow controller rolled out on the triple integrator.
#include <string>
#include <vector>

#include "../online.hpp"
#include "common.hpp"

namespace recede::online {

/// The controller's motion as the shadow instance predicts it: states at t0 + i * dt, extended
/// on demand; after `finished` the arm holds the last state. A copyable value (a moving replan
/// keeps the old one to restore it).
class Prediction {
 public:
  Prediction(Controller& shadow, const JointVector& q0, double dt_s);
  /// Predicts from x at t_s on (the shadow was just started from x).
  void restart(double t_s, const JointState& x);
  /// Rolls the shadow out until the prediction covers until_s or the shadow stops running.
  void extend(double until_s);
  /// Adds the predicted rest of the motion from the arm's state x at t_s over horizon_s to
  /// `out`; returns the prediction's index for t_s.
  long add_continue(double t_s, const JointState& x, double horizon_s, TimedMotion& out);
  /// The index for t_s, clamped to the predicted states.
  long index_at(double t_s) const;
  /// The prediction is complete (the shadow now holds another task).
  void mark_finished() { finished_ = true; }
  const JointState& state(long i) const { return x_[static_cast<std::size_t>(i)]; }
  std::size_t size() const { return x_.size(); }
  long last_index() const { return static_cast<long>(x_.size()) - 1; }

 private:
  Controller* shadow_;  // not owned
  double dt_s_;
  double t0_s_ = 0.0;
  std::vector<JointState> x_;
  JointState sim_;
  Command cmd_;
  bool finished_ = true;
};

/// Where a predicted motion first touches the static scene or the robot itself.
struct StaticHit {
  double t_s = kInf;   ///< +infinity when never
  std::string bodies;  ///< which bodies, and their distance (when finite)
};

/// The predicted motion from index `from` on (at t_s), thinned to a quarter of resolution_rad,
/// against `exact` (the static scene and the robot, unpadded).
StaticHit first_static_hit(const Prediction& pred, double t_s, std::size_t from,
                           CollisionChecker& exact, double resolution_rad, double dt_s);

}  // namespace recede::online
