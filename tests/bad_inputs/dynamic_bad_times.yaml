# Bad input (moving obstacles): waypoint time stamps that do not increase.
schema: 1
obstacles:
  - name: slider
    type: box
    size: [0.1, 0.1, 0.1]
    waypoints:
      - {t_s: 0.0, position: [0.8, 0.3, 0.4]}
      - {t_s: 1.0, position: [0.5, 0.3, 0.4]}
      - {t_s: 0.5, position: [0.4, 0.3, 0.4]}
