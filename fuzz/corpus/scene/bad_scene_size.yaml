obstacles:
  - {name: b, type: box, size: [1, -1, 1], position: [2, 2, 2]}
