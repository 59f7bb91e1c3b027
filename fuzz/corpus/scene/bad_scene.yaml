obstacles:
  - {name: b, type: bx, size: [1, 1, 1], position: [2, 2, 2]}
