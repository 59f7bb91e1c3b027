# Moving-obstacle scenario (c): a time-stamped point-cloud stream
# (configs/experiments/dynamic_octomap.yaml).
# Each frame is inserted into one OctoMap octree with free-space ray casting from the sensor
# origin when its time comes (t_s: simulated seconds since the start of execution).
frames:
  - {t_s: 0.0, file: frame_000.xyz}
  - {t_s: 0.25, file: frame_001.xyz}
  - {t_s: 1.0, file: frame_002.xyz}
