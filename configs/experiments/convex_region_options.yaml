# Region options for `recede regions generate CONFIG --options THIS --out FILE` (the same keys as
# the `regions:` block of convex_maps.yaml / convex_mbm.yaml). See docs/convex_regions.md.
epsilon: 0.05              # certified collision fraction of each region (< epsilon) ...
delta: 0.05                # ... with confidence 1 - delta: ceil(ln(1/delta)/epsilon) = 60 free samples
margin_rad: 0.02           # faces moved this far toward the seed (c-space margin)
max_rounds: 40
max_faces: 120
target_coverage: 0.9       # coverage loop: stop at this covered fraction of free samples ...
coverage_samples: 300
time_budget_s: 60.0        # ... or after this long, or at max_regions
max_regions: 40
stop_when_connected: true  # ... or as soon as the start's region and the goal's are connected
interior_margin_rad: 0.01
# collision: the pipeline config's own (maps: fcl, padding 0); the validator re-checks without padding
