// Counts global operator new calls in JerkMpcController::step() after start() (expects zero with
// the structured solver). The replacement operators apply to this whole test binary; they count.
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include <recede/triple_integrator.hpp>

#include "count_new.hpp"  // this binary's global operator new counts
#include "mpc_controller.hpp"
#include "mpc_test_support.hpp"

using recede::test_support::g_counting;
using recede::test_support::g_new_calls;

namespace recede::mpc {
namespace {

// Whole closed-loop runs (every re-solve, the end game, the hold, a NaN state) with zero
// allocations inside step().
TEST(MpcAllocationTest, StepDoesNotAllocateAfterStart) {
  const JointLimits L = testing::panda_limits();
  std::mt19937_64 rng(17);
  for (const MpcMode mode : {MpcMode::kPointToPoint, MpcMode::kTracking}) {
    for (const int horizon : {10, 20, 40}) {
      ControlTask task;
      task.limits = &L;
      const JointVector a = testing::random_configuration(L, rng);
      const JointVector b = a + 0.4 * (testing::random_configuration(L, rng) - a);
      task.path = {a, 0.5 * (a + b), b};
      task.start = JointState::at_rest(a);
      JerkMpcController c(mode == MpcMode::kTracking
                              ? testing::default_options(mode, horizon, 1000, 1, 1e-3)
                              : testing::default_options(mode, horizon),
                          "x");
      c.start(task);
      JointState x = task.start;
      Command cmd = Command::zeros(7);
      long steps = 0;
      g_new_calls = 0;
      g_counting = true;
      ControlStatus st = ControlStatus::kRunning;
      for (long k = 0; k < 100000 && st == ControlStatus::kRunning; ++k, ++steps) {
        st = c.step(static_cast<double>(k) * 1e-3, x, cmd);
        integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, 1e-3);
      }
      c.step(static_cast<double>(steps) * 1e-3, x, cmd);  // hold after the end
      JointState bad = x;
      bad.q[0] = std::numeric_limits<double>::quiet_NaN();
      c.step(static_cast<double>(steps + 1) * 1e-3, bad, cmd);
      g_counting = false;
      EXPECT_EQ(st, ControlStatus::kFinished);
      EXPECT_GT(c.solves(), 10);
      EXPECT_EQ(g_new_calls.load(), 0) << "horizon " << horizon << ", " << steps << " steps";
    }
  }
}

}  // namespace
}  // namespace recede::mpc
