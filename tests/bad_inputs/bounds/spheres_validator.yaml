# The straight-line demo through a wall, validated by an approximate backend with a tiny sphere
# model: refused (the validator must be an exact backend), so the run can never count as a success.
extends: ../../../configs/direct_scurve.yaml
scene: {plugin: scene_file, params: {file: ../wall_scene.yaml}}
collision: {plugin: fcl, params: {self_collision: false}}
validation:
  collision: {plugin: spheres, params: {model: tiny_spheres.yaml, self_collision: false}}
