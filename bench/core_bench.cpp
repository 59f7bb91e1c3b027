// Core hot paths: forward kinematics of the Panda, and the fcl backend's in_collision for the
// Panda (primitive model) against a 10-box scene. Median over repetitions:
//   build/bench/recede_core_bench --benchmark_repetitions=10
//   --benchmark_report_aggregates_only=true
#include <random>

#include <benchmark/benchmark.h>

#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "fcl_backend.hpp"

namespace {

recede::RobotModel panda() {
  recede::RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  return recede::RobotModel::load(o);
}

std::vector<recede::JointVector> configurations(const recede::RobotModel& m, int count) {
  std::mt19937_64 rng(42);
  std::vector<recede::JointVector> out;
  for (int k = 0; k < count; ++k) {
    recede::JointVector q(m.dof());
    for (int i = 0; i < m.dof(); ++i)
      q[i] =
          std::uniform_real_distribution<double>(m.limits().lower()[i], m.limits().upper()[i])(rng);
    out.push_back(q);
  }
  return out;
}

void BM_ForwardKinematics(benchmark::State& state) {
  const recede::RobotModel m = panda();
  const auto qs = configurations(m, 1024);
  std::vector<recede::Pose> X(static_cast<std::size_t>(m.num_links()));
  std::size_t i = 0;
  for (auto _ : state) {
    m.forward_kinematics(qs[i++ & 1023], X);
    benchmark::DoNotOptimize(X.data());
  }
}
BENCHMARK(BM_ForwardKinematics);

recede::Scene ten_boxes() {
  std::vector<recede::Obstacle> obs;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xy(-0.8, 0.8), z(0.0, 1.0), s(0.05, 0.25);
  for (int k = 0; k < 10; ++k) {
    recede::Obstacle o;
    o.name = "box" + std::to_string(k);
    o.shape.type = recede::ShapeType::kBox;
    o.shape.size = {s(rng), s(rng), s(rng)};
    o.X_WO.p = {xy(rng), xy(rng), z(rng)};
    obs.push_back(o);
  }
  return recede::Scene(obs);
}

// Arg 0: recede's GJK/EPA narrow phase (the default), arg 1: FCL's libccd (the baseline).
recede::collision::FclOptions narrow(const benchmark::State& state) {
  recede::collision::FclOptions o;
  o.narrow_phase = state.range(0) == 0 ? recede::collision::FclOptions::NarrowPhase::kGjk
                                       : recede::collision::FclOptions::NarrowPhase::kFcl;
  return o;
}

void BM_FclInCollision10Boxes(benchmark::State& state) {
  const recede::RobotModel m = panda();
  recede::collision::FclChecker checker(m, ten_boxes(), narrow(state));
  const auto qs = configurations(m, 1024);
  std::size_t i = 0, hits = 0;
  for (auto _ : state) hits += checker.in_collision(qs[i++ & 1023]) ? 1 : 0;
  state.counters["collision_fraction"] = static_cast<double>(hits) / static_cast<double>(i);
}
BENCHMARK(BM_FclInCollision10Boxes)->ArgName("fcl_narrow_phase")->Arg(0)->Arg(1);

// Scene pairs only (no self-collision): every configuration reaches the obstacle narrow phase
// instead of exiting at the first self-collision.
void BM_FclInCollision10BoxesSceneOnly(benchmark::State& state) {
  const recede::RobotModel m = panda();
  auto o = narrow(state);
  o.self_collision = false;
  recede::collision::FclChecker checker(m, ten_boxes(), o);
  const auto qs = configurations(m, 1024);
  std::size_t i = 0, hits = 0;
  for (auto _ : state) hits += checker.in_collision(qs[i++ & 1023]) ? 1 : 0;
  state.counters["collision_fraction"] = static_cast<double>(hits) / static_cast<double>(i);
}
BENCHMARK(BM_FclInCollision10BoxesSceneOnly)->ArgName("fcl_narrow_phase")->Arg(0)->Arg(1);

void BM_FclDistance10Boxes(benchmark::State& state) {
  const recede::RobotModel m = panda();
  recede::collision::FclChecker checker(m, ten_boxes(), narrow(state));
  const auto qs = configurations(m, 1024);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(checker.distance(qs[i++ & 1023]).distance_m);
}
BENCHMARK(BM_FclDistance10Boxes)->ArgName("fcl_narrow_phase")->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
