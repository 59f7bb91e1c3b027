# The paper's map 1 with the convex-region MPC: no planner, the controller moves through
# a chain of convex joint-space regions (configs/regions/map1.yaml, made by
#   recede regions generate configs/maps/map1.yaml --options configs/experiments/convex_region_options.yaml --out configs/regions/map1.yaml).
# The RRT + MPC version of the same task: configs/maps/map1.yaml.
schema: 1
name: convex_map1
seed: 1
robot:
  urdf: ../robots/panda/panda.urdf
  limits: ../robots/panda/limits.yaml
  srdf: ../robots/panda/panda.srdf
scene: {plugin: scene_file, params: {file: ../scenes/map1.yaml}}
task:
  start: [-0.7854, 0.0, 0.0, -1.5708, 0.0, 1.5708, 0.7854]
  goal: [1.0654, 0.6283, 0.0, -1.0472, 0.0, 1.5708, 0.7854]   # as configs/maps/map1.yaml
collision: {plugin: fcl, params: {padding_m: 0.0}}   # as configs/maps (the map goal is < 1 cm from the box)
planner: {plugin: region_chain, params: {regions_file: ../regions/map1.yaml}}   # the chain as a path
controller:
  plugin: mpc.convex_regions
  params: {regions_file: ../regions/map1.yaml, horizon: 20, recalc_period_s: 0.02, admm_eps: 1.0e-5,
           max_time_attempts: 2}
simulator: {plugin: kinematic}
execution:
  control_period_s: 0.001
  max_duration_s: 60.0
  goal_tolerance_rad: 1.0e-3
validation:
  collision: {plugin: fcl}
  resolution_rad: 0.005
  clearance_stride: 20
