# A sphere model that covers almost nothing: one 1 mm sphere on the hand.
schema: 1
sphere_count: 1
links:
  panda_hand:
    - {center: [0, 0, 0], radius: 0.001}
