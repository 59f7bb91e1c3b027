#include "kinematic_simulator.hpp"

#include <cmath>
#include <stdexcept>

#include <recede/triple_integrator.hpp>

namespace recede::sim {

KinematicSimulator::KinematicSimulator(JointLimits limits, double tolerance_rel)
    : limits_(std::move(limits)), tolerance_rel_(tolerance_rel) {
  reported_.assign(static_cast<std::size_t>(limits_.dof()), 0u);
}

void KinematicSimulator::reset(const JointState& x0, double t0_s) {
  if (x0.q.size() != limits_.dof() || x0.qd.size() != limits_.dof() ||
      x0.qdd.size() != limits_.dof())
    throw std::invalid_argument("kinematic: the initial state has the wrong number of joints");
  if (!x0.q.allFinite() || !x0.qd.allFinite() || !x0.qdd.allFinite())
    throw std::invalid_argument("kinematic: the initial state is not finite");
  x_ = x0;
  t_ = t0_s;
  jerk_ = JointVector::Zero(limits_.dof());
  events_.clear();
  reported_.assign(static_cast<std::size_t>(limits_.dof()), 0u);
}

void KinematicSimulator::check(double t, const char* kind, int joint, double value, double limit) {
  const unsigned bit = kind[0] == 'p'   ? 1u
                       : kind[0] == 'v' ? 2u
                       : kind[0] == 'a' ? 4u
                       : kind[0] == 'j' ? 8u
                                        : 16u;
  auto& seen = reported_[static_cast<std::size_t>(joint)];
  if (seen & bit) return;
  seen |= bit;
  events_.push_back({t, std::string(kind) + "_limit", joint, value, limit});
}

void KinematicSimulator::step(const Command& command, double dt_s) {
  if (!(dt_s > 0) || command.jerk_begin.size() != limits_.dof() ||
      command.jerk_end.size() != limits_.dof())
    throw std::invalid_argument("kinematic: bad step (dt must be > 0, jerk sized to the robot)");
  if (!command.jerk_begin.allFinite() || !command.jerk_end.allFinite()) {
    events_.push_back({t_, "divergence", -1, std::nan(""), 0.0});
    return;
  }
  for (int i = 0; i < limits_.dof(); ++i) {
    const double jl = limits_.jerk()[i] * (1 + tolerance_rel_);
    const double jm = std::max(std::abs(command.jerk_begin[i]), std::abs(command.jerk_end[i]));
    if (jm > jl) check(t_, "jerk", i, jm, limits_.jerk()[i]);
  }
  integrate_linear_jerk(x_, command.jerk_begin, command.jerk_end, dt_s);
  jerk_ = command.jerk_end;
  t_ += dt_s;
  for (int i = 0; i < limits_.dof(); ++i) {
    const double range = limits_.upper()[i] - limits_.lower()[i];
    if (x_.q[i] > limits_.upper()[i] + tolerance_rel_ * range)
      check(t_, "position", i, x_.q[i], limits_.upper()[i]);
    if (x_.q[i] < limits_.lower()[i] - tolerance_rel_ * range)
      check(t_, "position", i, x_.q[i], limits_.lower()[i]);
    if (std::abs(x_.qd[i]) > limits_.velocity()[i] * (1 + tolerance_rel_))
      check(t_, "velocity", i, x_.qd[i], limits_.velocity()[i]);
    if (std::abs(x_.qdd[i]) > limits_.acceleration()[i] * (1 + tolerance_rel_))
      check(t_, "acceleration", i, x_.qdd[i], limits_.acceleration()[i]);
  }
}

}  // namespace recede::sim
