# As convex_mbm.yaml with a 5x tighter region certificate (epsilon 0.01): fewer regions that
# contain an obstacle, but smaller ones: up to 120 regions in a 120 s budget. Convex-region MPC vs
# RRT + MPC on three MotionBenchMaker families, the first 3 problems of each (interleaved):
#   recede regions experiment configs/experiments/convex_mbm_eps01.yaml --out out/convex_mbm_eps01
# Robot: the reference Panda meshes (the MBM problems' starts and goals are free on them); the
# baseline pipeline is convex_mbm_base.yaml with each problem's scene, start and goal.
schema: 1
name: convex_mbm
seed: 1
regions:
  epsilon: 0.01
  delta: 0.05
  margin_rad: 0.02
  max_rounds: 40
  max_faces: 120
  target_coverage: 0.9
  coverage_samples: 300
  time_budget_s: 120.0
  max_regions: 120
  stop_when_connected: true
  interior_margin_rad: 0.01
convex: {horizon: 20, recalc_period_s: 0.02, admm_eps: 1.0e-5, max_time_attempts: 2}
baseline: true
problems:
  - {name: bookshelf_small_0001, family: bookshelf_small, config: convex_mbm_base.yaml, mbm: ../../data/mbm/bookshelf_small/bookshelf_small_0001.yaml}
  - {name: box_0001, family: box, config: convex_mbm_base.yaml, mbm: ../../data/mbm/box/box_0001.yaml}
  - {name: cage_0001, family: cage, config: convex_mbm_base.yaml, mbm: ../../data/mbm/cage/cage_0001.yaml}
  - {name: bookshelf_small_0002, family: bookshelf_small, config: convex_mbm_base.yaml, mbm: ../../data/mbm/bookshelf_small/bookshelf_small_0002.yaml}
  - {name: box_0002, family: box, config: convex_mbm_base.yaml, mbm: ../../data/mbm/box/box_0002.yaml}
  - {name: cage_0002, family: cage, config: convex_mbm_base.yaml, mbm: ../../data/mbm/cage/cage_0002.yaml}
  - {name: bookshelf_small_0003, family: bookshelf_small, config: convex_mbm_base.yaml, mbm: ../../data/mbm/bookshelf_small/bookshelf_small_0003.yaml}
  - {name: box_0003, family: box, config: convex_mbm_base.yaml, mbm: ../../data/mbm/box/box_0003.yaml}
  - {name: cage_0003, family: cage, config: convex_mbm_base.yaml, mbm: ../../data/mbm/cage/cage_0003.yaml}
