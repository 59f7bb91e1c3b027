schema: 1
name: bad_param
robot: {urdf: ../../../configs/robots/panda/panda.urdf}
problem_sets: [../problems]
pipelines:
  - {name: a, planner: rrt, planner_params: {bidirectionl: true}}
