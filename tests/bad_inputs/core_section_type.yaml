# A core section value of the wrong type.
extends: ../../configs/default.yaml
validation:
  clearance_stride: often
