# The start pose puts the hand inside a box placed at it.
extends: ../../configs/direct_scurve.yaml
scene:
  plugin: scene_file
  params: {file: hand_box_scene.yaml}
