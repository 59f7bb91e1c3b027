#pragma once
// Kinematic simulator: each joint a triple integrator driven by the commanded jerk, which varies
// linearly over a step (first-order hold). Integration is exact (closed form), not numerical.
#include <vector>

#include <recede/simulator.hpp>

namespace recede::sim {

class KinematicSimulator final : public Simulator {
 public:
  KinematicSimulator(JointLimits limits, double tolerance_rel);
  void reset(const JointState& x0, double t0_s) override;
  void step(const Command& command, double dt_s) override;
  const JointState& state() const override { return x_; }
  double time_s() const override { return t_; }
  const std::vector<SimEvent>& events() const override { return events_; }
  JointVector applied_jerk() const override { return jerk_; }

 private:
  void check(double t, const char* kind, int joint, double value, double limit);
  JointLimits limits_;
  double tolerance_rel_;
  JointState x_;
  JointVector jerk_;
  double t_ = 0.0;
  std::vector<SimEvent> events_;
  std::vector<unsigned> reported_;  // bit per kind, per joint: report the first of each
};

}  // namespace recede::sim
