#!/usr/bin/env bash
# Every registered subcommand: --help exits 0 and prints a usage; bad input
# exits non-zero with exactly one line on stderr naming the bad file or value,
# and leaves no file under the requested output name.
set -uo pipefail
TOMODEM="$1"
fail=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
check() {  # check NAME EXPECTED_SUBSTRING CMD...
  local name="$1" want="$2"; shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$tmp/err")
  if ((rc == 0)); then
    echo "FAIL $name: exit 0 on bad input"; fail=1
  elif ((lines != 1)); then
    echo "FAIL $name: $lines lines on stderr, want 1:"; cat "$tmp/err"; fail=1
  elif ! grep -qF -- "$want" "$tmp/err"; then
    echo "FAIL $name: stderr lacks '$want':"; cat "$tmp/err"; fail=1
  else
    echo "ok   $name: $(cat "$tmp/err")"
  fi
}

"$TOMODEM" --version | grep -q "^TomoDEM " || { echo "FAIL --version"; fail=1; }
"$TOMODEM" --help >"$tmp/help" || { echo "FAIL --help"; fail=1; }
mapfile -t commands < <(sed -n '/^commands:/,/^$/p' "$tmp/help" | awk 'NF>1 {print $1}')
echo "commands: ${commands[*]}"
for c in "${commands[@]}"; do
  if ! "$TOMODEM" "$c" --help >"$tmp/h" 2>&1 || ! grep -qi "usage" "$tmp/h"; then
    echo "FAIL $c --help"; cat "$tmp/h"; fail=1
  fi
  check "$c unknown option" "" "$TOMODEM" "$c" --no-such-option 1
done
check "unknown command" "no-such-command" "$TOMODEM" no-such-command

# Bad input files for the commands that read them.
printf 'id,x_um,y_um,z_um,r_um\n1,0,0,0,-5\n' >"$tmp/neg.csv"
printf 'not a tiff at all' >"$tmp/corrupt.tif"
has() { printf '%s\n' "${commands[@]}" | grep -qx "$1"; }
if has segment; then
  check "segment corrupt tiff" "$tmp/corrupt.tif" "$TOMODEM" segment "$tmp/corrupt.tif" --out "$tmp/o.csv" --voxel-um 4
  check "segment missing tiff" "$tmp/missing.tif" "$TOMODEM" segment "$tmp/missing.tif" --out "$tmp/o.csv" --voxel-um 4
fi
if has fit-container; then
  check "fit-container negative radius" "line 2" "$TOMODEM" fit-container "$tmp/neg.csv" --out "$tmp/o.json"
fi
if has compare; then
  check "compare negative radius" "line 2" "$TOMODEM" compare "$tmp/neg.csv" "$tmp/neg.csv"
fi
if has perturb; then
  check "perturb negative radius" "line 2" "$TOMODEM" perturb "$tmp/neg.csv" --type I --eps-um 10 --seed 1 --out "$tmp/o.csv"
fi
if has simulate; then
  printf '{"beads_csv": "neg.csv", ' >"$tmp/s.json"
  check "simulate broken json" "s.json" "$TOMODEM" simulate "$tmp/s.json" --out "$tmp/sim"
fi
# The CLI re-executes itself once with glibc's malloc tunables
# (native/cli/allocator_tuning.cpp): the arguments (spaces, quotes, an empty
# one), the exit status and the error line must come through it unchanged,
# and the user's own GLIBC_TUNABLES or TOMODEM_MALLOC_TUNING=0 skip it.
if has segment; then
  odd="$tmp/a b'c.tif"
  for env in "X=1" "TOMODEM_MALLOC_TUNING=0" "GLIBC_TUNABLES=glibc.malloc.arena_max=2"; do
    check "segment odd name ($env)" "$odd" env "$env" "$TOMODEM" segment "$odd" --out "$tmp/o.csv" --voxel-um 4
    env "$env" "$TOMODEM" segment "$odd" --out "$tmp/o.csv" --voxel-um 4 2>"$tmp/err.$env"
    echo "$?" >>"$tmp/err.$env"
  done
  for env in "TOMODEM_MALLOC_TUNING=0" "GLIBC_TUNABLES=glibc.malloc.arena_max=2"; do
    cmp -s "$tmp/err.X=1" "$tmp/err.$env" || { echo "FAIL re-execution changes the error or exit status ($env)"; fail=1; }
  done
  # An empty first file name stays the first argument (dropped, the error
  # would name the second file).
  "$TOMODEM" compare "" "two words.csv" 2>"$tmp/err.empty"
  grep -qF "cannot read : " "$tmp/err.empty" || { echo "FAIL an empty argument through the re-execution:"; cat "$tmp/err.empty"; fail=1; }
fi
for f in o.csv o.json; do
  [[ -e "$tmp/$f" ]] && { echo "FAIL: $f was left behind after a failed run"; fail=1; }
done
ls "$tmp" | grep -q partial && { echo "FAIL: partial file left behind"; fail=1; }
exit $fail
