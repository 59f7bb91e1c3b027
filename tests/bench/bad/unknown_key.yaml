schema: 1
name: bad_unknown_key
robot: {urdf: ../../../configs/robots/panda/panda.urdf}
problem_sets: [../problems]
time_limit: 2
pipelines:
  - {name: a, planner: direct}
