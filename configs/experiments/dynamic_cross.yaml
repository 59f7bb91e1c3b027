# Scenario (b), moving obstacles: online re-checking and replanning (docs/online.md).
# recede run configs/experiments/dynamic_cross.yaml --out /tmp/dynamic_cross  -> metrics.json "online",
# events.csv (every plan/replan/blocked/stop event); validated against the time-varying scene.
schema: 1
name: dynamic_cross
seed: 1
robot:
  urdf: ../robots/panda/panda.urdf
  limits: ../robots/panda/limits.yaml
  srdf: ../robots/panda/panda.srdf
scene: {plugin: scene_file, params: {file: ../scenes/dynamic_cross.yaml}}
task:
  start: ready
  goal: [1.3, 0.3, 0.0, -1.9, 0.0, 2.2, 0.785]
collision: {plugin: fcl, params: {padding_m: 0.01}}
planner:
  plugin: rrt
  time_limit_s: 2.0
  params: {bidirectional: true, step_size_rad: 0.3, resolution_rad: 0.005,
           final_check_resolution_rad: 0.005}
controller: {plugin: mpc.tracking, params: {time_scale: 0.8}}
simulator: {plugin: kinematic}
online:
  lookahead_s: 1.0          # the remaining path is checked against obstacles over [t, t + 1 s]
  check_period_s: 0.01      # every 10 control periods
  replan_budget_s: 0.3      # planner time limit per replan; the arm holds this long (simulated)
  retry_period_s: 0.1
  safety_margin_m: 0.02     # added to padding_m for the online checks and replans
  stop_policy: brake
  moving_replan: true       # replan from the moving state (docs/online.md); false: brake to rest first
execution: {control_period_s: 0.001, max_duration_s: 20.0, goal_tolerance_rad: 1.0e-3}
validation: {collision: {plugin: fcl}, resolution_rad: 0.005, clearance_stride: 20}
