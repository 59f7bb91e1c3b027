schema: 1
joints:
  panda_joint1: {lower: -2.8973, upper: 2.8973, velocity: 2.175, acceleration: 15.0, jerk: 7500.0}
  panda_joint2: {lower: -1.7628, upper: 1.7628, velocity: 2.175, acceleration: 7.5, jerk: 3750.0}
  panda_joint3: {lower: -2.8973, upper: 2.8973, velocity: 2.175, acceleration: 10.0, jerk: 5000.0}
  panda_joint4: {lower: -3.0718, upper: -0.0698, velocity: 2.175, acceleration: 12.5, jerk: 6250.0}
  panda_joint5: {lower: -2.8973, upper: 2.8973, velocity: 2.61, acceleration: 15.0, jerk: 7500.0}
  panda_joint6: {lower: -0.0175, upper: 3.7525, velocity: 2.61, acceleration: 20.0, jerk: 10000.0}
