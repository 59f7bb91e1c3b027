obstacles:
  - {name: wall, type: box, size: [0.8, 0.05, 1.2], position: [0.75, 0.0, 0.5], orientation_xyzw: [0, 0, 0, 1]}
