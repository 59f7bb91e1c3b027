#pragma once
// The safety decision while tracking: continue, continue a while then brake, or brake now.
#include <optional>
#include <string>

#include "../online.hpp"
#include "common.hpp"
#include "prediction.hpp"

namespace recede::online {

enum class Decision { kClear, kFallback, kBrakeClear, kBrakeEscape, kUnclear };

struct SafetyDecision {
  Decision kind = Decision::kClear;
  std::string why;      ///< the reason (empty when clear)
  long j = 0;           ///< the prediction's index for the decision time
  double hit_c = kInf;  ///< the predicted contact when continuing
};

/// The checks of motions that leave or follow the planned path: against the moving obstacles
/// (time-indexed) and the static scene and the robot itself (unpadded).
class SafetyCheck {
 public:
  explicit SafetyCheck(const LoopInput& in) : in_(&in) {}
  /// First contact of a brake (or continue-then-brake) motion over [t_s, until_s], +infinity
  /// when clear.
  double first_contact(TimedMotion& motion, double t_s, double until_s) const;
  /// Continue when the predicted rest of the motion is clear over the look-ahead, or when
  /// continuing for a while and then braking is (a fallback that stays clear); else brake.
  /// Neither clear: brake if the arm is at rest well before the predicted contact (so it can
  /// escape), else take whichever is hit later.
  SafetyDecision decide(Prediction& pred, double t_s, const JointState& x) const;

 private:
  /// Steps (from j) of the shortest clear continue-then-brake fallback, if any.
  std::optional<long> clear_fallback(const Prediction& pred, double t_s, const JointState& x,
                                     long j, double hit_c, double until_s) const;

  const LoopInput* in_;  // not owned
};

}  // namespace recede::online
