schema: 1
name: bad_empty_set
robot: {urdf: ../../../configs/robots/panda/panda.urdf}
problem_sets:
  - ../problems
  - ../empty
pipelines:
  - {name: a, planner: direct}
