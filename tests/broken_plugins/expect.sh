#!/usr/bin/env bash
# expect.sh EXIT_CODE REGEX [REGEX...] -- COMMAND [ARGS...]
# Runs COMMAND; passes when it exits with EXIT_CODE and its combined output matches every REGEX
# (grep -E); a REGEX written as '!REGEX' must not match. Prints the output on failure.
set -u
want="$1"; shift
regexes=()
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do regexes+=("$1"); shift; done
shift
out="$("$@" 2>&1)"; code=$?
ok=1
if [ "$code" != "$want" ]; then echo "expected exit code $want, got $code"; ok=0; fi
for r in "${regexes[@]}"; do
  if [ "${r:0:1}" = "!" ]; then
    if grep -Eq -- "${r:1}" <<<"$out"; then echo "output matches, but must not: ${r:1}"; ok=0; fi
  elif ! grep -Eq -- "$r" <<<"$out"; then
    echo "output does not match: $r"; ok=0
  fi
done
if [ "$ok" != 1 ]; then echo "----- output of: $*"; echo "$out"; exit 1; fi
echo "ok (exit $code)"
