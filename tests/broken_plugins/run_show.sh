#!/usr/bin/env bash
# run_show.sh FILE -- COMMAND [ARGS...]
# Removes FILE, runs COMMAND, then prints FILE (or says it is missing) so that expect.sh can match
# its content too; exits with COMMAND's exit code.
set -u
file="$1"; shift; shift
rm -f "$file"
"$@"; code=$?
if [ -f "$file" ]; then echo "--- $file:"; cat "$file"; else echo "--- $file is missing"; fi
exit "$code"
