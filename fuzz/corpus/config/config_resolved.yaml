schema: 1
name: direct_scurve
seed: 1
robot:
  urdf: ../../../configs/robots/panda/panda.urdf
  limits: ../../../configs/robots/panda/limits.yaml
  srdf: ../../../configs/robots/panda/panda.srdf
scene:
  plugin: scene_file
  params:
    file: ../../../configs/scenes/table_boxes.yaml
task:
  start: ready
  goal: [-0.6, 0.4, 0.2, -1.9, 0.1, 2.3, 0.785]
collision:
  plugin: fcl
  params:
    link_padding_m: {}
    max_step_m: 0
    narrow_phase: gjk
    occupancy_threshold: 0.5
    padding_m: 0
    self_collision: true
    self_padding: false
    use_meshes: true
planner:
  plugin: direct
  params:
    resolution_rad: 0.005
  time_limit_s: 5.0
controller:
  plugin: scurve
  params:
    time_scale: 0.8
simulator:
  plugin: kinematic
  params:
    limit_tolerance_rel: 1e-09
execution:
  control_period_s: 0.001
  max_duration_s: 30.0
  goal_tolerance_rad: 1.0e-3
validation:
  collision:
    plugin: fcl
    params:
      link_padding_m: {}
      max_step_m: 0
      narrow_phase: fcl
      occupancy_threshold: 0.5
      padding_m: 0
      self_collision: true
      self_padding: false
      use_meshes: true
  resolution_rad: 0.005
  clearance_stride: 20
