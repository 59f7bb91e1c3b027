# A fixed small sweep (docs/benchmarks.md, docs/reproduction.md: sweep throughput):
# 3 MotionBenchMaker families x 10 problems x 2 pipelines x 2 runs = 120 runs, 5 s limit each,
# on the reference Panda (meshes) from data/panda_reference.
#   recede bench configs/experiments/bench_mbm_small.yaml --out out/bench_mbm_small
#   recede bench configs/experiments/bench_mbm_small.yaml --shard 2/4 --out out/shard2   # 1/4 of it
#   recede report out/bench_mbm_small --out out/report
schema: 1
name: bench_mbm_small
seed: 1
runs: 2
time_limit_s: 5.0
robot:
  urdf: ../../data/panda_reference/panda.urdf
problem_sets:
  - ../../data/mbm/box
  - ../../data/mbm/table_pick
  - ../../data/mbm/bookshelf_small
pipelines:
  # The planner checks the reference robot's 59-sphere covering model; the validator is always a
  # fresh fcl on the reference meshes.
  - name: rrt_spheres
    planner: rrt
    planner_params: {bidirectional: true}
    collision: spheres
    collision_params: {model: ../../collision/spheres/models/panda_reference_spheres.yaml}
  - name: rrtconnect_spheres
    planner: ompl.RRTConnect
    collision: spheres
    collision_params: {model: ../../collision/spheres/models/panda_reference_spheres.yaml}
