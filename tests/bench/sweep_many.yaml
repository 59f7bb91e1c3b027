# The interruption test's sweep: many short runs (direct + rrt on the two tiny problems), so that a
# SIGINT lands in the middle of the sweep.
schema: 1
name: sweep_many
seed: 1
runs: 150
time_limit_s: 2.0
robot:
  urdf: ../../configs/robots/panda/panda.urdf
problem_sets:
  - problems
pipelines:
  - name: direct
    planner: direct
  - name: rrt_bi
    planner: rrt
    planner_params: {bidirectional: true}
