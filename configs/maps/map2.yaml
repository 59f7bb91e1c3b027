# RRT + MPC on the paper's map 2 (narrow passageway between two walls; scene file comments give
# the map version and the start/goal source). Pipeline: common.yaml.
extends: common.yaml
name: map2
scene: {plugin: scene_file, params: {file: ../scenes/map2.yaml}}
task:
  start: [0.0, 0.4, 0.0, -2.5, 0.0, 2.7, 0.707]       # rrt_mpc.py starts[1]
  goal: [1.9, 1.57, -1.57, -1.57, 1.57, 1.57, 0.707]  # rrt_mpc.py goals[1]
