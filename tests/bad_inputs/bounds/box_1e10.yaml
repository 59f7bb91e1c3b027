# A box of 1e10 m sides (FCL asserts on it): refused, obstacle sizes are at most 1e3 m.
obstacles:
  - {name: huge, type: box, size: [1.0e10, 1.0e10, 1.0e10], position: [0, 0, -5.0e9]}
