# Paper map 3 (github.com/JoshuaErne/manipulator_mpc; numbers from data/paper_maps/map3.yaml).
# "Single box in front of the robot". Version chosen: the FIRST-COMMIT map3.txt (5728227), equal to
# the first-commit Gazebo world: AABB [0.2,-0.1,0.05]-[0.6,0.1,0.45].
# Not used: HEAD maps/map3.txt (AABB [0,-0.1,0.1]-[0.95,0.1,0.75]) encloses the robot's own base
# column, so every configuration collides (unusable); the HEAD Gazebo world (collision box 0.55 x
# 0.2 x 0.5 at x=0.5) was never the planner's map.
# Start/goal (configs/maps/map3.yaml): labs/lab4/rrt_mpc.py starts[2]/goals[2] at HEAD,
#   start [-pi/2, 0, 0, -pi/1.5, 0, pi/2, pi/4], goal [pi/4, 0.25, 0, -pi/1.5, 0, pi/2, pi/4]
#   (collision-free only against this first-commit box).
# Frame: panda_link0 (robot base at the origin, z up); metres; box size = full side lengths.
schema: 1
frame: base
obstacles:
  - {name: box, type: box, size: [0.4, 0.2, 0.4], position: [0.4, 0.0, 0.25], orientation_xyzw: [0, 0, 0, 1]}
