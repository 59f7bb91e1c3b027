# A box along waypoints 1 m apart in 0.1 ms (1e4 m/s): refused, obstacle speeds are at most 100 m/s.
obstacles:
  - name: fast
    type: box
    size: [0.1, 0.1, 0.1]
    waypoints:
      - {t_s: 0.0, position: [0.5, 0.5, 0.5]}
      - {t_s: 0.0001, position: [1.5, 0.5, 0.5]}
