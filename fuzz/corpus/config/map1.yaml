# RRT + MPC on the paper's map 1 (single box in front of the robot; scene file comments give the
# map version and the start/goal source). Pipeline: common.yaml.
extends: common.yaml
name: map1
scene: {plugin: scene_file, params: {file: ../scenes/map1.yaml}}
task:
  start: [-0.7854, 0.0, 0.0, -1.5708, 0.0, 1.5708, 0.7854]   # rrt_mpc.py starts[0]
  # rrt_mpc.py goals[0] = [pi/4, pi/5, 0, -pi/3, 0, pi/2, pi/4] puts panda_link4 inside the box
  # (fcl, both on the project's primitive Panda and on the reference meshes; the repo's own checker
  # flags it too). Closest collision-free goal found by one-joint offsets of 0.02 rad steps:
  # joint 1 + 0.28 rad (the next best, joint 2 - 0.54 rad, changes the pose more).
  goal: [1.0654, 0.6283, 0.0, -1.0472, 0.0, 1.5708, 0.7854]
