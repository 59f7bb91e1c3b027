# SDK test: the example out-of-tree collision backend `aabb` (conservative boxes) as the
# planner's checker, with the independent fcl validation of the executed trajectory.
schema: 1
name: sdk_aabb_free
seed: 3

robot:
  urdf: ../../configs/robots/panda/panda.urdf
  limits: ../../configs/robots/panda/limits.yaml
  srdf: ../../configs/robots/panda/panda.srdf

scene:
  obstacles:
    - {name: box, type: box, size: [0.2, 0.2, 0.2], position: [0.6, -0.5, 0.1]}

task:
  start: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
  goal: [0.6, -0.3, 0.2, -2.2, 0.1, 1.9, 0.6]

# Self-collision boxes of the Panda overlap at most poses (the AABBs are very conservative), so
# this run checks obstacles only with aabb; the fcl validation still checks self-collision.
collision: {plugin: aabb, params: {padding_m: 0.01, self_collision: false}}
planner: {plugin: waypoints, time_limit_s: 5.0}
controller: {plugin: scurve}
simulator: {plugin: kinematic}

validation:
  collision: {plugin: fcl}
