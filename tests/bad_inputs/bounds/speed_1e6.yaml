# A box moving at 1e6 m/s: refused, obstacle speeds are at most 100 m/s.
obstacles:
  - {name: bullet, type: box, size: [0.1, 0.1, 0.1], position: [0.5, 0.5, 0.5], velocity_m_s: [1.0e6, 0, 0]}
