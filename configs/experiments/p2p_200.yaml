# The paper's point-to-point experiment: 200 start/goal pairs drawn uniformly and
# independently per joint within the Panda's position limits (seeded), both at rest; the
# mpc.point_to_point controller drives the kinematic simulator from each start to its goal by
# T_F (auto: the smallest feasible final time its search finds).
#   recede experiment p2p configs/experiments/p2p_200.yaml --out out/p2p_200
# A pair converges when, at T_F, |q - q_goal|inf <= 1e-3 rad, |qd| <= 1e-3 rad/s, |qdd| <= 1e-2
# rad/s^2, with no limit violation (relative 1e-9) at any 1 kHz sample. CI runs 20 pairs.
schema: 1
name: p2p_200
seed: 200

robot:
  urdf: ../robots/panda/panda.urdf
  limits: ../robots/panda/limits.yaml

experiment:
  pairs: 200
  control_period_s: 0.001
  max_duration_s: 60.0
  tolerance: {position_rad: 1.0e-3, velocity_rad_s: 1.0e-3, acceleration_rad_s2: 1.0e-2}

controller:
  plugin: mpc.point_to_point
  params:
    horizon: 20
    final_time_s: 0.0          # auto
    recalc_period_s: 0.01
    q_weight: [1.0, 1.0, 1.0]  # per joint: q, qd, qdd
    r_weight: [1.0e-6]
    solver: structured

simulator: {plugin: kinematic}
