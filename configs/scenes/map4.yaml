# Paper map 4 (github.com/JoshuaErne/manipulator_mpc; numbers from data/paper_maps/map4.yaml).
# "Horizontal plate above the workspace". Version chosen: the PLANNER map maps/map4.txt (its one
# active line, unchanged in all commits): AABB [0.4,-0.3,0.65]-[0.8,0.3,0.75].
# Not used: the '#block' lines (commented out in the source, ignored by its loader) and the Gazebo
# world's second low box obs2 (Gazebo only; the planner never saw it) and its narrower plate
# (x size 0.2; contained in the planner plate).
# Start/goal (configs/maps/map4.yaml): labs/lab4/rrt_mpc.py starts[3]/goals[3] at HEAD,
#   start [0, -1, 0, -2, 0, 1.57, 0], goal [1.4, 1.57, -1.57, -2, 1.57, 1.57, 0.707], both used as
#   given (the start is free of self-collision on recede's primitive Panda, link5 vs link7
#   included; see configs/robots/panda/README.md, self-collision).
# Frame: panda_link0 (robot base at the origin, z up); metres; box size = full side lengths.
schema: 1
frame: base
obstacles:
  - {name: plate, type: box, size: [0.4, 0.6, 0.1], position: [0.6, 0.0, 0.7], orientation_xyzw: [0, 0, 0, 1]}
