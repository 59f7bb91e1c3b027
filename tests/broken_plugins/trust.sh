#!/usr/bin/env bash
# trust.sh RECEDE LIB_DIR WORK_DIR CONFIG
# A config's plugin_paths, and a results folder's config.resolved.yaml, load no library without
# the user's opt-in. The library in LIB_DIR creates $RECEDE_TEST_LOAD_MARKER when it is loaded.
set -u
recede="$1"; lib_dir="$2"; work="$3"; config="$4"
rm -rf "$work"; mkdir -p "$work"
export RECEDE_TEST_LOAD_MARKER="$work/loaded"
fail() { echo "FAIL: $*"; exit 1; }
loaded() { [ -f "$RECEDE_TEST_LOAD_MARKER" ]; }

# The marker works: a command-line --plugin-path loads the library.
"$recede" plugins --plugin-path "$lib_dir" >/dev/null || fail "plugins --plugin-path failed"
loaded || fail "the library's constructor did not run under --plugin-path"
rm -f "$RECEDE_TEST_LOAD_MARKER"

# validate and run: refused with exit 2 naming the key and the option; nothing loaded.
for cmd in validate run; do
  extra=(); [ "$cmd" = run ] && extra=(--out "$work/refused" --quiet)
  out=$("$recede" "$cmd" "$config" --set "plugin_paths=[$lib_dir]" "${extra[@]}" 2>&1); code=$?
  [ "$code" = 2 ] || fail "$cmd: exit $code, expected 2: $out"
  grep -q "key 'plugin_paths'.*--allow-config-plugin-paths" <<<"$out" || fail "$cmd said: $out"
  loaded && fail "$cmd loaded the library without the opt-in"
done

# With the opt-in (option or environment) the library is loaded.
"$recede" validate "$config" --set "plugin_paths=[$lib_dir]" --allow-config-plugin-paths \
  >/dev/null || fail "validate --allow-config-plugin-paths failed"
loaded || fail "--allow-config-plugin-paths did not load the library"
rm -f "$RECEDE_TEST_LOAD_MARKER"
RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1 "$recede" validate "$config" --set "plugin_paths=[$lib_dir]" \
  >/dev/null || fail "validate with RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1 failed"
loaded || fail "RECEDE_ALLOW_CONFIG_PLUGIN_PATHS=1 did not load the library"
rm -f "$RECEDE_TEST_LOAD_MARKER"

# report reads a results folder as data: its config's plugin_paths loads nothing.
"$recede" run "$config" --out "$work/run" --quiet >/dev/null || fail "the run failed"
printf 'plugin_paths: [%s]\n' "$lib_dir" >>"$work/run/config.resolved.yaml"
"$recede" report "$work/run" --out "$work/report" >"$work/report.log" 2>&1
loaded && fail "report loaded a library named by the results folder"
[ -s "$work/report/data/0_clearance.csv" ] || fail "report computed no clearance: $(cat "$work/report.log")"
echo "ok: nothing loaded without the opt-in"
