# bad input for convex_regions.bad_input.wrong_dimension: a 2-D region for the 7-joint Panda
regions:
  - name: a
    seed: [0, 0]
    a: [[1, 0]]
    b: [1]
