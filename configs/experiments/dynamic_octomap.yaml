# Scenario (c), moving obstacles: an obstacle appearing in an OctoMap stream. The scene plugin
# pointcloud_stream inserts time-stamped point clouds (configs/scenes/dynamic_octomap/frames.yaml)
# into one octree with free-space ray casting when their time comes; the online loop polls it every
# check period, swaps the planning/checking backends to the new octree, brakes when the predicted
# motion meets the new cells, and replans (docs/online.md). At t = 0.25 s a 12 cm box appears in the
# straight-line region of the motion from `ready`. The validator checks every part of the executed
# trajectory against the octree of its time.
#   recede run configs/experiments/dynamic_octomap.yaml --out /tmp/dynamic_octomap
# A stream that breaks mid-run: --set scene.params.frames=../scenes/dynamic_octomap/frames_broken.yaml
# (safe stop, reason in events.csv and metrics.json).
schema: 1
name: dynamic_octomap
seed: 1
robot:
  urdf: ../robots/panda/panda.urdf
  limits: ../robots/panda/limits.yaml
  srdf: ../robots/panda/panda.srdf
scene:
  plugin: pointcloud_stream
  params:
    frames: ../scenes/dynamic_octomap/frames.yaml
    resolution_m: 0.02
    sensor_origin: [1.5, 0.0, 1.2]   # ray start (base frame: the cloud frame is the base frame)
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
  lookahead_s: 1.0
  check_period_s: 0.01      # the stream is polled this often too
  replan_budget_s: 0.3
  retry_period_s: 0.1
  safety_margin_m: 0.02
  stop_policy: brake
  moving_replan: true       # replan from the moving state (docs/online.md); false: brake to rest first
execution: {control_period_s: 0.001, max_duration_s: 20.0, goal_tolerance_rad: 1.0e-3}
validation: {collision: {plugin: fcl}, resolution_rad: 0.005, clearance_stride: 20}
