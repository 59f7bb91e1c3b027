# Shared part of the paper's RRT + MPC pipeline on its obstacle maps (configs/maps/map{1..4}.yaml
# extend this file; it has no task of its own). Hardikar, Ernest P, Bhikule, "MPC approaches for
# collision free manipulator arm control" (github.com/JoshuaErne/manipulator_mpc): RRT finds a
# joint-space path, an MPC tracks it. Here: best_of_k over bidirectional `rrt`, kinematic simulator,
# independent fcl re-check of the executed trajectory (metrics.json: success, collision_free).
#
# Controller: `mpc.tracking` (jerk-model MPC tracking the time-parametrised path), which also
# scores best_of_k's candidates (`path_cost` = the executed duration). The S-curve fallback:
#   recede run configs/maps/map1.yaml --set controller.plugin=scurve --set planner.params.scorer=""
schema: 1
seed: 1

robot:
  urdf: ../robots/panda/panda.urdf
  limits: ../robots/panda/limits.yaml
  srdf: ../robots/panda/panda.srdf

collision: {plugin: fcl, params: {padding_m: 0.0}}
# rrt re-checks its path at the validator's 0.005 rad (its default 0.001 costs 5x the FCL
# checks: slower plans, shortcutting cut short by the budget; docs/benchmarks.md).
planner:
  plugin: best_of_k
  time_limit_s: 10.0
  params:
    inner: rrt
    inner_params: {bidirectional: true, step_size_rad: 0.3, resolution_rad: 0.005,
                   final_check_resolution_rad: 0.005}
    k: 4
    threads: 2
    scorer: mpc.tracking               # "" = path length
controller: {plugin: mpc.tracking, params: {time_scale: 0.8}}
simulator: {plugin: kinematic}

execution:
  control_period_s: 0.001
  max_duration_s: 60.0
  goal_tolerance_rad: 1.0e-3

validation:
  collision: {plugin: fcl}
  resolution_rad: 0.005
  clearance_stride: 20
