// One MPC controller step (a re-solve every step) at N = 10, 20, 40 with the structured
// (Goldfarb-Idnani) and the ADMM solver on the identical problem: a Panda rest-to-rest move,
// T_F = 3 s, recalc_period_s = control period, Q = I, R = 1e-6. The state is advanced with the
// exact integrator between steps; each benchmark iteration is one step() at the next control
// time (the horizon shrinks along the run; the run restarts, outside the timing, at the end).
// The QP-only figures are bench/qp_bench.cpp (recede_qp_bench).
//   <build>/controllers/mpc/recede_mpc_bench --benchmark_repetitions=3
//   --benchmark_report_aggregates_only=true
#include <random>

#include <benchmark/benchmark.h>

#include <recede/triple_integrator.hpp>

#include "mpc_controller.hpp"
#include "mpc_test_support.hpp"

namespace {

using namespace recede;
using namespace recede::mpc;

void BM_MpcStep(benchmark::State& state) {
  const int horizon = static_cast<int>(state.range(0));
  const bool admm = state.range(1) != 0;
  const JointLimits L = testing::panda_limits();
  std::mt19937_64 rng(42);
  JointVector a = testing::random_configuration(L, rng);
  JointVector b = a + 0.5 * (testing::random_configuration(L, rng) - a);
  ControlTask task{JointState::at_rest(a), Path{a, b}, &L, 1e-3};
  MpcOptions o = testing::default_options(MpcMode::kPointToPoint, horizon);
  o.final_time_s = 3.0;
  o.recalc_period_s = 1e-3;
  o.terminal_tolerance = 1e-4;  // ADMM meets eps only
  o.solver = admm ? MpcSolver::kAdmm : MpcSolver::kStructured;
  o.check_final_time = false;  // start() without the closed-loop simulation (restarts are cheap)
  JerkMpcController c(o, "bench");
  c.start(task);
  JointState x = task.start;
  Command cmd = Command::zeros(7);
  long k = 0, solves = 0;
  // restrict to the part of the run where every step re-solves (k < T_F - end game)
  const long k_end = 2900;
  for (auto _ : state) {
    const ControlStatus s = c.step(static_cast<double>(k) * 1e-3, x, cmd);
    benchmark::DoNotOptimize(cmd.jerk_end.data());
    solves += c.last_step_solved() ? 1 : 0;
    state.PauseTiming();
    integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, 1e-3);
    if (++k >= k_end || s != ControlStatus::kRunning) {
      c.start(task);
      x = task.start;
      k = 0;
    }
    state.ResumeTiming();
  }
  state.counters["solves_per_step"] =
      benchmark::Counter(static_cast<double>(solves) / static_cast<double>(state.iterations()));
  state.SetLabel(admm ? "admm" : "structured");
}

BENCHMARK(BM_MpcStep)
    ->ArgNames({"N", "admm"})
    ->Args({10, 0})
    ->Args({10, 1})
    ->Args({20, 0})
    ->Args({20, 1})
    ->Args({40, 0})
    ->Args({40, 1})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
