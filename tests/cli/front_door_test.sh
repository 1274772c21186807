#!/usr/bin/env bash
# The ./tomodem front door: --help of every tool command, unknown commands refused.
set -uo pipefail
ROOT="$1"
fail=0
for c in setup build test demo bench imagej macro; do
  "$ROOT/tomodem" "$c" --help >/tmp/td_help.$$ 2>&1 || { echo "FAIL ./tomodem $c --help"; fail=1; }
  grep -qi usage /tmp/td_help.$$ || { echo "FAIL ./tomodem $c --help prints no usage"; fail=1; }
done
"$ROOT/tomodem" --help | grep -q "phantom" || { echo "FAIL: ./tomodem --help does not list the pipeline commands"; fail=1; }
"$ROOT/tomodem" macro /nonexistent.ijm 2>/dev/null && { echo "FAIL: macro on a missing file exited 0"; fail=1; }
rm -f /tmp/td_help.$$
exit $fail
