# Moving-obstacle scenario (b): a box crosses the arm's path back and forth (period 3 s): it moves
# from beside the workspace (x = 0.9 m) into the region the hand sweeps from `ready` to the goal
# (x = 0.3 m, y = 0.3 m) and back, without reaching the start or the goal pose. Base frame [m],
# times [s].
schema: 1
frame: base
obstacles:
  - {name: floor, type: box, size: [2.0, 2.0, 0.02], position: [0.0, 0.0, -0.05]}
  - name: crosser
    type: box
    size: [0.15, 0.15, 0.15]
    cyclic: true
    waypoints:
      - {t_s: 0.0, position: [0.90, 0.30, 0.42]}
      - {t_s: 1.5, position: [0.30, 0.30, 0.42]}
      - {t_s: 3.0, position: [0.90, 0.30, 0.42]}
