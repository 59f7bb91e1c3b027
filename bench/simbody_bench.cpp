// Speed of the simbody simulator: the Panda at 1 kHz control in each command mode, tracking a
// smooth joint-space sine. Reports the real-time factor (simulated seconds per wall second) as
// the counter "rtf".
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>

#include <recede/robot_model.hpp>

#include "simbody_simulator.hpp"

namespace {

using recede::Command;
using recede::JointState;
using recede::JointVector;
using recede::sim::CommandMode;

const recede::RobotModel& panda() {
  static const recede::RobotModel robot = [] {
    recede::RobotLoadOptions o;
    o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
    o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
    return recede::RobotModel::load(o);
  }();
  return robot;
}

void run(benchmark::State& st, CommandMode mode, const char* integrator) {
  recede::sim::SimbodyOptions o;
  o.mode = mode;
  o.integrator = integrator;
  o.kp = (JointVector(7) << 600, 600, 600, 600, 250, 150, 50).finished();  // plugin defaults
  o.kd = (JointVector(7) << 15, 50, 15, 40, 6, 5, 2).finished();
  recede::sim::SimbodySimulator sim(panda(), o);
  JointVector q0(7), amp(7);
  q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  amp << 0.3, 0.2, 0.3, 0.25, 0.3, 0.3, 0.3;
  const double w = 2.0, dt = 1e-3;
  JointState x0 = JointState::at_rest(q0);
  x0.qd = amp * w;
  sim.reset(x0, 0.0);
  Command c = Command::hold(q0);
  long k = 0;
  for (auto _ : st) {
    const double t = static_cast<double>(++k) * dt;
    for (int i = 0; i < 7; ++i) {
      c.q_ref[i] = q0[i] + amp[i] * std::sin(w * t);
      c.qd_ref[i] = amp[i] * w * std::cos(w * t);
      c.qdd_ref[i] = -amp[i] * w * w * std::sin(w * t);
    }
    sim.step(c, dt);
    benchmark::DoNotOptimize(sim.state().q.data());
  }
  st.counters["rtf"] =
      benchmark::Counter(dt * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["internal_steps_per_step"] =
      static_cast<double>(sim.internal_steps()) / static_cast<double>(std::max<long>(k, 1));
  st.counters["realizations_per_step"] =
      static_cast<double>(sim.realizations()) / static_cast<double>(std::max<long>(k, 1));
  if (sim.diverged()) st.SkipWithError(sim.divergence_reason().c_str());
}

// The plugin's default integrator (verlet, accuracy 1e-6) in each command mode.
const std::string kDefault = recede::sim::SimbodyOptions{}.integrator;
void BM_Position(benchmark::State& st) { run(st, CommandMode::kPosition, kDefault.c_str()); }
void BM_PositionVelocity(benchmark::State& st) {
  run(st, CommandMode::kPositionVelocity, kDefault.c_str());
}
void BM_PositionVelocityAcceleration(benchmark::State& st) {
  run(st, CommandMode::kPositionVelocityAcceleration, kDefault.c_str());
}
// rk3 in each mode, for comparison with the default integrator.
void BM_Position_RK3(benchmark::State& st) { run(st, CommandMode::kPosition, "rk3"); }
void BM_PositionVelocity_RK3(benchmark::State& st) {
  run(st, CommandMode::kPositionVelocity, "rk3");
}
// Other integrators in position_velocity_acceleration mode.
void BM_PVA_RKMerson(benchmark::State& st) {
  run(st, CommandMode::kPositionVelocityAcceleration, "rkmerson");
}
void BM_PVA_RK3(benchmark::State& st) {
  run(st, CommandMode::kPositionVelocityAcceleration, "rk3");
}
void BM_PVA_RK2(benchmark::State& st) {
  run(st, CommandMode::kPositionVelocityAcceleration, "rk2");
}
void BM_PVA_SemiExplicitEuler2(benchmark::State& st) {
  run(st, CommandMode::kPositionVelocityAcceleration, "semi_explicit_euler2");
}

BENCHMARK(BM_Position)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PositionVelocity)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PositionVelocityAcceleration)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Position_RK3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PositionVelocity_RK3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PVA_RK3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PVA_RKMerson)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PVA_RK2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PVA_SemiExplicitEuler2)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
