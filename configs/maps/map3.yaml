# RRT + MPC on the paper's map 3 (first-commit box in front of the robot; scene file comments give
# the map version and the start/goal source). Pipeline: common.yaml.
extends: common.yaml
name: map3
scene: {plugin: scene_file, params: {file: ../scenes/map3.yaml}}
task:
  start: [-1.5708, 0.0, 0.0, -2.0944, 0.0, 1.5708, 0.7854]  # rrt_mpc.py starts[2] (HEAD)
  goal: [0.7854, 0.25, 0.0, -2.0944, 0.0, 1.5708, 0.7854]   # rrt_mpc.py goals[2] (HEAD)
