# Paper map 2 (github.com/JoshuaErne/manipulator_mpc; numbers from data/paper_maps/map2.yaml).
# "Narrow passageway": two thin vertical walls at y = +/-0.2 m (gap ~0.39 m). Version chosen: the
# PLANNER map maps/map2.txt (unchanged in all commits). Not used: the Gazebo world (x centre 0.38
# instead of 0.435, x size 0.50 instead of 0.51). The walls reach z = -0.25 below the base plane, as
# in the source; there is no floor in the paper's maps (the repo checker's z < 0 test is not modelled).
# Start/goal (configs/maps/map2.yaml): labs/lab4/rrt_mpc.py starts[1]/goals[1],
#   start [0, 0.4, 0, -2.5, 0, 2.7, 0.707], goal [1.9, 1.57, -1.57, -1.57, 1.57, 1.57, 0.707];
#   the straight joint-space line collides, so the planner has to go around.
# Frame: panda_link0 (robot base at the origin, z up); metres; box size = full side lengths.
schema: 1
frame: base
obstacles:
  - {name: wall_left, type: box, size: [0.51, 0.0067, 0.9], position: [0.435, 0.2, 0.2], orientation_xyzw: [0, 0, 0, 1]}
  - {name: wall_right, type: box, size: [0.51, 0.0067, 0.9], position: [0.435, -0.2, 0.2], orientation_xyzw: [0, 0, 0, 1]}
