# recede: Franka Emika Panda joint limits, in the order panda_joint1..7.
# Source: Franka Control Interface documentation, robot and interface specifications (current
# limits): position q_min/q_max, velocity qd_max, acceleration qdd_max, jerk qddd_max, torque tau_max,
# torque rate dtau_max (1000 N*m/s). The same position/velocity/torque numbers are in panda.urdf
# (<limit>); scripts/panda/check_urdf.py checks that the two agree.
schema: 1
units: {position: rad, velocity: rad/s, acceleration: rad/s^2, jerk: rad/s^3, torque: N*m, torque_rate: N*m/s}
joints:
  panda_joint1: {lower: -2.8973, upper: 2.8973, velocity: 2.175, acceleration: 15.0, jerk: 7500.0, torque: 87.0, torque_rate: 1000.0}
  panda_joint2: {lower: -1.7628, upper: 1.7628, velocity: 2.175, acceleration: 7.5, jerk: 3750.0, torque: 87.0, torque_rate: 1000.0}
  panda_joint3: {lower: -2.8973, upper: 2.8973, velocity: 2.175, acceleration: 10.0, jerk: 5000.0, torque: 87.0, torque_rate: 1000.0}
  panda_joint4: {lower: -3.0718, upper: -0.0698, velocity: 2.175, acceleration: 12.5, jerk: 6250.0, torque: 87.0, torque_rate: 1000.0}
  panda_joint5: {lower: -2.8973, upper: 2.8973, velocity: 2.61, acceleration: 15.0, jerk: 7500.0, torque: 12.0, torque_rate: 1000.0}
  panda_joint6: {lower: -0.0175, upper: 3.7525, velocity: 2.61, acceleration: 20.0, jerk: 10000.0, torque: 12.0, torque_rate: 1000.0}
  panda_joint7: {lower: -2.8973, upper: 2.8973, velocity: 2.61, acceleration: 20.0, jerk: 10000.0, torque: 12.0, torque_rate: 1000.0}
