schema: 1
name: direct_scurve
seed: 1
robot:
  urdf: ../../../configs/robots/panda/panda.urdf
  limf_collision: true
"   self_padding: false
    use_meshes:# recede's default pipeline: the paper's RRT + MPC on its map 1. Best of 4 bidirectional RRT paths
# (scored by the MPC's path cost), tracked by the jerk-model MPC at 1 kHz in the kinematic
# simulatoi/2, pi/4] puts panda_link4 inml); this one keeps >= 1 # The paper's pipeline xf_collision: true
      self_padding:link_padding_m: {}
    max_step_m: 0
    narrow_phase: gjk
    occupancy\_threshold: 5.5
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
