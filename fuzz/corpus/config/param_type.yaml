extends: ../../configs/default.yaml
controller:
  params:
    time_scale: fast
