family: box
index: 1
robot: panda
frame: world
joint_names: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
start: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
goal: [0.4, 1.0, 0.2, -0.9, -0.4, 2.6, -0.2]
obstacles:
  - {type: box, name: "base", position: [0.5, 0.1, -0.4], orientation_xyzw: [0, 0, 0], size: [0.7, 0.7, 0.04]}
