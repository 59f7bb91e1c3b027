# Moving-obstacle scenario (a): a box slides into the arm's straight path from `ready` mid-motion
# and stays there. Poses in the robot base frame [m]; waypoint times [s] since the start of
# execution.
schema: 1
frame: base
obstacles:
  - {name: floor, type: box, size: [2.0, 2.0, 0.02], position: [0.0, 0.0, -0.05]}
  - name: slider
    type: box
    size: [0.12, 0.12, 0.12]
    waypoints:
      - {t_s: 0.0, position: [0.85, 0.30, 0.42]}
      - {t_s: 0.8, position: [0.42, 0.30, 0.42]}
