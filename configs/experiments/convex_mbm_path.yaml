# As convex_mbm.yaml, but the regions are seeded along an RRT-Connect path from start to goal
# (seed_path_planner; a point every 0.2 rad) before the coverage rounds, so that a chain of
# intersecting regions exists more often; the controller still runs with planner none (the path
# only places the regions). Convex-region MPC vs RRT + MPC on three MotionBenchMaker families, the
# first 3 problems of each (interleaved):
#   recede regions experiment configs/experiments/convex_mbm_path.yaml --out out/convex_mbm_path
# Robot: the reference Panda meshes (the MBM problems' starts and goals are free on them); the
# baseline pipeline is convex_mbm_base.yaml with each problem's scene, start and goal.
schema: 1
name: convex_mbm
seed: 1
regions:
  epsilon: 0.05
  delta: 0.05
  margin_rad: 0.02
  max_rounds: 40
  max_faces: 120
  target_coverage: 0.9
  coverage_samples: 300
  time_budget_s: 60.0
  max_regions: 80
  stop_when_connected: true
  interior_margin_rad: 0.01
  seed_path_planner: ompl.RRTConnect
  seed_path_step_rad: 0.2
  seed_path_time_s: 30.0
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
