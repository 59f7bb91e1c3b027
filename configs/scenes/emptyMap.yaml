# Paper map "emptyMap" (github.com/JoshuaErne/manipulator_mpc maps/emptyMap.txt; from
# data/paper_maps/emptyMap.yaml): no obstacles (the paper's obstacle-free MPC convergence
# tests). Its 'boundary' line (millimetres, ignored by the source's loader) is not carried over.
# Frame: panda_link0; metres.
schema: 1
frame: base
obstacles: []
