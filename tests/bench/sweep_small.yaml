# The ctest sweep: the two tiny problems x 2 pipelines x 2 runs = 8 short runs.
schema: 1
name: sweep_small
seed: 3
runs: 2
time_limit_s: 2.0
robot:
  urdf: ../../configs/robots/panda/panda.urdf
problem_sets:
  - problems
pipelines:
  - name: rrt_bi
    planner: rrt
    planner_params: {bidirectional: true}
    collision: fcl
  - name: direct
    planner: direct
