# A tiny problem in the MotionBenchMaker format (see data/mbm/README.md) for the bench test:
# the ready pose to a goal on the other side of the base, a box behind the robot.
family: tiny_box
index: 1
robot: panda
frame: world
joint_names: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
start: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
goal: [1.2, -0.4, 0.0, -2.0, 0.0, 1.8, 0.785]
gripper_finger_joints: [0.065, 0.065]
obstacles:
  - {type: box, name: "back", position: [-0.6, 0.0, 0.3], orientation_xyzw: [0.0, 0.0, 0.0, 1.0], size: [0.1, 0.8, 0.6]}
