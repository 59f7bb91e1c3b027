# Convex-region MPC vs RRT + MPC on the paper's maps:
#   recede regions experiment configs/experiments/convex_maps_admm.yaml --out out/convex_maps_admm
# The same experiment with the ADMM QP solver (the baseline of the interior-point default).
# Per problem: regions seeded at start and goal (then coverage seeds) until the two are connected
# (or the budget ends), saved to OUT/<name>/regions.yaml; mpc.convex_regions with planner none;
# then the problem's own config (RRT + MPC, configs/maps/common.yaml) as the baseline.
schema: 1
name: convex_maps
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
  max_regions: 40
  stop_when_connected: true
  interior_margin_rad: 0.01
convex: {horizon: 20, recalc_period_s: 0.02, admm_eps: 1.0e-5, max_time_attempts: 2, qp_solver: admm}
baseline: true
problems:
  - {name: map1, family: maps, config: ../maps/map1.yaml}
  - {name: map2, family: maps, config: ../maps/map2.yaml}
  - {name: map3, family: maps, config: ../maps/map3.yaml}
  - {name: map4, family: maps, config: ../maps/map4.yaml}
