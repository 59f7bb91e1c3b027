#!/usr/bin/env bash
# The sanitizer stage: builds recede with ASan + UBSan (RECEDE_SANITIZE=address,undefined, the
# system compiler) in SANITIZE_BUILD_DIR (default ./build-sanitize) and runs tests there; any
# sanitizer report fails its test. SANITIZE_SCOPE picks the tests, and only what they need is built:
#   all (default, CI)  every unit test (GoogleTest names start with a capital) and the bad-input
#                      tests: the test executables, the CLI and every plugin
#   readers            the unit-test executables of the input readers only: core (config,
#                      URDF/SRDF, scene, limits, registry), MotionBenchMaker, OctoMap and point
#                      clouds, point-cloud streams, meshes (a quicker local check)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SANITIZE_BUILD_DIR:-$root/build-sanitize}"
jobs="${JOBS:-2}"
start=$(date +%s)

# Reports stop the process (exit code != 0); leaks are reported at exit (suppressions: why in the
# file). Also set while building: test discovery runs the test executables.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$root/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"

scope="${SANITIZE_SCOPE:-all}"
case "$scope" in
  readers)
    TESTS='^[A-Z]'
    # plus the plugins the registry tests load (so plugin loading runs under the sanitizers too)
    targets=(recede_core_test recede_mbm_test recede_octomap_test recede_pointcloud_stream_test
             recede_mesh_test recede_plugin_direct recede_plugin_fcl recede_plugin_kinematic
             recede_plugin_scurve recede_plugin_scene_file) ;;
  all)
    TESTS='^([A-Z]|bad_input\.|convex_regions\.bad_input\.)'
    targets=() ;;
  *) echo "recede sanitize: SANITIZE_SCOPE is readers or all (got '$scope')"; exit 2 ;;
esac
EXCLUDE="${SANITIZE_EXCLUDE:-}"

launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
# -O1: the usual sanitizer level (fast to build, readable reports); NDEBUG as in the release build.
mkdir -p "$build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELEASE=-O1 -g1 -DNDEBUG" \
  -DRECEDE_SANITIZE=address,undefined "${launcher[@]}" >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
# all: the test executables, the CLI and its plugins (not the benchmarks nor the broken plugins).
if [ "$scope" = all ]; then
  mapfile -t targets < <(ninja -C "$build" -t targets depth 1 | sed -n 's/^\([A-Za-z0-9_]*\): phony$/\1/p' |
    grep -E '^(recede|recede_plugin_.*|.*_test)$' | grep -v '^recede_plugin_broken_')
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]}"
built=$(date +%s)
times >"$build/times.txt"  # children's user and system CPU time: wall vs CPU shows contention
build_cpu=$(tail -1 "$build/times.txt")

ctest_args=(--test-dir "$build" -j "$jobs" --output-on-failure --timeout 600 -R "$TESTS")
[ -n "$EXCLUDE" ] && ctest_args+=(-E "$EXCLUDE")
ctest "${ctest_args[@]}"
echo "recede sanitize: build $((built - start)) s (CPU user/sys ${build_cpu}), tests $(( $(date +%s) - built )) s"
