# A tiny problem in the MotionBenchMaker format for the bench test: a pole (cylinder along local z)
# between start and goal, and a tilted box; goal joint 3 lies exactly ON the Franka limit 2.8973.
family: tiny_pole
index: 1
robot: panda
frame: world
joint_names: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
start: [-0.8, 0.2, 0.0, -1.8, 0.0, 2.0, 0.785]
goal: [0.8, 0.2, 2.8973, -1.8, 0.0, 2.0, 0.785]
gripper_finger_joints: [0.065, 0.065]
obstacles:
  - {type: cylinder, name: "pole", position: [0.5, 0.0, 0.15], orientation_xyzw: [0.0, 0.0, 0.0, 1.0], radius: 0.03, length: 0.3}
  - {type: box, name: "tilted", position: [0.0, 0.0, -0.2], orientation_xyzw: [0.0, 0.0, 0.3826834, 0.9238795], size: [0.3, 0.3, 0.1]}
