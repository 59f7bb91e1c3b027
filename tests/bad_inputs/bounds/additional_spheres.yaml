# The straight-line demo validated by fcl (exact), with the spheres backend as an additional
# (approximate) checker: its verdict is recorded in metrics.json and does not decide success.
extends: ../../../configs/direct_scurve.yaml
validation:
  collision: {plugin: fcl}
  additional:
    - {plugin: spheres, params: {model: ../../../configs/robots/panda/spheres.yaml}}
