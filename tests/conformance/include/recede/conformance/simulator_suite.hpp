#pragma once
// Simulator cases: deterministic stepping, zero command from rest (stays at rest for a kinematic
// simulator; drift is reported, not failed, for one with the dynamic property), limit
// violations reported as events.
#include <recede/conformance/common_suite.hpp>

namespace recede::conformance {

inline Command jerk_command(int n, double j) {
  return {JointVector::Constant(n, j), JointVector::Constant(n, j), JointVector::Zero(n),
          JointVector::Zero(n), JointVector::Zero(n)};
}

inline const JointVector& sim_home() {
  static const JointVector q = jv({0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785});
  return q;
}

inline CaseResult case_simulator_determinism(Harness& h) {
  std::vector<std::vector<JointVector>> runs;
  for (int r = 0; r < 2; ++r) {
    auto sim = h.make<Simulator>(h.default_params());
    sim->reset(JointState::at_rest(sim_home()), 0.0);
    std::vector<JointVector> qs;
    for (int k = 0; k < 500; ++k) {
      const double j = 50.0 * std::sin(0.02 * k);
      sim->step(jerk_command(h.dof(), j), 1e-3);
      qs.push_back(sim->state().q);
    }
    runs.push_back(std::move(qs));
  }
  if (runs[0] != runs[1]) return fail("the same commands gave different states");
  return pass("500 steps, identical states");
}

inline CaseResult case_simulator_rest(Harness& h) {
  auto sim = h.make<Simulator>(h.default_params());
  sim->reset(JointState::at_rest(sim_home()), 0.0);
  for (int k = 0; k < 1000; ++k) {
    Command c = jerk_command(h.dof(), 0.0);
    c.q_ref = sim_home();
    sim->step(c, 1e-3);
  }
  const double drift = (sim->state().q - sim_home()).cwiseAbs().maxCoeff();
  const double speed = sim->state().qd.cwiseAbs().maxCoeff();
  char msg[128];
  std::snprintf(msg, sizeof msg, "after 1 s of zero command: drift %.3g rad, speed %.3g rad/s",
                drift, speed);
  if (h.subject().has(Property::kDynamic)) return pass(std::string("dynamic simulator, ") + msg);
  if (drift > 1e-12 || speed > 1e-12) return fail(msg);
  if (std::abs(sim->time_s() - 1.0) > 1e-9)
    return fail("time_s() is " + std::to_string(sim->time_s()));
  return pass(msg);
}

inline CaseResult case_simulator_limit_events(Harness& h) {
  auto sim = h.make<Simulator>(h.default_params());
  sim->reset(JointState::at_rest(sim_home()), 0.0);
  const double j = 2.0 * h.limits().jerk().maxCoeff();
  for (int k = 0; k < 300; ++k) sim->step(jerk_command(h.dof(), j), 1e-3);
  std::string kinds;
  for (const auto& e : sim->events()) {
    if (kinds.find(e.kind) == std::string::npos) kinds += (kinds.empty() ? "" : ",") + e.kind;
  }
  if (kinds.find("_limit") == std::string::npos)
    return fail("jerk at twice its limit for 0.3 s gave no *_limit event");
  return pass("events: " + kinds);
}

}  // namespace recede::conformance
