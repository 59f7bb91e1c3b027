# The paper's control-mode experiment on map 4: the RRT + MPC pipeline of
# configs/maps/map4.yaml executed on the dynamic simbody simulator. Run once per command mode
# (position | position_velocity | position_velocity_acceleration), e.g.
#   recede run configs/experiments/control_modes_map4.yaml \
#     --set simulator.params.command_mode=position --out out/control_modes/map4/position
# or all maps and modes with the table: simulators/simbody/tools/control_modes_table.py.
extends: ../maps/map4.yaml
name: control_modes_map4
# Controller: the map's mpc.tracking with its default state_feedback: nominal (it re-solves from
# its own nominal state and sends that state at t + dt as q_ref/qd_ref/qdd_ref, which the joint
# controller tracks; docs/mpc.md). Not set here so that --set controller.plugin=scurve still works.
# 1 cm planning margin: with none, every mode's executed path (tracking error 1-100 mrad) touched
# an obstacle somewhere (the kinematic run of the same path is collision-free).
collision: {plugin: fcl, params: {padding_m: 0.01}}
simulator:
  plugin: simbody
  params:
    command_mode: position_velocity_acceleration
    report_statistics: true   # peak_torque, tracking_error_* in metrics.json simulator_events
execution:
  control_period_s: 0.001
  max_duration_s: 30.0
  goal_tolerance_rad: 1.0e-3
  settle_time_s: 5.0
