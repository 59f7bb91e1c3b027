// fcl backend in_collision per configuration on three MotionBenchMaker scenes: the Panda as
// primitives (configs/robots/panda), as the reference collision meshes (BVHs), and the primitive
// Panda against the scene voxelised into a 2 cm OctoMap octree. 1024 seeded random
// configurations within the joint limits, cycled. Medians:
//   build/bench/recede_collision_bench --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <recede/mbm/problem.hpp>
#include <recede/octomap/octree_io.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "fcl_backend.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kSrc = RECEDE_SOURCE_DIR;
const fs::path kData = kSrc / "data";
const char* const kScenes[] = {"bookshelf_small/bookshelf_small_0001.yaml", "cage/cage_0001.yaml",
                               "table_pick/table_pick_0001.yaml"};

recede::RobotModel panda(bool meshes) {
  recede::RobotLoadOptions o;
  o.limits = kSrc / "configs/robots/panda/limits.yaml";
  if (meshes) {
    o.urdf = kData / "panda_reference/panda.urdf";
    o.srdf = kData / "panda_reference/panda.srdf";
    o.package_paths = {kData / "panda_reference"};
  } else {
    o.urdf = kSrc / "configs/robots/panda/panda.urdf";
    o.srdf = kSrc / "configs/robots/panda/panda.srdf";
  }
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

bool inside(const recede::Obstacle& o, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p = o.X_WO.R.transpose() * (p_W - o.X_WO.p);
  switch (o.shape.type) {
    case recede::ShapeType::kBox:
      return (p.cwiseAbs() - 0.5 * o.shape.size).maxCoeff() <= 0;
    case recede::ShapeType::kCylinder:
      return std::abs(p.z()) <= 0.5 * o.shape.length && p.head<2>().norm() <= o.shape.radius;
    case recede::ShapeType::kSphere:
      return p.norm() <= o.shape.radius;
    default:
      return false;
  }
}

/// The primitive scene voxelised: every 2 cm cell whose centre lies in an obstacle, in a 2 m
/// cube around the robot.
recede::Scene octree_scene(const recede::Scene& scene, const std::string& tag) {
  const double res = 0.02;
  octomap::OcTree tree(res);
  for (double x = -1.0; x < 1.0; x += res)
    for (double y = -1.0; y < 1.0; y += res)
      for (double z = -0.8; z < 1.2; z += res) {
        const Eigen::Vector3d c(x + 0.5 * res, y + 0.5 * res, z + 0.5 * res);
        for (const auto& o : scene.obstacles())
          if (inside(o, c)) {
            tree.updateNode(octomap::point3d(float(c.x()), float(c.y()), float(c.z())), true);
            break;
          }
      }
  tree.updateInnerOccupancy();
  tree.prune();
  const fs::path f = fs::temp_directory_path() / ("recede_bench_" + tag + ".bt");
  recede::collision::save_octree(tree, f);
  recede::Obstacle o;
  o.name = "octree";
  o.shape.type = recede::ShapeType::kOctree;
  o.shape.file = f.string();
  return recede::Scene({o});
}

// range(0): scene index; range(1): 0 primitives, 1 meshes, 2 octree (primitive robot).
void BM_InCollision(benchmark::State& state) {
  const auto p = recede::mbm::load_problem(kData / "mbm" / kScenes[state.range(0)]);
  const int model = static_cast<int>(state.range(1));
  const recede::RobotModel robot = panda(model == 1);
  const recede::Scene scene = model == 2 ? octree_scene(recede::mbm::problem_scene(p), p.family)
                                         : recede::mbm::problem_scene(p);
  recede::collision::FclChecker checker(robot, scene, {});
  const auto qs = configurations(robot, 1024);
  int hits = 0;
  for (const auto& q : qs) hits += checker.in_collision(q);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(checker.in_collision(qs[i++ & 1023]));
  state.counters["colliding_frac"] = hits / 1024.0;
  state.SetLabel(p.family + (model == 0 ? "/primitives" : model == 1 ? "/meshes" : "/octree"));
}
BENCHMARK(BM_InCollision)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.3);

}  // namespace

BENCHMARK_MAIN();
