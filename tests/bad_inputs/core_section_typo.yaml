# A core section key misspelt: the error names this file, the line and the closest key.
extends: ../../configs/default.yaml
execution:
  control_period_s: 0.001
  max_duraton_s: 30.0
