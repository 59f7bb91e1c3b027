# The paper's control-mode experiment, prepared: the default pipeline with the
# dynamic simbody simulator, whose joint-level controller turns each Command into torques by
# command_mode. Run once per mode:
#   for m in position position_velocity position_velocity_acceleration; do
#     recede run configs/experiments/control_modes.yaml --set simulator.params.command_mode=$m \
#       --out out/control_modes/$m; done
# Compare final_error_rad, final_speed_rad_s, simulator_events (torque_limit, torque_rate_limit,
# *_limit) and validation in each metrics.json, and the tracking error of trajectory.csv against
# a kinematic-simulator run of the same config (--set simulator.plugin=kinematic).
# This is the straight-line demo (direct planner, scurve controller, configs/direct_scurve.yaml's
# scene). The paper's maps: control_modes_map{1..4}.yaml and simulators/simbody/tools/
# control_modes_table.py (docs/simbody.md, "The control-mode experiment on the paper's maps").
schema: 1
name: control_modes
seed: 1

robot:
  urdf: ../robots/panda/panda.urdf
  limits: ../robots/panda/limits.yaml
  srdf: ../robots/panda/panda.srdf

scene:
  plugin: scene_file
  params: {file: ../scenes/table_boxes.yaml}

task:
  start: ready
  goal: [-0.6, 0.4, 0.2, -1.9, 0.1, 2.3, 0.785]

collision: {plugin: fcl, params: {padding_m: 0.0}}
planner: {plugin: direct, time_limit_s: 5.0, params: {resolution_rad: 0.005}}
controller: {plugin: scurve, params: {time_scale: 0.8}}
simulator:
  plugin: simbody
  params:
    command_mode: position_velocity_acceleration   # position | position_velocity | ...
    kp_nm_per_rad: [600, 600, 600, 600, 250, 150, 50]
    kd_nm_s_per_rad: [15, 50, 15, 40, 6, 5, 2]
    torque_rate_limit_nm_per_s: 1000.0
    integrator: verlet
    accuracy: 1.0e-6

execution:
  control_period_s: 0.001
  max_duration_s: 30.0
  goal_tolerance_rad: 1.0e-3

validation:
  collision: {plugin: fcl}
  resolution_rad: 0.005
  clearance_stride: 20
