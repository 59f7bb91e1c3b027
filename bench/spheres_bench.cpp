// spheres vs fcl: in_collision per configuration on three MotionBenchMaker scenes, the same 1024
// seeded configurations (uniform in the Panda limits) for every backend:
//   spheres_single / spheres_batch : reference-Panda covering sphere model (59 spheres)
//   fcl_meshes                      : the reference Panda's collision meshes (FCL BVHs)
//   fcl_primitives / spheres_project_batch : the project's primitive Panda and its sphere model
//   spheres_motion_* : motion_valid on short edges: batched (+ interval certificates at 0.001
//                      rad) vs the core's sample-by-sample default
// Run (medians, as in docs/spheres.md; quote CPU time and the `uptime` load):
//   build-spheres/bench/recede_spheres_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true --benchmark_min_time=0.2
// The "per_config" counter is seconds per configuration (batched: per iteration 64 of them).
#include <random>

#include <benchmark/benchmark.h>

#include <recede/config.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "fcl_backend.hpp"
#include "spheres_backend.hpp"

namespace {

using recede::JointVector;
constexpr int kConfigs = 1024;
constexpr int kBatch = 64;

recede::RobotModel reference_panda() {
  recede::RobotLoadOptions o;
  o.urdf = std::string(RECEDE_DATA_DIR) + "/panda_reference/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_DATA_DIR) + "/panda_reference/panda.srdf";
  o.package_paths = {std::string(RECEDE_DATA_DIR) + "/panda_reference"};
  return recede::RobotModel::load(o);
}
recede::RobotModel project_panda() {
  recede::RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  return recede::RobotModel::load(o);
}
const char* kScenes[] = {"bookshelf_small", "cage", "table_pick"};
recede::Scene scene(int i) {
  const std::string f = kScenes[i];
  const recede::ConfigNode doc =
      recede::load_yaml_file(std::string(RECEDE_DATA_DIR) + "/mbm/" + f + "/" + f + "_0001.yaml");
  return recede::Scene(recede::parse_obstacles(doc.at("obstacles")));
}
std::vector<JointVector> configurations(const recede::RobotModel& m) {
  std::mt19937_64 rng(42);
  std::vector<JointVector> out;
  for (int k = 0; k < kConfigs; ++k) {
    JointVector q(m.dof());
    for (int i = 0; i < m.dof(); ++i)
      q[i] =
          std::uniform_real_distribution<double>(m.limits().lower()[i], m.limits().upper()[i])(rng);
    out.push_back(q);
  }
  return out;
}
recede::collision::SpheresOptions ref_model() {
  recede::collision::SpheresOptions o;
  o.model =
      std::string(RECEDE_SOURCE_DIR) + "/collision/spheres/models/panda_reference_spheres.yaml";
  return o;
}
recede::collision::SpheresOptions project_model() {
  recede::collision::SpheresOptions o;
  o.model = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/spheres.yaml";
  return o;
}
void per_config(benchmark::State& state, double n) {
  state.counters["per_config"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_spheres_single(benchmark::State& state) {
  const auto robot = reference_panda();
  recede::collision::SpheresChecker c(robot, scene(static_cast<int>(state.range(0))), ref_model());
  const auto qs = configurations(robot);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(c.in_collision(qs[i++ & (kConfigs - 1)]));
  per_config(state, 1);
  state.SetLabel(kScenes[state.range(0)]);
}
void batch(benchmark::State& state, const recede::RobotModel& robot,
           const recede::collision::SpheresOptions& o) {
  recede::collision::SpheresChecker c(robot, scene(static_cast<int>(state.range(0))), o);
  const auto qs = configurations(robot);
  bool out[kBatch];
  std::size_t i = 0;
  for (auto _ : state) {
    c.in_collision_batch(&qs[i], kBatch, out);
    benchmark::DoNotOptimize(out);
    i = (i + kBatch) & (kConfigs - 1);
  }
  per_config(state, kBatch);
  state.SetLabel(std::string(kScenes[state.range(0)]) + (c.uses_avx2() ? " simd" : " generic") +
                 " lanes " + std::to_string(c.lanes()));
}
void BM_spheres_batch(benchmark::State& state) { batch(state, reference_panda(), ref_model()); }
void BM_spheres_project_batch(benchmark::State& state) {
  batch(state, project_panda(), project_model());
}
void fcl(benchmark::State& state, const recede::RobotModel& robot, bool meshes) {
  recede::collision::FclOptions o;
  o.use_meshes = meshes;
  recede::collision::FclChecker c(robot, scene(static_cast<int>(state.range(0))), o);
  const auto qs = configurations(robot);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(c.in_collision(qs[i++ & (kConfigs - 1)]));
  per_config(state, 1);
  state.SetLabel(kScenes[state.range(0)]);
}
void BM_fcl_meshes(benchmark::State& state) { fcl(state, reference_panda(), true); }
void BM_fcl_primitives(benchmark::State& state) { fcl(state, project_panda(), false); }

// motion_valid on random short edges (free start, random direction, 0.1-0.5 rad long, 0.005 rad
// resolution: 21-101 samples), the same 256 edges per scene for both: batched = the spheres
// override (8 samples per kernel call, any-lane exit), samples = the core's default (one double
// in_collision per sample, bisection order). "per_edge" = seconds per motion_valid call.
struct Edges {
  std::vector<JointVector> q0, q1;
  int valid = 0;
};
Edges short_edges(const recede::RobotModel& robot, recede::collision::SpheresChecker& c,
                  double mean_length_rad = 0.3) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Edges e;
  for (const JointVector& q : configurations(robot)) {
    if (e.q0.size() == 256) break;
    if (c.in_collision(q)) continue;
    JointVector d(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) d[j] = u(rng);
    const double len = mean_length_rad * (1.0 + 0.66 * u(rng));
    e.q0.push_back(q);
    e.q1.push_back(q + d * (len / d.norm()));
    e.valid += c.motion_valid(e.q0.back(), e.q1.back(), 0.005);
  }
  return e;
}
// The timed loop: motion_valid over the edges in turn; "per_edge" counter, label prefix + verdicts.
void time_edges(benchmark::State& state, recede::collision::SpheresChecker& c, const Edges& e,
                double resolution_rad, const std::string& prefix) {
  const std::size_t n = e.q0.size();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.motion_valid(e.q0[i], e.q1[i], resolution_rad));
    i = i + 1 == n ? 0 : i + 1;
  }
  state.counters["per_edge"] = benchmark::Counter(
      1, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(prefix + std::to_string(e.valid) + "/" + std::to_string(n) + " valid at 0.005");
}
void motion(benchmark::State& state, bool batched, double resolution_rad, bool certificates) {
  const auto robot = reference_panda();
  auto o = ref_model();
  o.batched_motion = batched;
  o.interval_certificates = certificates;
  recede::collision::SpheresChecker c(robot, scene(static_cast<int>(state.range(0))), o);
  time_edges(state, c, short_edges(robot, c), resolution_rad,
             std::string(kScenes[state.range(0)]) + " ");
}
// 0.005 rad (the planners' edge resolution; certificates need >= 2 samples per cm of motion,
// so they rarely apply here) and 0.001 rad (the final re-check's resolution).
void BM_spheres_motion_batched(benchmark::State& state) { motion(state, true, 0.005, true); }
void BM_spheres_motion_samples(benchmark::State& state) { motion(state, false, 0.005, false); }
void BM_spheres_motion_fine_certified(benchmark::State& state) { motion(state, true, 0.001, true); }
void BM_spheres_motion_fine_batched(benchmark::State& state) { motion(state, true, 0.001, false); }
void BM_spheres_motion_fine_samples(benchmark::State& state) { motion(state, false, 0.001, false); }

// The float kernel's width on the planners' two motion checks, tight model T: the search's
// 0.6 rad edges at 0.04 rad and the final re-check's 0.3 rad edges at 0.005 rad (certificates
// on), 16 lanes (AVX-512, where the CPU has it) vs 8 (AVX2). Compare with
// --benchmark_enable_random_interleaving=true (the VM's speed drifts between minutes).
void motion_simd(benchmark::State& state, double length_rad, double resolution_rad,
                 recede::collision::SpheresOptions::Simd simd) {
  const auto robot = reference_panda();
  recede::collision::SpheresOptions o;
  o.model = std::string(RECEDE_SOURCE_DIR) +
            "/collision/spheres/models/panda_reference_spheres_tight.yaml";
  o.simd = simd;
  recede::collision::SpheresChecker c(robot, scene(static_cast<int>(state.range(0))), o);
  time_edges(state, c, short_edges(robot, c, length_rad), resolution_rad,
             std::string(kScenes[state.range(0)]) + " lanes " + std::to_string(c.lanes()) + ", ");
}
using Simd = recede::collision::SpheresOptions::Simd;
void BM_spheres_search_edge_avx2(benchmark::State& s) { motion_simd(s, 0.6, 0.04, Simd::kAvx2); }
void BM_spheres_search_edge_auto(benchmark::State& s) { motion_simd(s, 0.6, 0.04, Simd::kAuto); }
void BM_spheres_final_edge_avx2(benchmark::State& s) { motion_simd(s, 0.3, 0.005, Simd::kAvx2); }
void BM_spheres_final_edge_auto(benchmark::State& s) { motion_simd(s, 0.3, 0.005, Simd::kAuto); }
BENCHMARK(BM_spheres_search_edge_avx2)->DenseRange(0, 2);
BENCHMARK(BM_spheres_search_edge_auto)->DenseRange(0, 2);
BENCHMARK(BM_spheres_final_edge_avx2)->DenseRange(0, 2);
BENCHMARK(BM_spheres_final_edge_auto)->DenseRange(0, 2);

BENCHMARK(BM_spheres_motion_batched)->DenseRange(0, 2);
BENCHMARK(BM_spheres_motion_samples)->DenseRange(0, 2);
BENCHMARK(BM_spheres_motion_fine_certified)->DenseRange(0, 2);
BENCHMARK(BM_spheres_motion_fine_batched)->DenseRange(0, 2);
BENCHMARK(BM_spheres_motion_fine_samples)->DenseRange(0, 2);
BENCHMARK(BM_spheres_single)->DenseRange(0, 2);
BENCHMARK(BM_spheres_batch)->DenseRange(0, 2);
BENCHMARK(BM_spheres_project_batch)->DenseRange(0, 2);
BENCHMARK(BM_fcl_meshes)->DenseRange(0, 2);
BENCHMARK(BM_fcl_primitives)->DenseRange(0, 2);

}  // namespace

BENCHMARK_MAIN();
