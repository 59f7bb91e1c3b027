# The default task with the scene from a point cloud instead of primitives: the
# pointcloud_octomap scene plugin ray-casts octomap_table.xyz (a table top and a box) from a
# sensor 1.2 m above the table into a 2 cm OctoMap octree (written under the run's output folder),
# and the fcl backend checks the Panda against that octree. Any planner/controller combines.
#   recede run configs/scenes/octomap_pointcloud.yaml --out out/octomap
#   recede validate-trajectory configs/scenes/octomap_pointcloud.yaml out/octomap/trajectory.csv
schema: 1
name: octomap_pointcloud
seed: 1
robot:
  urdf: ../robots/panda/panda.urdf
  limits: ../robots/panda/limits.yaml
  srdf: ../robots/panda/panda.srdf
scene:
  plugin: pointcloud_octomap
  params:
    cloud: octomap_table.xyz
    resolution_m: 0.02
    sensor_origin: [0.3, 0.0, 1.2]
task:
  start: ready
  goal: [-0.6, 0.4, 0.2, -1.9, 0.1, 2.3, 0.785]
collision: {plugin: fcl, params: {padding_m: 0.0, occupancy_threshold: 0.5}}
planner: {plugin: direct, time_limit_s: 5.0, params: {resolution_rad: 0.005}}
controller: {plugin: scurve, params: {time_scale: 0.8}}
simulator: {plugin: kinematic}
execution:
  control_period_s: 0.001
  max_duration_s: 30.0
  goal_tolerance_rad: 1.0e-3
validation:
  collision: {plugin: fcl}
  resolution_rad: 0.005
  clearance_stride: 20
