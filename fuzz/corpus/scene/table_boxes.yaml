# A table below the robot and two boxes beside it; poses in the robot base frame (panda_link0),
# metres, quaternions [x, y, z, w]. Box sizes are full side lengths.
schema: 1
frame: base
obstacles:
  - {name: table, type: box, size: [1.2, 1.6, 0.05], position: [0.35, 0.0, -0.035], orientation_xyzw: [0, 0, 0, 1]}
  - {name: box_left, type: box, size: [0.2, 0.2, 0.3], position: [0.45, 0.45, 0.14], orientation_xyzw: [0, 0, 0, 1]}
  - {name: post_right, type: cylinder, radius: 0.05, length: 0.6, position: [0.4, -0.5, 0.29], orientation_xyzw: [0, 0, 0, 1]}
