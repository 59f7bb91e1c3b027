# Baseline pipeline (RRT + MPC, as configs/maps/common.yaml) for the MBM problems of
# convex_mbm.yaml; the experiment replaces scene, start and goal per problem. Standalone it runs
# box_0001. Robot: the reference Panda meshes from data/panda_reference.
schema: 1
name: convex_mbm_base
seed: 1
robot:
  urdf: ../../data/panda_reference/panda.urdf
  srdf: ../../data/panda_reference/panda.srdf
  limits: ../robots/panda/limits.yaml
  package_paths: [../../data/panda_reference]
scene: {plugin: mbm, params: {file: ../../data/mbm/box/box_0001.yaml}}
task:
  start: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
  goal: [0.4534448383669427, 1.7628, 0.1941262264518609, -0.8667848896139277, -0.3798524112731043, 2.606927984171601, -0.1898611792470702]
collision: {plugin: fcl, params: {padding_m: 0.0}}
planner:
  plugin: best_of_k
  time_limit_s: 10.0
  params:
    inner: rrt
    inner_params: {bidirectional: true, step_size_rad: 0.3, resolution_rad: 0.005}
    k: 4
    threads: 2
    scorer: mpc.tracking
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
