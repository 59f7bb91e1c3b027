# RRT + MPC on the paper's map 4 (plate above the workspace; scene file comments give the map
# version and the start/goal source). Pipeline: common.yaml.
extends: common.yaml
name: map4
scene: {plugin: scene_file, params: {file: ../scenes/map4.yaml}}
task:
  # rrt_mpc.py starts[3] (HEAD), as given: free on the project Panda (the slab fit of links 5 and
  # 7 keeps panda_link5 and panda_link7 apart here).
  start: [0.0, -1.0, 0.0, -2.0, 0.0, 1.57, 0.0]
  goal: [1.4, 1.57, -1.57, -2.0, 1.57, 1.57, 0.707]      # rrt_mpc.py goals[3] (HEAD)
