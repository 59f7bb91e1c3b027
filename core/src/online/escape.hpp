#pragma once
// Escapes: at rest and about to be hit, move out of the way with a straight joint-space move.
#include <cstdint>
#include <string>

#include "../online.hpp"
#include "safety.hpp"
#include "straight_move.hpp"

namespace recede::online {

/// An escape motion under execution.
struct Escape {
  Move move;
  long k0 = 0;           ///< step of its start
  double until_s = 0.0;  ///< its checks cover the motion, a replan and the look-ahead after it
  bool warned = false;   ///< an "unclear" event was recorded
};

struct EscapeSearch {
  bool go = false;  ///< a motion was found (clear, or hit later than staying)
  Move move;
  std::string why;
};

/// At rest at x (time t_s), about to be hit at hit_rest_s: straight moves (back along the
/// executed route, ahead along the path, random directions), each time-indexed checked including
/// a hold at its end over the replan budget and the look-ahead; the shortest clear one, else the
/// one hit latest. padded_start: x is within the static padding (moves are checked unpadded).
/// `search` numbers the searches of a run (the seed of the random directions).
EscapeSearch find_escape(const LoopInput& in, const Trajectory& executed, const Path& path,
                         double t_s, const JointState& x, double hit_rest_s, bool padded_start,
                         int search);

/// A re-check of the rest of an escape under execution.
struct EscapeCheck {
  enum class Kind { kClear, kBrake, kContinue } kind = Kind::kClear;
  std::string detail;  ///< why (kBrake, kContinue)
};

/// The rest of the escape from step k (time-indexed, and the static scene unpadded: a streamed
/// scene may have changed); no longer clear -> brake, unless braking is hit earlier (continue).
EscapeCheck recheck_escape(const LoopInput& in, const SafetyCheck& safety, const Escape& escape,
                           long k, double t_s, const JointState& x);

}  // namespace recede::online
