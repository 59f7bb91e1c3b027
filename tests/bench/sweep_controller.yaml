# A pipeline with controllers: rrt (bidirectional) x {mpc.tracking, scurve} on the tiny problems;
# each solved path is executed on the kinematic simulator and the executed trajectory validated.
schema: 1
name: sweep_controller
runs: 1
robot: {urdf: ../../configs/robots/panda/panda.urdf}
problem_sets: [problems]
pipelines:
  - name: rrt_mpc
    planner: rrt
    planner_params: {bidirectional: true}
    controller: [mpc.tracking, scurve]
