#!/usr/bin/env bash
# Fresh Debian 12 -> packages, build, and the default pipeline (results in ./out/default).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build}"
bash "$root/scripts/build.sh"
"$build/bin/recede" run "$root/configs/default.yaml" --out "${OUT_DIR:-$root/out/default}"
