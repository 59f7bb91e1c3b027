# RRT + MPC on the paper's map 4 (plate above the workspace; scene file comments give the map
# version and the start/goal source). Pipeline: common.yaml.
extends: common.yaml
name: map4
scene: {plugin: scene_file, params: {file: ../scenes/map4.yaml}}
task:
  # rrt_mpc.py starts[3] = [0, -1, 0, -2, 0, 1.57, 0] is free on the reference meshes but the
  # project's conservative primitive Panda reports panda_link5 vs panda_link7 self-collision there.
  # Closest start free for it by one-joint offsets of 0.02 rad steps: joint 7 + 0.54 rad (the only
  # single-joint fix within 0.8 rad).
  start: [0.0, -1.0, 0.0, -2.0, 0.0, 1.57, 0.54]
  goal: [1.4, 1.57, -1.57, -2.0, 1.57, 1.57, 0.707]      # rrt_mpc.py goals[3] (HEAD)
