# A core section value out of its declared range.
extends: ../../configs/default.yaml
online:
  timing_margin: 1.5
