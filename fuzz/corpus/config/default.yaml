# recede's default pipeline: the paper's RRT + MPC on its map 1. Best of 4 bidirectional RRT paths
# (scored by the MPC's path cost), tracked by the jerk-model MPC at 1 kHz in the kinematic
# simulator; the executed trajectory is re-checked independently (fcl, 0.005 rad, every limit).
# The same pipeline on maps 2-4: configs/maps/; a straight-line demo: configs/direct_scurve.yaml.
schema: 1
name: default
seed: 1

robot:
  urdf: robots/panda/panda.urdf        # relative paths resolve against this file's folder
  limits: robots/panda/limits.yaml     # q, qd, qdd, jerk per joint (Franka's published limits)
  srdf: robots/panda/panda.srdf        # allowed self-collision pairs, named states

scene:
  plugin: scene_file
  params: {file: scenes/map1.yaml}     # the paper's map 1 (see the file's header for its source)

task:
  start: [-0.7854, 0.0, 0.0, -1.5708, 0.0, 1.5708, 0.7854]   # a named SRDF state or 7 angles [rad]
  # The paper's goal collides (configs/maps/map1.yaml); this one keeps >= 1 cm from the box.
  goal: [1.25, 0.6283, 0.0, -1.0472, 0.0, 1.5708, 0.7854]

# Planning keeps 1 cm from obstacles, so the MPC's small deviation from the straight path
# segments (< 2e-3 rad) cannot graze them; the validator checks the unpadded model.
collision: {plugin: fcl, params: {padding_m: 0.01}}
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
    scorer: mpc.tracking               # candidates scored by the MPC's path cost
controller: {plugin: mpc.tracking, params: {time_scale: 0.8}}
simulator: {plugin: kinematic}

execution:
  control_period_s: 0.001              # 1 kHz
  max_duration_s: 60.0
  goal_tolerance_rad: 1.0e-3

validation:                            # independent re-check of what was executed
  collision: {plugin: fcl}
  resolution_rad: 0.005
  clearance_stride: 20
