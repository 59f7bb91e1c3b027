# A straight-line demo: the Franka Panda moves from its ready pose to a goal beside a box,
# planned, controlled and simulated; the executed trajectory is re-checked independently.
schema: 1
name: direct_scurve
seed: 1

robot:
  urdf: robots/panda/panda.urdf        # relative paths resolve against this file's folder
  limits: robots/panda/limits.yaml     # q, qd, qdd, jerk per joint (Franka's published limits)
  srdf: robots/panda/panda.srdf        # allowed self-collision pairs, named states

scene:
  plugin: scene_file
  params: {file: scenes/table_boxes.yaml}

task:
  start: ready                         # a named state of the SRDF, or 7 joint angles [rad]
  goal: [-0.6, 0.4, 0.2, -1.9, 0.1, 2.3, 0.785]

collision: {plugin: fcl, params: {padding_m: 0.0}}
planner: {plugin: direct, time_limit_s: 5.0, params: {resolution_rad: 0.005}}
controller: {plugin: scurve, params: {time_scale: 0.8}}
simulator: {plugin: kinematic}

execution:
  control_period_s: 0.001              # 1 kHz
  max_duration_s: 30.0
  goal_tolerance_rad: 1.0e-3

validation:                            # independent re-check of what was executed
  collision: {plugin: fcl}
  resolution_rad: 0.005
  clearance_stride: 20
