#!/usr/bin/env bash
# The fuzz stage: builds the libFuzzer targets (fuzz/, clang, ASan + UBSan; RECEDE_FUZZ=ON) in
# FUZZ_BUILD_DIR (default ./build-fuzz) and runs each for FUZZ_SECONDS (default 30) over a copy of
# its seed corpus in the build folder, FUZZ_JOBS (default 2) targets at a time, with libFuzzer's
# seed FUZZ_SEED (default 1) so that a CI run mutates the same way every time. Prints one summary
# line per target; fails on any finding (crash, sanitizer report, uncaught exception, leak,
# timeout, out of memory). Usage: scripts/fuzz.sh [TARGET...] (default: the CI list below).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${FUZZ_SECONDS:-30}"
parallel="${FUZZ_JOBS:-2}"
start=$(date +%s)

# The targets CI runs: every reader's.
CI_TARGETS=(config config_roundtrip urdf srdf scene mbm octree pointcloud trajectory)
# Built but kept out of CI until their reader is fixed: target -> its reproducers (fuzz/findings/).
declare -A PENDING=()
declare -A DICT=([config]=yaml [config_roundtrip]=yaml [scene]=yaml [mbm]=yaml [urdf]=xml [srdf]=xml [octree]=octree
                 [pointcloud]=ply [trajectory]=csv)
declare -A CORPUS=([config_roundtrip]=config)  # seed folders shared between targets

if (($#)); then targets=("$@"); else targets=("${CI_TARGETS[@]}"); fi

# clang 16: clang 14 (Debian's default) cannot compile lambdas that capture structured bindings.
cc="${FUZZ_CC:-clang-16}" cxx="${FUZZ_CXX:-clang++-16}"
command -v "$cxx" >/dev/null || { echo "recede fuzz: $cxx missing (scripts/install_deps.sh)"; exit 1; }
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
mkdir -p "$build"
# A cache made with another compiler cannot be reconfigured in place.
if [ -f "$build/CMakeCache.txt" ] && ! grep -q "^CMAKE_CXX_COMPILER:[A-Z]*=.*$cxx\$" "$build/CMakeCache.txt"; then
  rm -rf "$build/CMakeCache.txt" "$build/CMakeFiles"
fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELEASE=-O1 -g1 -DNDEBUG" \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" -DRECEDE_FUZZ=ON "${launcher[@]}" \
  >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "${JOBS:-2}" --target recede_fuzzers
built=$(date +%s)
times >"$build/times.txt"  # children's user and system CPU time: wall vs CPU shows contention
build_cpu=$(tail -1 "$build/times.txt")

export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0"
export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-$(command -v llvm-symbolizer-16 || true)}"

# run_target NAME: fuzzes NAME in $build/fuzz-run/NAME (corpus copy, artifacts, log); writes its
# summary line to summary.txt there; exit status 0 when nothing was found.
run_target() {
  local t="$1" work="$build/fuzz-run/$1"
  rm -rf "$work" && mkdir -p "$work/corpus" "$work/artifacts"
  cp "$root/fuzz/corpus/${CORPUS[$t]:-$t}/"* "$work/corpus/"
  local seeds; seeds=$(ls "$work/corpus" | wc -l)
  local args=(-seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536
              -print_final_stats=1 -artifact_prefix="$work/artifacts/")
  [ -n "${DICT[$t]:-}" ] && args+=(-dict="$root/fuzz/dict/${DICT[$t]}.dict")
  local rc=0
  "$build/fuzz/${t}_fuzz" "${args[@]}" "$work/corpus" >"$work/log" 2>&1 || rc=$?
  local execs; execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  local line
  if ((rc == 0)); then
    line="fuzz $t: ok, ${execs:-?} executions in ${seconds} s, corpus $seeds -> $(ls "$work/corpus" | wc -l) inputs"
  else
    local what; what=$(grep -a -m1 -oE 'emitted YAML [a-z -]+|ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer): [a-z-]+|runtime error: .*|ERROR: libFuzzer: [a-z -]+|deadly signal|timeout after [0-9]+ seconds|out-of-memory.*|terminate called.*' "$work/log" | head -1 | cut -c1-120 || true)
    [[ "$what" == terminate* ]] && what="uncaught $(grep -a -m1 -oE "instance of '[^']+'" "$work/log" || true): $(grep -a -m1 -oE 'what\(\): .*' "$work/log" | cut -c9-120 || true)"
    local where; where=$(grep -a -m1 -oE ' in recede::[^(]*' "$work/log" | cut -c5-100 || true)
    line="fuzz $t: FINDING (exit $rc) ${what:-see log}${where:+ in $where}; ${execs:-?} executions; reproducer: $(ls "$work/artifacts" | head -1 | sed "s#^#$work/artifacts/#"); log: $work/log"
  fi
  echo "$line" >"$work/summary.txt"
  return "$rc"
}

running=0
for t in "${targets[@]}"; do
  [ -x "$build/fuzz/${t}_fuzz" ] || { echo "recede fuzz: no target '$t'"; exit 2; }
  run_target "$t" &
  running=$((running + 1))
  if ((running >= parallel)); then wait -n || true; running=$((running - 1)); fi
done
wait || true

echo "recede fuzz: ${#targets[@]} targets, ${seconds} s each"
failed=0
for t in "${targets[@]}"; do
  summary="$build/fuzz-run/$t/summary.txt"
  [ -f "$summary" ] || echo "fuzz $t: FINDING (no summary: the run did not finish)" >"$summary"
  cat "$summary"
  grep -q "^fuzz $t: ok," "$summary" || failed=$((failed + 1))
done
# Pending targets: whether their committed reproducers still fail (informational).
for t in "${!PENDING[@]}"; do
  for r in ${PENDING[$t]}; do
    if "$build/fuzz/${t}_fuzz" -timeout=10 -rss_limit_mb=2048 "$root/$r" >/dev/null 2>&1; then
      echo "fuzz $t (pending, not in CI): $r no longer reproduces"
    else
      echo "fuzz $t (pending, not in CI): $r still reproduces"
    fi
  done
done
echo "recede fuzz: build $((built - start)) s (CPU user/sys ${build_cpu}), runs $(( $(date +%s) - built )) s; $((${#targets[@]} - failed)) targets clean, $failed with findings"
((failed == 0))
