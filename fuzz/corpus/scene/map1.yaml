# Paper map 1 (Hardikar, Ernest P, Bhikule, "MPC approaches for collision free manipulator arm
# control", github.com/JoshuaErne/manipulator_mpc; numbers from data/paper_maps/map1.yaml).
# "Single box in front of the robot". Version chosen: the PLANNER map maps/map1.txt at HEAD 4f5f96f
# (what lib/rrt.py checked against): AABB [0.2,-0.125,0.375]-[0.7,0.125,0.625].
# Not used: the first-commit map1.txt (zmin > zmax, degenerate = no obstacle) and the Gazebo
# world (x size 0.25 instead of 0.5; the planner box contains it, so planning against it is safe).
# Start/goal (configs/maps/map1.yaml): labs/lab4/rrt_mpc.py starts[0]/goals[0],
#   start [-pi/4, 0, 0, -pi/2, 0, pi/2, pi/4], goal [pi/4, pi/5, 0, -pi/3, 0, pi/2, pi/4].
#   The repo's own checker (0.1 m inflation) flags both. recede's fcl finds the start free but the
#   goal in collision (panda_link4 in the box, on the primitive and on the mesh Panda), so the
#   pipeline uses the closest free goal, joint 1 + 0.28 rad (see configs/maps/map1.yaml).
# Frame: panda_link0 (robot base at the origin, z up); metres; box size = full side lengths.
schema: 1
frame: base
obstacles:
  - {name: box, type: box, size: [0.5, 0.25, 0.25], position: [0.45, 0.0, 0.5], orientation_xyzw: [0, 0, 0, 1]}
