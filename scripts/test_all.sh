#!/usr/bin/env bash
# Fresh Debian 12 -> packages, build, the default pipeline, and every test (ctest, 2 jobs).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
start=$(date +%s)
bash "$root/scripts/run_default.sh"
built=$(date +%s)
ctest --test-dir "$build" -j "${JOBS:-2}" --output-on-failure --timeout 600
echo "recede: build+default run $((built - start)) s, tests $(( $(date +%s) - built )) s"
