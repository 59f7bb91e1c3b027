# bad input for convex_regions.bad_input.start_in_no_region: one half-space far from map1 start
regions:
  - name: far
    seed: [2, 0, 0, -1.5, 0, 1.5, 0]
    a: [[-1, 0, 0, 0, 0, 0, 0]]
    b: [-1.9]
