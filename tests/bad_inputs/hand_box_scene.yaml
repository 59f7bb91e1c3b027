obstacles:
  - {name: at_hand, type: box, size: [0.1, 0.1, 0.1], position: [0.307, 0.0, 0.59], orientation_xyzw: [0, 0, 0, 1]}
