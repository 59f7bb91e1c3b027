# A wall between start and goal: the straight segment collides, so `direct` must fail cleanly.
extends: ../../configs/direct_scurve.yaml
scene:
  plugin: scene_file
  params: {file: wall_scene.yaml}
task:
  start: [-1.2, 0.3, 0.0, -1.8, 0.0, 2.1, 0.785]
  goal: [1.2, 0.3, 0.0, -1.8, 0.0, 2.1, 0.785]
