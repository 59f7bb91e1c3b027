# SDK test: the example out-of-tree planner `waypoints` (plugins/examples) around a wall that
# blocks the straight joint-space segment. Run by tests/sdk/sdk_test.cmake with
# RECEDE_PLUGIN_PATH=<examples build> and the installed recede.
schema: 1
name: sdk_waypoints_wall
seed: 3

robot:
  urdf: ../../configs/robots/panda/panda.urdf
  limits: ../../configs/robots/panda/limits.yaml
  srdf: ../../configs/robots/panda/panda.srdf

scene:
  obstacles:
    - {name: wall, type: box, size: [0.3, 0.05, 0.7], position: [0.55, 0.0, 0.35]}

task:
  start: [-1.2, 0.5, 0.0, -1.6, 0.0, 2.1, 0.785]
  goal: [1.2, 0.5, 0.0, -1.6, 0.0, 2.1, 0.785]

collision: {plugin: fcl}
planner: {plugin: waypoints, time_limit_s: 5.0, params: {resolution_rad: 0.005}}
controller: {plugin: scurve, params: {time_scale: 0.8}}
simulator: {plugin: kinematic}

execution:
  control_period_s: 0.001
  max_duration_s: 30.0
  goal_tolerance_rad: 1.0e-3

validation:
  collision: {plugin: fcl}
  resolution_rad: 0.005
  clearance_stride: 20
