#pragma once
// Rest-to-rest straight joint-space moves (the escape motions).
#include <vector>

#include "../online.hpp"

namespace recede::online {

/// Duration of a rest-to-rest straight move under quintic time scaling at 90 % of the limits.
double straight_move_time(const JointVector& d, const JointLimits& limits);

/// A rest-to-rest straight joint-space move `from` -> `to` after holding `hold_steps` periods
/// (quintic time scaling, then an exact stop). jerk[i] is the command of period i, q[i] the
/// position at its start (q.size() == jerk.size() + 1).
struct Move {
  std::vector<JointVector> jerk, q;
};

Move straight_move(const JointVector& from, const JointVector& to, const JointLimits& limits,
                   double dt_s, long hold_steps);

}  // namespace recede::online
