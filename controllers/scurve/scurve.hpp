#pragma once
// controller: scurve — follows a joint-space path segment by segment, rest to rest, each segment
// a symmetric 7-phase jerk-limited ("S-curve") profile along the straight line, synchronised over
// joints. Phase durations are rounded up to whole control periods and the jerk rescaled so each
// segment ends exactly at its waypoint; rounding only lowers jerk, acceleration and velocity, so
// every limit holds. Open loop: it assumes the simulator executes the jerk it is given.
#include <vector>

#include <recede/controller.hpp>

namespace recede::control {

/// Durations of a rest-to-rest S-curve over unit distance with bounds (v, a, j) [1/s, 1/s^2,
/// 1/s^3]: jerk phase tj, constant-acceleration phase ta, cruise tv [s]; total = 4tj + 2ta + tv.
struct SCurveTimes {
  double tj = 0, ta = 0, tv = 0;
  double total() const { return 4 * tj + 2 * ta + tv; }
};
SCurveTimes scurve_times(double v_max, double a_max, double j_max);

class SCurveController final : public Controller {
 public:
  explicit SCurveController(double time_scale) : time_scale_(time_scale) {}
  void start(const ControlTask& task) override;
  ControlStatus step(double t_s, const JointState& state, Command& out) noexcept override;
  std::string message() const override { return message_; }
  std::optional<double> planned_duration_s() const override { return duration_s_; }

 private:
  struct Block {
    long first_step;  // global index of the first control period of this block
    long steps;
    JointVector jerk;  // constant over the block [rad/s^3]
  };
  double time_scale_;
  double dt_ = 1e-3;
  std::vector<Block> blocks_;
  long total_steps_ = 0;
  double duration_s_ = 0;
  std::size_t cursor_ = 0;
  JointState predicted_;
  long predicted_step_ = 0;
  std::string message_;
};

}  // namespace recede::control
