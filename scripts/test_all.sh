#!/usr/bin/env bash
# Fresh Debian 12 -> packages, build, the default pipeline, and every test (ctest, 2 jobs); then the
# unit and bad-input tests under ASan + UBSan (scripts/sanitize.sh, build-sanitize/) and each
# reader's fuzz target for a bounded time (scripts/fuzz.sh, build-fuzz/). Stages: docs/testing.md.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
start=$(date +%s)
bash "$root/scripts/run_default.sh"
built=$(date +%s)
ctest --test-dir "$build" -j "${JOBS:-2}" --output-on-failure --timeout 600
tested=$(date +%s)
bash "$root/scripts/sanitize.sh"
sanitized=$(date +%s)
bash "$root/scripts/fuzz.sh"
echo "recede: build+default run $((built - start)) s, tests $((tested - built)) s," \
  "sanitizer stage $((sanitized - tested)) s, fuzz stage $(( $(date +%s) - sanitized )) s"
