#!/usr/bin/env bash
# batch_resume.sh TOMODEM_CLI SOURCE_DIR [WORK_DIR]: macros/batch_segment.ijm is
# killed (kill -9 of the whole ImageJ process group) once its first tomograph is
# finished, then run again (issue 10, item 4). The second run must skip the
# finished tomograph (its beads.csv keeps its bytes and modification time, the
# log says "skipped"), finish the others, and write batch.csv with every
# tomograph exactly once, each row matching its beads.csv. A third run after an
# input changed must redo that one only. Needs the ImageJ build (TOMODEM_BUILD_DIR).
set -uo pipefail
TOMODEM="$(readlink -f "$1")"
SRC="$(readlink -f "$2")"
tmp="${3:-$(mktemp -d)}"
mkdir -p "$tmp"
tmp="$(readlink -f "$tmp")"
[[ -z "${3:-}" ]] && trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 2
fail=0
bad() { echo "FAIL $*"; fail=1; }
macro() { "$SRC/tomodem" macro "$SRC/macros/batch_segment.ijm" "$tmp/in $tmp/out"; }

rm -rf in out
mkdir -p in
for s in 1 2 3; do
  "$TOMODEM" phantom --preset tiny --seed $s --out ph$s >/dev/null 2>ph.err || { cat ph.err; echo "FAIL: phantom"; exit 1; }
  mv ph$s/tomogram.tif in/scan$s.tif
done

# 1. Killed once scan1 is finished (its batch_done.txt exists), before the end.
# setsid: a session of its own. `tomodem macro` runs ImageJ under timeout(1), which
# moves it to a process group of its own, so the kill below takes every process of
# the session (java, Xvfb, xvfb-run, timeout), by pid.
setsid "$SRC/tomodem" macro "$SRC/macros/batch_segment.ijm" "$tmp/in $tmp/out" >run1.log 2>&1 &
pgid=$!
kill_session() {
  local pids
  pids=$(ps -o pid= -s "$pgid" 2>/dev/null | tr '\n' ' ')
  [[ -n ${pids// /} ]] && kill -9 $pids 2>/dev/null
  wait "$pgid" 2>/dev/null
  for _ in $(seq 50); do [[ -z $(ps -o pid= -s "$pgid" 2>/dev/null) ]] && return 0; sleep 0.1; done
  echo "FAIL: processes of the killed batch survive: $(ps -o pid=,cmd= -s "$pgid")"; exit 1
}
waited=0
while ((waited < 3000)) && kill -0 $pgid 2>/dev/null && [[ ! -e out/scan1/batch_done.txt ]]; do
  sleep 0.1; waited=$((waited + 1))
done
if [[ ! -e out/scan1/batch_done.txt ]]; then
  kill_session
  cat run1.log; echo "FAIL: scan1 was not finished within 300 s"; exit 1
fi
kill_session
if [[ -e out/batch.csv ]]; then
  echo "note: the first run ended before the kill; the resume below is then a plain re-run"
  killed_midway=0
else
  killed_midway=1
fi
[[ -e out/scan3/batch_done.txt ]] && ((killed_midway)) && bad "scan3 finished before batch.csv was written?"
stamp1=$(stat -c '%y %s %i' out/scan1/beads.csv)
sum1=$(sha256sum <out/scan1/beads.csv)

# 2. Resumed: scan1 skipped, the others done, every row once.
macro >run2.log 2>&1 || { cat run2.log; bad "the resumed batch failed"; }
[[ $(stat -c '%y %s %i' out/scan1/beads.csv) == "$stamp1" ]] ||
  bad "scan1/beads.csv was rewritten by the resumed run"
[[ $(sha256sum <out/scan1/beads.csv) == "$sum1" ]] || bad "scan1/beads.csv changed"
grep -qx "skipped scan1.tif (finished before)" out/batch.log || bad "batch.log does not say scan1 was skipped: $(cat out/batch.log)"
# Over both runs each tomograph was segmented exactly once: the killed run finished
# scan1 (and perhaps scan2), the resumed one did only what was left.
for s in 1 2 3; do
  (($(grep -c "^segmented scan$s.tif$" out/batch.log) == 1)) ||
    bad "scan$s segmented $(grep -c "^segmented scan$s.tif$" out/batch.log) times over the killed and the resumed run: $(cat out/batch.log)"
done
check_batch_csv() {
  [[ -s out/batch.csv ]] || { bad "no batch.csv"; return; }
  (($(wc -l <out/batch.csv) == 4)) || bad "batch.csv has $(($(wc -l <out/batch.csv) - 1)) rows, want 3: $(cat out/batch.csv)"
  for s in 1 2 3; do
    local rows n
    rows=$(grep -c "^scan$s.tif," out/batch.csv)
    ((rows == 1)) || bad "scan$s.tif appears $rows times in batch.csv"
    n=$(grep "^scan$s.tif," out/batch.csv | cut -d, -f2)
    [[ $n == $(($(wc -l <out/scan$s/beads.csv) - 1)) ]] || bad "batch.csv says $n beads for scan$s, its beads.csv has $(($(wc -l <out/scan$s/beads.csv) - 1))"
    [[ -s out/scan$s/container.json ]] || bad "no scan$s/container.json"
  done
  find out -name '*.partial*' | grep -q . && bad "partial files left: $(find out -name '*.partial*')"
}
check_batch_csv

# 3. An input that changed is redone, the others skipped.
cp in/scan2.tif in/scan2.tmp && touch -d '2001-01-01' in/scan2.tmp && mv in/scan2.tmp in/scan2.tif
log_lines=$(wc -l <out/batch.log)
macro >run3.log 2>&1 || { cat run3.log; bad "the third batch run failed"; }
run3=$(tail -n +$((log_lines + 1)) out/batch.log)
[[ $run3 == $'skipped scan1.tif (finished before)\nsegmented scan2.tif\nskipped scan3.tif (finished before)' ]] ||
  bad "third run: want scan1 and scan3 skipped and scan2 redone, log says: $run3"
check_batch_csv

((fail == 0)) && echo "batch resume: ok (first run killed midway: $killed_midway)"
exit $fail
