obstacles:
  - {name: wall, type: box, size: [1.0, 0.05, 1.0], position: [0.6, 0.0, 0.5], orientation_xyzw: [0, 0, 0, 1]}
