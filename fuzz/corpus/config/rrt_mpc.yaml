# The paper's pipeline on its map 2 (narrow passage): RRT path + MPC tracking. Details below.
extends: maps/map2.yaml
name: rrt_mpc
# Hardikar, Ernest P, Bhikule, "MPC approaches for collision free manipulator arm control"
# (github.com/JoshuaErne/manipulator_mpc, labs/lab4/rrt_mpc.py): RRT finds a joint-space path
# through the map, an MPC tracks it. Map 2 is the one with the repository's saved trajectories and
# Gazebo timings. Here: best_of_k over bidirectional `rrt` scored by `mpc.tracking`, `mpc.tracking`
# control at 1 kHz, kinematic simulator, independent fcl re-check of the executed trajectory. The
# settings live in configs/maps/common.yaml + map2.yaml; the other maps: configs/maps/map{1,3,4}.yaml.
# Results: docs/benchmarks.md.
