// Nearest-neighbour queries of the planners' KdTree in the Panda's 7-D joint space: the SIMD scan
// (float pre-pass + exact check; linear_threshold = KdTree::kMaxLinear) against the k-d tree
// (linear_threshold = 1), at RRT tree sizes. Points and queries uniform in Franka's joint limits,
// seeded. Run (medians; quote CPU time and the `uptime` load):
//   build/bench/recede_nn_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "kd_tree.hpp"

namespace {

using recede::JointVector;
using recede::planners::KdTree;

constexpr double kLo[7] = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
constexpr double kHi[7] = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};

std::vector<JointVector> uniform_points(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<JointVector> out;
  for (int i = 0; i < n; ++i) {
    JointVector q(7);
    for (int d = 0; d < 7; ++d) q[d] = std::uniform_real_distribution<double>(kLo[d], kHi[d])(rng);
    out.push_back(q);
  }
  return out;
}

void run(benchmark::State& state, int linear_threshold) {
  const int n = static_cast<int>(state.range(0));
  KdTree tree(linear_threshold);
  for (const auto& p : uniform_points(n, 1)) tree.add(p);
  const auto queries = uniform_points(1024, 2);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tree.nearest(queries[k++ % queries.size()]));
  }
  state.counters["per_query"] =
      benchmark::Counter(static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_nn_scan(benchmark::State& state) { run(state, KdTree::kMaxLinear); }
void BM_nn_tree(benchmark::State& state) { run(state, 1); }

BENCHMARK(BM_nn_scan)->Arg(100)->Arg(300)->Arg(1000)->Arg(2000)->Arg(4000);
BENCHMARK(BM_nn_tree)->Arg(100)->Arg(300)->Arg(1000)->Arg(2000)->Arg(4000)->Arg(20000);

}  // namespace

BENCHMARK_MAIN();
