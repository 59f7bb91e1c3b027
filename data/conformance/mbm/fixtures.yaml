# Two MotionBenchMaker problems read in place from data/mbm (paths relative to this file).
reference:
  - {file: ../../mbm/box/box_0001.yaml, obstacles: 7}
  - {file: ../../mbm/kitchen/kitchen_0001.yaml, obstacles: 5, notes: "meshes"}
malformed:
  - {file: malformed/syntax.yaml}
  - {file: malformed/unknown_type.yaml}
  - {file: malformed/bad_quaternion.yaml}
  - {file: malformed/wrong_joint_count.yaml}
