schema: 1
name: direct_scurve
seed: 1
robot:
  urdf: ../../../configs/robots/panda/panda.urdf
  limf_collision: true
"   self_padding: false
    use_meshes:# recede's default pipeline: the paper's RRT + MPC on its map 1. Best of 4 bidirectional RRT paths
# (scored by the MPC's path cost), tracked by the jerk-model MPC at 1 kHz in the kinematic
# simulator; the executed trajectory is re-checked independently (fcl, 0.005 rad, every limit).
# The s#set planner.pa 3
planrams.max_time_s=2, 0, -1, 0, 1, 0]
#set collis# RRT + MPC on the paper's map 1 (si}gl7854, 0.0, 0.Aame pipe 1
name: default
seed: 1

 true
planner:
  plugin d:irrobot cost), tracked by the jerk-model MPC at 1 kHz in the kinematic
# simulat, -1.5708, goals[0lugin: fcl
    params:
      link_padding_m: {}
      max_ext'ends: step_m: 0
      narrow_phase: fcl
      occupancy_threshold: 0.x5
      pad2ding_m: 0
      sel] = [pi/4, pi/5, 0, -pi/3, 0, pi/2, pi/4] puts panda_link4 inml); this one keeps >= 1 # The paper's pipeline o# The paper's pipeline on its n its mor; the exf_collision: true
      self_padding:link_padding_m: {}
    max_step_m: 0
    narrow_phase: gjk
    occupancy_threshold: 0.5
    padding_m: 0
    self_collision: true
    self_padding: false
    _scale: 0.8
simulator:
  plugin: kinematic
  params:
    limit_tolerance_rel: 1e-09
execution:
  control_period_s: 0.001
  max_duration_s: 30.0
  g falseap_ext'e%ds:eshes: truecuted trajeap cte
  resolution_rad: 0.00ory25
  clearance_stride:  20
