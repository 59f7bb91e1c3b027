#pragma once
// Replanning from the moving state: a committed fallback motion is executed while a new plan is
// sought from its state x(t_h); at t_h the new plan takes over, or the fallback goes on.
#include <optional>
#include <vector>

#include "../online.hpp"
#include "prediction.hpp"
#include "safety.hpp"

namespace recede::online {

/// The motion committed to by a moving replan, and the plan that takes over at its handover.
struct Commit {
  long k0 = 0;                // step of x[0]
  long cont = 0;              // steps tracking the old path (the controller) before braking
  long handover = 0;          // step (from k0) of the handover
  std::vector<JointState> x;  // the committed motion's states at k0 + i
  bool accepted = false;      // a new plan takes over at the handover
  Path path;                  // that plan
  std::optional<Prediction> old_pred;  // restored when the arm goes on tracking the old path
};

/// The committed motion: the longest continue-on-the-old-path (before the predicted contact)
/// then brake, or brake now, that is clear over the look-ahead (time-indexed, and the static
/// scene unpadded). The handover at t_h = t + moving budget from that motion's state x(t_h); the
/// new plan (reconnect to the old path + shortcut, else the planner) is accepted only when its
/// predicted motion from x(t_h) is clear and the attempt took no more wall time than the budget.
class MovingReplanner {
 public:
  explicit MovingReplanner(const LoopInput& in) : in_(&in), safety_(in) {}
  /// A replan at step k (time t, state x) after decision d: false when no committed motion is
  /// clear, or when d continues anyway and the committed motion is at rest by t_h (nothing is
  /// changed then). Else fills `commit` (the loop executes commit.x until t_h), may restart the
  /// shadow (`pred` then predicts the new plan), counts the replan in `r` and records its event.
  /// `attempts` numbers the planner's seeds.
  bool replan(long k, double t_s, const JointState& x, const SafetyDecision& d, const Path& path,
              Prediction& pred, Commit& commit, int& attempts, LoopResult& r);
  /// Consecutive failed moving replans on the current path.
  int failures() const { return failures_; }
  void reset_failures() { failures_ = 0; }

 private:
  const LoopInput* in_;  // not owned
  SafetyCheck safety_;
  int failures_ = 0;
  double eval_wall_s_ = 0.0;  // wall time of the last accepted plan check (start + rollout)
};

}  // namespace recede::online
