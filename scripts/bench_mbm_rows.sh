#!/usr/bin/env bash
# The six MotionBenchMaker planning rows of docs/benchmarks.md: rrt, ompl.RRTConnect and
# ompl.BITstar, each with the spheres and the fcl backend, on the 90 problems of data/mbm x 10
# runs, 10 s, seed 1, validated on the reference meshes (data/panda_reference) at 0.005 rad.
# Each row writes OUT/<row>/{runs.csv,summary.csv,summary.json}; the ALL lines are printed last.
# Usage: scripts/bench_mbm_rows.sh [OUT] [ROW...]   (rows: rrt_spheres rrt_fcl rrtconnect_spheres
# rrtconnect_fcl bitstar_spheres bitstar_fcl; default all). Needs a build (scripts/build.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
recede="${BUILD_DIR:-$root/build}/bin/recede"
data="$root/data"
out="${1:-$root/out/mbm_rows}"
shift || true
rows=("$@")
[ ${#rows[@]} -eq 0 ] && rows=(rrt_spheres rrt_fcl rrtconnect_spheres rrtconnect_fcl bitstar_spheres bitstar_fcl)
spheres=(--collision spheres --collision-params
         "{model: $root/collision/spheres/models/panda_reference_spheres_tight.yaml}")
fcl=(--collision fcl)
rrt="{bidirectional: true, step_size_rad: 0.6, final_check_resolution_rad: 0.005}"
rrtc="{final_check_resolution_rad: 0.005}"
bit="{stop_on_each_solution_improvement: true, lazy_search_factor: 8, final_check_resolution_rad: 0.005, endpoint_sample_fraction: 0.85, endpoint_sample_sigma_rad: 0.6, samples_per_batch: 1000}"
for row in "${rows[@]}"; do
  case "$row" in
    rrt_spheres) args=(--planner rrt --planner-params "$rrt" "${spheres[@]}") ;;
    rrt_fcl) args=(--planner rrt --planner-params "$rrt" "${fcl[@]}") ;;
    rrtconnect_spheres) args=(--planner ompl.RRTConnect --planner-params "$rrtc" "${spheres[@]}") ;;
    rrtconnect_fcl) args=(--planner ompl.RRTConnect --planner-params "$rrtc" "${fcl[@]}") ;;
    bitstar_spheres) args=(--planner ompl.BITstar --planner-params "$bit" "${spheres[@]}") ;;
    bitstar_fcl) args=(--planner ompl.BITstar --planner-params "$bit" "${fcl[@]}") ;;
    *) echo "bench_mbm_rows.sh: unknown row '$row'" >&2; exit 2 ;;
  esac
  echo "== $row"
  "$recede" bench "$data/mbm" "${args[@]}" --runs 10 --time-limit 10 --seed 1 \
    --robot-urdf "$data/panda_reference/panda.urdf" --package-path "$data/panda_reference" \
    --out "$out/$row" | tail -1
done
printf '%-20s %s\n' row "$(head -1 "$out/${rows[0]}/summary.csv")"
for row in "${rows[@]}"; do
  printf '%-20s %s\n' "$row" "$(grep '^ALL,' "$out/$row/summary.csv")"
done
