# Scenario (d), moving obstacles, for comparison: dynamic_random.yaml with moving_replan: false
# (replans only at rest). 100 seeded random scenarios, 1-3 boxes moving back and forth (cyclic
# straight-line motion between two random points of the region at a random speed) around the
# paper's maps; each run is the map's pipeline with each top-level section of `pipeline:`
# replacing the map's.
#   recede experiment dynamic configs/experiments/dynamic_random_rest.yaml --out /tmp/random_rest
# writes runs.csv, summary.json and run_NNN/ (metrics.json incl. "online", events.csv).
schema: 1
name: dynamic_random_rest
seed: 10
experiment:
  runs: 100
  # map 1 as in configs/default.yaml (goal 1 cm clear of the box: maps/map1.yaml's touches it)
  maps: [../default.yaml, ../maps/map2.yaml, ../maps/map3.yaml, ../maps/map4.yaml]
  boxes: [1, 3]
  box_size_m: [0.08, 0.15]
  speed_m_s: [0.1, 0.3]
  region_min_m: [0.1, -0.7, 0.05]
  region_max_m: [0.8, 0.7, 0.9]
  start_goal_clearance_m: 0.05    # boxes that would touch the arm parked at start/goal are redrawn
pipeline:
  collision: {plugin: fcl, params: {padding_m: 0.003}}   # > MPC tracking deviation; maps allow it
  planner:
    plugin: rrt
    time_limit_s: 5.0
    params: {bidirectional: true, step_size_rad: 0.3, resolution_rad: 0.005,
             final_check_resolution_rad: 0.005}
  # moving_replan_budget_s 0.4 s < look-ahead 1.0 s: a replan from the moving state can hand over
  # while the arm still moves (continue 0.4 s, then brake before the contact predicted up to 1 s
  # ahead); an at-rest replan keeps 1.0 s (map 2's narrow passage needs it). Chosen from four
  # (d) variants, docs/online.md.
  online: {lookahead_s: 1.0, check_period_s: 0.01, replan_budget_s: 1.0, retry_period_s: 0.1,
           safety_margin_m: 0.02, stop_policy: brake, moving_replan: false,
           moving_replan_budget_s: 0.4}
  execution: {max_duration_s: 30.0}
