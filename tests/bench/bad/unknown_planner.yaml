schema: 1
name: bad_unknown_planner
robot: {urdf: ../../../configs/robots/panda/panda.urdf}
problem_sets: [../problems]
pipelines:
  - {name: a, planner: rrrt}
