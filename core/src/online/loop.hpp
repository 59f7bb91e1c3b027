#pragma once
// The online loop as an object: the state shared by the modes as members, a handler per mode.
#include <string>

#include "../online.hpp"
#include "common.hpp"
#include "escape.hpp"
#include "moving_replan.hpp"
#include "prediction.hpp"
#include "safety.hpp"

namespace recede::online {

/// One run of the online loop (see run() in online.hpp). Each control period runs the handlers
/// in a fixed order; a handler that changes the mode lets the next ones act in the same period.
class Loop {
 public:
  Loop(const LoopInput& in, Trajectory& trajectory);
  LoopResult run();

 private:
  enum class Mode { kStopped, kHolding, kTracking, kBraking, kEscaping, kCommitted };

  /// One control period; false when the run ends (goal reached, or stopped after a stream broke).
  bool step(long k);
  // Streamed scenes.
  void update_scene(double t);
  void on_scene_changed(double t, Clock::time_point t0);
  // kStopped: escape when about to be hit, else plan once the retry time has come.
  void on_stopped(long k, double t, const JointState& x);
  void try_escape(long k, double t, const JointState& x);
  void plan_at_rest(double t, const JointState& x);
  PlanResult plan_from(double t, const JointState& x, double budget_s, bool short_window);
  // kHolding: start tracking the plan once its predicted motion is checked.
  void start_tracking(double t, const JointState& x);
  // kCommitted: at the handover time, the new plan takes over or the committed motion goes on.
  void hand_over(double t, const JointState& x);
  Event take_over(double t, const JointState& x, const JointState& x_h);
  // kTracking: the safety decision every check period.
  void check_tracking(long k, double t, const JointState& x);
  ControlStatus step_controller(double t, const JointState& x);
  // kEscaping: re-check the escape, execute it, stop at its end.
  void check_escape(long k, double t, const JointState& x);
  void escape_command(long k, double t, const JointState& x);
  // Any other mode without control: brake, stop at rest.
  void brake(double t, const JointState& x);
  void finish(long k);
  void event(double t, std::string kind, std::string detail, double wall_s, bool ok);

  const LoopInput& in_;
  const Settings& cfg_;
  const double dt_, res_;
  const long check_stride_;
  Trajectory& trajectory_;
  LoopResult r_;
  Mode mode_ = Mode::kStopped;
  double next_plan_t_ = 0.0, start_at_ = 0.0, t_started_ = 0.0;
  Path path_;
  int attempts_ = 0, escape_searches_ = 0, failures_ = 0, first_plan_retries_ = 0;
  bool moved_ = false;  // execution has started
  bool planned_once_ = false, force_check_ = false, warned_ = false, stream_broken_ = false;
  std::string stream_error_;
  std::string last_reason_ = "first plan";  // why the arm stopped (the reason of a replan at rest)
  Command cmd_;
  Prediction pred_;
  SafetyCheck safety_;
  MovingReplanner replanner_;
  Commit commit_;
  Escape escape_;
};

}  // namespace recede::online
