# A box 1e5 m away: refused, positions are within +-1e4 m.
obstacles:
  - {name: far, type: box, size: [1, 1, 1], position: [1.0e5, 0, 0]}
