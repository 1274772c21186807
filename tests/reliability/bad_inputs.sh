#!/usr/bin/env bash
# bad_inputs.sh TOMODEM SOURCE_DIR [WORK_DIR]: runs every row of the bad-input
# table of docs/reliability.md against the built CLI (issue 10, items 2, 5, 6, 7).
# Each row feeds one bad input and checks what the user sees (exit code, one
# line on stderr containing the expected text) and that nothing was lost: no
# file under the requested output name, no partial file left behind, every
# input byte-identical afterwards. The table it produces must equal the one in
# docs/reliability.md; TOMODEM_UPDATE_DOCS=1 rewrites the doc's table instead.
set -uo pipefail
TOMODEM="$(readlink -f "$1")"
SRC="$(readlink -f "$2")"
DOC="$SRC/docs/reliability.md"
MAKE_TIFF="/usr/bin/python3 $SRC/tests/fuzz/make_tiff.py"
tmp="${3:-$(mktemp -d)}"
mkdir -p "$tmp"
tmp="$(readlink -f "$tmp")"
[[ -z "${3:-}" ]] && trap 'chmod -R u+w "$tmp" 2>/dev/null; rm -rf "$tmp"' EXIT
cd "$tmp" || exit 2
fail=0
table="$tmp/table.md"
: >"$table"
bad() { echo "FAIL $*"; fail=1; }

# ---- inputs ---------------------------------------------------------------
"$TOMODEM" phantom --preset tiny --seed 1 --out ph >/dev/null 2>ph.err || { cat ph.err; echo "FAIL: phantom tiny"; exit 1; }
cp ph/truth.csv beads.csv
cp ph/container.json container.json
tif_size=$(stat -c %s ph/tomogram.tif)
head -c $((tif_size / 2)) ph/tomogram.tif >truncated.tif
for k in rgb lzw huge hugeij; do $MAKE_TIFF $k $k.tif; done
: >empty.tif
: >empty.csv
: >empty.json
sed '1s/_um/_mm/g' beads.csv >mm.csv                      # wrong units: columns in mm
awk -F, 'NR==3{$2="nan"}1' OFS=, beads.csv >nan.csv
awk -F, 'NR==4{$5="-"$5}1' OFS=, beads.csv >negative.csv
awk -F, 'NR==1||NR==2' OFS=, beads.csv >one.csv
awk -F, 'NR==3{$1=1}1' OFS=, beads.csv >dupid.csv
printf 'id;x_um;y_um;z_um;r_um\n1;0,5;0;0;100\n' >semicolon.csv   # a spreadsheet's export
sed 's/"radius_um": *[0-9.e+]*/"radius_um": -3000/' container.json >negative_container.json
printf '{"beads_csv": "beads.csv", "container_json": "container.json", "time_step_s": NaN}' >nan_scene.json
sed 's/"radius_um": *[0-9.e+]*/"radius_um": 1e400/' container.json >overflow_container.json
cp "$SRC/tests/fuzz/regressions/beads_csv/crash-40d08a0c0ab9ba0c28b75be9c9101f764adb05b9" dupheader.csv
printf '{"beads_csv": "beads.csv", "container_json": "container.json", "time_step_s": 1e-5, "phases": [{"name": "settle", "duration_s": -1, "hole": "closed"}]}' >negative_scene.json
printf '{"beads_csv": "beads.csv", "container_json": "container.json", ' >truncated_scene.json
$MAKE_TIFF u8 nocal.tif && /usr/bin/python3 - nocal.tif <<'PY'
import sys
p = sys.argv[1]; b = bytearray(open(p, "rb").read())
i = b.find(b"unit=micron"); b[i:i + 11] = b"unit=pixel\n"   # same length: uncalibrated
open(p, "wb").write(bytes(b))
PY
$MAKE_TIFF big big.tif && truncate -s 9000000300 big.tif   # sparse: no disk used
uni="$tmp/données ✓ 日本"
mkdir -p "$uni"
cp beads.csv "$uni/billes é.csv"
mkdir -p readonly
inputs=(beads.csv container.json ph/tomogram.tif truncated.tif rgb.tif lzw.tif huge.tif hugeij.tif empty.tif empty.csv
  empty.json mm.csv nan.csv negative.csv dupid.csv semicolon.csv negative_container.json nan_scene.json
  negative_scene.json truncated_scene.json nocal.tif overflow_container.json dupheader.csv "$uni/billes é.csv")
sha256sum "${inputs[@]}" >"$tmp/inputs.sha256"

# row CLASS CASE RC WANT OUT -- CMD...: runs CMD, expects exit RC and one line on
# stderr containing WANT; OUT (relative to tmp) must not exist afterwards.
# known_bug TEXT: the next row pins a bug that is not fixed yet. It may fail
# (XFAIL, listed in the table as a known bug) but must not pass unnoticed: once
# it passes (XPASS) the test fails until the marker is dropped and the table
# regenerated.
# shown CMD...: the command as the table shows it: the words after the tomodem
# binary (dropping setpriv and the like), paths relative to the work folder.
shown() {
  local seen=0 words=() w
  for w in "$@"; do
    ((seen)) && words+=("${w//$tmp\//}")
    [[ $w == "$TOMODEM" ]] && seen=1
  done
  echo "${words[*]}"
}

KNOWN_BUG=""
known_bug() { KNOWN_BUG="$1"; }

# row CLASS CASE RC WANT OUT -- CMD...: runs CMD, expects exit RC and one line on
# stderr containing WANT; OUT (relative to tmp) must not exist afterwards.
row() {
  local cls="$1" case="$2" want_rc="$3" want="$4" out="$5"
  shift 6
  rm -rf "$tmp/$out"
  local t0=$SECONDS problems=()
  /usr/bin/time -f %M -o "$tmp/rss" "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  local msg
  msg=$(grep -v '^Command \(exited with non-zero status\|terminated by signal\)' "$tmp/err" | sed "s#$tmp/##g; s#$tmp#.#g")
  local lines
  lines=$(printf '%s' "$msg" | grep -c '')
  local rss_mb=$(( $(tail -1 "$tmp/rss" | grep -Eo '^[0-9]+$' || echo 0) / 1024 ))
  local lost="nothing"
  ((rc == want_rc)) || problems+=("exit $rc, want $want_rc: $msg")
  ((lines == 1)) || problems+=("$lines lines on stderr, want 1: $msg")
  grep -qF -- "$want" <<<"$msg" || problems+=("stderr lacks '$want': $msg")
  if [[ -e "$tmp/$out" ]]; then problems+=("$out exists after a failed run"); lost="LEFT $out"; rm -rf "$tmp/$out"; fi
  if find "$tmp" -name '*.partial*' | grep -q .; then problems+=("partial file left: $(find "$tmp" -name '*.partial*')"); lost="LEFT partial"; find "$tmp" -name '*.partial*' -delete; fi
  if ! sha256sum --quiet -c "$tmp/inputs.sha256" >/dev/null 2>&1; then problems+=("an input was modified"); lost="INPUT MODIFIED"; fi
  ((rss_mb <= ${ROW_RSS_LIMIT_MB:-200})) || problems+=("peak RSS $rss_mb MB > ${ROW_RSS_LIMIT_MB:-200} MB: refused too late")
  local cmd
  cmd=$(shown "$@")
  if [[ -n $KNOWN_BUG ]]; then
    if ((${#problems[@]})); then
      echo "XFAIL $case (known bug: $KNOWN_BUG): ${problems[0]}"
      printf '| %s | %s | `tomodem %s` | %s | **known bug**: %s | not yet |\n' "$cls" "$case" "$cmd" "$want_rc" "$KNOWN_BUG" >>"$table"
    else
      bad "$case: XPASS, the known bug '$KNOWN_BUG' is fixed: drop its known_bug line and run with TOMODEM_UPDATE_DOCS=1"
    fi
    KNOWN_BUG=""
    return
  fi
  local p
  for p in "${problems[@]}"; do bad "$case: $p"; done
  printf '| %s | %s | `tomodem %s` | %s | `%s` | %s |\n' "$cls" "$case" "$cmd" "$rc" "$msg" \
    "$([[ $lost == nothing ]] && echo "no output written, inputs unchanged" || echo "$lost")" >>"$table"
  ((${#problems[@]})) || echo "ok   $case (rc $rc, ${rss_mb} MB, $((SECONDS - t0)) s): $msg"
}

T="$TOMODEM"
row truncated "TIFF cut at half its size" 1 "truncated" o.csv -- "$T" segment truncated.tif --out o.csv
row truncated "scene JSON cut mid-object" 2 "truncated_scene.json" sim -- "$T" simulate truncated_scene.json --out sim
row "wrong type" "RGB TIFF" 2 "RGB" o.csv -- "$T" segment rgb.tif --out o.csv --voxel-um 4
row "wrong type" "LZW-compressed TIFF" 2 "compressed" o.csv -- "$T" segment lzw.tif --out o.csv --voxel-um 4
row "wrong type" "CSV as TIFF" 2 "not a TIFF" o.csv -- "$T" segment beads.csv --out o.csv --voxel-um 4
row "wrong type" "semicolon CSV (spreadsheet export)" 2 "semicolon.csv" o.csv -- "$T" perturb semicolon.csv --type I --eps-um 1 --seed 1 --out o.csv
row "wrong units" "bead columns in mm" 2 "x_um" o.csv -- "$T" perturb mm.csv --type I --eps-um 1 --seed 1 --out o.csv
row "wrong units" "uncalibrated TIFF, no --voxel-um" 2 "voxel" o.csv -- "$T" segment nocal.tif --out o.csv
row NaN "nan centre in bead CSV" 2 "line 3" o.csv -- "$T" perturb nan.csv --type III --eps-um 1 --seed 1 --out o.csv
row NaN "NaN in scene JSON" 2 "nan_scene.json" sim -- "$T" simulate nan_scene.json --out sim
row negative "negative bead radius" 2 "line 4" o.json -- "$T" fit-container negative.csv --out o.json
row negative "negative container radius" 2 "radius_um" sc.json -- "$T" scene beads.csv negative_container.json --preset S4_5 --out sc.json
row negative "negative phase duration" 2 "duration_s" sim -- "$T" simulate negative_scene.json --out sim
row negative "duplicate bead id" 2 "line 3" o.csv -- "$T" perturb dupid.csv --type I --eps-um 1 --seed 1 --out o.csv
row empty "empty TIFF" 2 "empty.tif" o.csv -- "$T" segment empty.tif --out o.csv --voxel-um 4
row empty "empty bead CSV" 2 "empty.csv" o.json -- "$T" fit-container empty.csv --out o.json
row empty "empty scene JSON" 2 "empty.json" sim -- "$T" simulate empty.json --out sim
row huge "TIFF header claiming 2e6 x 2e6 pixels" 1 "claims" o.csv -- "$T" segment huge.tif --out o.csv --voxel-um 4
row huge "ImageJ header claiming 100000 slices of 60000 x 60000" 1 "claims" o.csv -- "$T" segment hugeij.tif --out o.csv --voxel-um 4
row "wrong type" "bead CSV header with a repeated column" 2 "appears twice in the header" o.csv -- "$T" perturb dupheader.csv --type I --eps-um 1 --seed 1 --out o.csv
row huge "number 1e400 in container JSON" 2 "overflow_container.json" sc.json -- "$T" scene beads.csv overflow_container.json --preset S4_5 --out sc.json
# Resource guards (item 5): the step must say what it needs and which option
# makes it fit before it allocates, not die of std::bad_alloc or the OOM killer.
# big.tif is a sparse 9 GB stack (3000 x 3000 x 1000); the address space is
# capped at 3 GB to play a smaller machine.
row "resources" "9 GB stack, --downsample 1, 3 GB of memory" 1 "needs" o.csv -- prlimit --as=3000000000 -- "$T" segment big.tif --out o.csv --downsample 1
row "resources" "phantom at 0.2 um voxels (182 MB a slice), 50 MB file limit" 1 "voxel-um" ph_fine -- prlimit --fsize=50000000 -- "$T" phantom --preset tiny --seed 1 --voxel-um 0.2 --out ph_fine
row "missing" "no such input file" 1 "missing.csv" o.csv -- "$T" perturb missing.csv --type I --eps-um 1 --seed 1 --out o.csv

# Read-only output folder. root writes anywhere, so run the command as nobody.
chmod 555 readonly
as_user=()
if [[ $(id -u) == 0 ]]; then
  chmod 755 "$tmp"; chmod 644 beads.csv
  as_user=(setpriv --reuid=65534 --regid=65534 --clear-groups)
fi
row "read-only output" "output folder not writable" 1 "readonly/o.csv" readonly/o.csv -- "${as_user[@]}" "$T" perturb beads.csv --type I --eps-um 1 --seed 1 --out readonly/o.csv
chmod 755 readonly

# ---- rows that succeed ----------------------------------------------------
ok_row() {  # ok_row CLASS CASE CHECK_FILE -- CMD...
  local cls="$1" case="$2" check="$3"
  shift 4
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  ((rc == 0)) || bad "$case: exit $rc: $(cat "$tmp/err")"
  [[ -s "$check" ]] || bad "$case: $check missing"
  sha256sum --quiet -c "$tmp/inputs.sha256" >/dev/null 2>&1 || bad "$case: an input was modified"
  local cmd
  cmd=$(shown "$@")
  printf '| %s | %s | `tomodem %s` | %s | (success) | output complete, inputs unchanged |\n' "$cls" "$case" "$cmd" "$rc" >>"$table"
  echo "ok   $case (rc $rc)"
}
ok_row "unicode paths" "non-ASCII folder and file names" "$uni/perturbée ✓.csv" -- "$T" perturb "$uni/billes é.csv" --type I --eps-um 1 --seed 1 --out "$uni/perturbée ✓.csv"
cp ph/tomogram.tif "$uni/tomogramme é.tif"
ok_row "unicode paths" "TIFF under a non-ASCII path" "$uni/détection.csv" -- "$T" segment "$uni/tomogramme é.tif" --out "$uni/détection.csv"
if ! cmp -s "$uni/tomogramme é.tif" ph/tomogram.tif; then bad "segment modified its input"; fi

# ---- kill -9 mid-write: no truncated file under the requested name --------
kill_row() {  # kill_row CASE OUTDIR FILE -- CMD...: kills CMD once a partial of FILE appears
  local case="$1" dir="$2" file="$3"
  shift 4
  rm -rf "$dir"
  "$@" >/dev/null 2>&1 &
  local pid=$! waited=0
  while ((waited < ${KILL_WAIT_S:-90} * 10)) && kill -0 "$pid" 2>/dev/null; do
    compgen -G "$dir/$file.partial*" >/dev/null && break
    sleep 0.1; waited=$((waited + 1))
  done
  local state="before its output"
  compgen -G "$dir/$file.partial*" >/dev/null && { state="while writing $file"; sleep 0.3; }
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  local verdict="no $file under the requested name"
  if [[ -e "$dir/$file" ]]; then
    # Renamed before the kill: then it must be complete.
    if /usr/bin/python3 "$SRC/tests/reliability/tiff_complete.py" "$dir/$file"; then verdict="$file complete"
    else bad "$case: truncated $dir/$file after kill -9"; verdict="TRUNCATED $file"; fi
  fi
  local cmd
  cmd=$(shown "$@")
  printf '| kill -9 | %s | `tomodem %s` | 137 | (killed %s) | %s; inputs unchanged |\n' "$case" "$cmd" "$state" "$verdict" >>"$table"
  echo "ok   kill -9 $case ($state): $verdict"
  rm -rf "$dir"
}
kill_row "phantom killed mid-write" med tomogram.tif -- "$T" phantom --preset medium --seed 1 --out med
sha256sum --quiet -c "$tmp/inputs.sha256" >/dev/null 2>&1 || bad "kill: an input was modified"

# ---- a sensitivity sweep killed with kill -9 resumes -------------------------
# Killed once three runs are in runs.csv, run again: the finished runs are not
# simulated again ("N resumed" with N at least the rows written before the kill),
# every run appears once, and runs.csv has the bytes of an uninterrupted sweep.
"$T" scene beads.csv container.json --preset S4_5 --out sweep_scene.json >/dev/null 2>&1 || bad "scene for the sweep row"
sweep=(sensitivity sweep_scene.json --type III --eps-um 5:100:5 --replicates 1 --workers 1)
"$T" "${sweep[@]}" --out sweep_ref >/dev/null 2>&1 || bad "uninterrupted sweep failed"
rm -rf sweep
"$T" "${sweep[@]}" --out sweep >/dev/null 2>&1 &
sp=$!
for _ in $(seq 600); do [[ -f sweep/runs.csv ]] && (($(grep -c '' sweep/runs.csv) >= 4)) && break; kill -0 $sp 2>/dev/null || break; sleep 0.05; done
kill -9 $sp 2>/dev/null; wait $sp 2>/dev/null
sweep_problems=()
done_before=$(( $(grep -c '' sweep/runs.csv 2>/dev/null || echo 1) - 1 ))
((done_before >= 1 && done_before < 20)) || sweep_problems+=("the kill came at $done_before of 20 runs: nothing to resume")
resumed=$("$T" "${sweep[@]}" --out sweep 2>/dev/null | grep -Eo '[0-9]+ resumed' | grep -Eo '^[0-9]+')
((${resumed:-0} >= done_before)) || sweep_problems+=("only ${resumed:-0} runs resumed, $done_before were finished before the kill")
cmp -s sweep/runs.csv sweep_ref/runs.csv || sweep_problems+=("runs.csv differs from the uninterrupted sweep's")
(($(cut -d, -f1-3 sweep/runs.csv | sort | uniq -d | grep -c '') == 0)) || sweep_problems+=("duplicate rows in runs.csv")
find sweep -name '*.partial*' -o -name '.tomodem.lock' | grep -q . && sweep_problems+=("partial files left")
for p in "${sweep_problems[@]}"; do bad "sweep resume: $p"; done
((${#sweep_problems[@]})) || echo "ok   kill -9 sensitivity sweep ($done_before of 20 runs done before the kill, $resumed resumed)"
printf '| kill -9 | sensitivity sweep killed once 3 of 20 runs are in runs.csv, run again | `tomodem sensitivity sweep_scene.json --type III --eps-um 5:100:5 --replicates 1 --workers 1 --out sweep` twice | 137, then 0 | `sensitivity: N runs simulated, M resumed` | the finished runs are not simulated again; runs.csv has each run once, the bytes of an uninterrupted sweep |\n' >>"$table"
rm -rf sweep sweep_ref

# ---- SIGTERM / SIGINT (Ctrl-C) mid-write: no partial file, exit 128 + signal ------
# signal_row CASE SIG DIR WAIT FILE -- CMD...: sends SIG (TERM or INT) once DIR/WAIT
# exists (a glob: the partial of an output, the folder lock), 0.3 s later. The
# CLI's handler must remove every temporary file and the folder lock, leave no
# DIR/FILE unless complete, and die of the signal. The command runs with default
# signal actions: a script's background job would otherwise ignore SIGINT.
signal_row() {
  local case="$1" sig="$2" dir="$3" wait_for="$4" file="$5"
  shift 6
  local want_rc=$((128 + $(kill -l "$sig")))
  rm -rf "$dir"
  env --default-signal=INT,TERM "$@" >/dev/null 2>"$tmp/sig.err" &
  local pid=$! waited=0
  while ((waited < ${KILL_WAIT_S:-90} * 10)) && kill -0 "$pid" 2>/dev/null; do
    compgen -G "$dir/$wait_for" >/dev/null && break
    sleep 0.1; waited=$((waited + 1))
  done
  local state="before its output" problems=()
  compgen -G "$dir/$wait_for" >/dev/null && { state="while writing $wait_for"; sleep 0.3; }
  kill -"$sig" "$pid" 2>/dev/null
  wait "$pid"
  local rc=$?
  ((rc == want_rc)) || problems+=("exit $rc, want $want_rc ($(head -c 300 "$tmp/sig.err"))")
  [[ $state == "before its output" ]] && problems+=("no $wait_for appeared before the run ended: nothing was interrupted")
  local left
  left=$(find "$tmp" -name '*.partial*' -o -name '.tomodem.lock' | sed "s#$tmp/##g" | tr '\n' ' ')
  [[ -n $left ]] && problems+=("left behind: $left")
  local f
  for f in $dir/$file; do
    [[ -e $f ]] || continue
    case "$f" in
      *.tif) /usr/bin/python3 "$SRC/tests/reliability/tiff_complete.py" "$f" || problems+=("truncated $f") ;;
      *) problems+=("$f exists after the signal") ;;
    esac
  done
  local cmd verdict="no partial file, no lock file, no $file under the requested name"
  cmd=$(shown "$@")
  if [[ -n $KNOWN_BUG ]]; then
    if ((${#problems[@]})); then
      echo "XFAIL $case (known bug: $KNOWN_BUG): ${problems[0]}"
      verdict="**known bug**: $KNOWN_BUG"
    else
      bad "$case: XPASS, the known bug '$KNOWN_BUG' is fixed: drop its known_bug line and run with TOMODEM_UPDATE_DOCS=1"
    fi
    KNOWN_BUG=""
  else
    for f in "${problems[@]}"; do bad "$case: $f"; done
    ((${#problems[@]})) || echo "ok   SIG$sig $case ($state, rc $rc)"
  fi
  [[ $state == while* ]] && state="while writing ${wait_for%.partial\*}"
  [[ $wait_for == .tomodem.lock ]] && state="while running"
  printf '| SIG%s | %s | `tomodem %s` | %s | (interrupted %s) | %s; inputs unchanged |\n' "$sig" "$case" "$cmd" \
    "$want_rc" "$state" "$verdict" >>"$table"
  find "$tmp" -name '*.partial*' -delete; rm -rf "$dir"
}
signal_row "phantom stopped by SIGTERM mid-write" TERM med 'tomogram.tif.partial*' tomogram.tif -- "$T" phantom --preset medium --seed 1 --out med
"$T" scene beads.csv container.json --preset S4_5 --out sig_scene.json >/dev/null 2>&1 || bad "scene for the signal rows"
# A tiny scene simulates 0.3 s in a fraction of a second, and its beads drain out
# once the hole opens: keep it closed for 100 s (the SIGINT row stops it after 0.3 s)
# or 2 s (about 2 s of wall time here; the concurrency row lets it finish).
for d in 100 2; do
  /usr/bin/python3 - sig_scene.json $d >scene_$d.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["phases"][-1]["duration_s"] = float(sys.argv[2])
s["phases"][-1]["hole"] = "closed"
s["snapshot_every_s"] = 1.0
print(json.dumps(s))
PY
done
signal_row "Ctrl-C during a simulation" INT sig_sim .tomodem.lock final.csv -- "$T" simulate scene_100.json --out sig_sim
sha256sum --quiet -c "$tmp/inputs.sha256" >/dev/null 2>&1 || bad "signals: an input was modified"

# ---- two processes writing the same output at once -------------------------
"$T" perturb beads.csv --type III --eps-um 5 --seed 1 --out ref1.csv >/dev/null 2>&1
"$T" perturb beads.csv --type III --eps-um 5 --seed 2 --out ref2.csv >/dev/null 2>&1
for i in 1 2 3 4 5; do
  "$T" perturb beads.csv --type III --eps-um 5 --seed 1 --out same.csv >/dev/null 2>"e1" & p1=$!
  "$T" perturb beads.csv --type III --eps-um 5 --seed 2 --out same.csv >/dev/null 2>"e2" & p2=$!
  wait $p1; r1=$?; wait $p2; r2=$?
  if ((r1 != 0 && r2 != 0)); then bad "concurrent perturb: both refused: $(cat e1 e2)"; fi
  if ! cmp -s same.csv ref1.csv && ! cmp -s same.csv ref2.csv; then bad "concurrent perturb: same.csv is neither run's output"; fi
done
printf '| concurrency | two `perturb` to one file, 5 times | `tomodem perturb ... --out same.csv` twice at once | 0, 0 | (success) | file equals one run'"'"'s output, never mixed |\n' >>"$table"
# Two runs into one output FOLDER: each file is complete on its own, but the
# folder must not end up with the tomograph of one run and the truth of the
# other. The folder lock (DIR/.tomodem.lock, tomodem/output_lock.hpp) refuses
# the second run with a message naming the first; if they did not overlap,
# both succeed and the folder is the later one's. Three tries: a race that
# went well once proves little.
"$T" phantom --preset tiny --seed 2 --out ph2 >/dev/null 2>&1 || bad "phantom tiny seed 2"
twin_problems=() twin_refused=0
for try in 1 2 3; do
  rm -rf twin
  "$T" phantom --preset tiny --seed 1 --out twin >/dev/null 2>e1 & p1=$!
  "$T" phantom --preset tiny --seed 2 --out twin >/dev/null 2>e2 & p2=$!
  wait $p1; r1=$?; wait $p2; r2=$?
  ((r1 == 0 || r2 == 0)) || twin_problems+=("try $try: both failed: $(cat e1 e2 | sed "s#$tmp/##g")")
  for r in "$r1:e1" "$r2:e2"; do
    ((${r%%:*} == 0)) && continue
    twin_refused=$((twin_refused + 1))
    grep -q "in use by another TomoDEM run (pid [0-9]*, tomodem phantom" "${r#*:}" && (($(grep -c '' "${r#*:}") == 1)) ||
      twin_problems+=("try $try: the failing run gave no one-line refusal: $(cat "${r#*:}" | sed "s#$tmp/##g")")
  done
  same=""
  for ref in ph ph2; do cmp -s twin/tomogram.tif $ref/tomogram.tif && cmp -s twin/truth.csv $ref/truth.csv && same=$ref; done
  [[ -n $same ]] || twin_problems+=("try $try: twin/ is not one run's output (tomogram.tif and truth.csv of different runs, or corrupt)")
  find twin -name '*.partial*' -o -name '.tomodem.lock' | grep -q . && twin_problems+=("try $try: partial or lock files left")
done
for p in "${twin_problems[@]}"; do bad "concurrent phantom: $p"; done
((${#twin_problems[@]})) || echo "ok   concurrent phantom ($twin_refused of 6 runs refused)"
printf '| concurrency | two `phantom` into one folder, 3 times | `tomodem phantom --preset tiny --seed 1 --out twin` and `--seed 2` at once | 0 and 0, or 0 and 1 | `twin: in use by another TomoDEM run (pid N, tomodem phantom, since T) writing into this folder; wait for it to end or choose another --out` | the folder holds one run'"'"'s complete output |\n' >>"$table"
# Two simulations into one folder: the second is refused at once, the first completes.
rm -rf twin_sim
"$T" simulate scene_2.json --out twin_sim >/dev/null 2>e1 & p1=$!
for _ in $(seq 100); do [[ -e twin_sim/.tomodem.lock ]] && break; sleep 0.05; done
"$T" simulate scene_2.json --out twin_sim >/dev/null 2>e2; r2=$?
wait $p1; r1=$?
sim_problems=()
((r1 == 0)) || sim_problems+=("the first simulation failed (rc $r1): $(cat e1)")
((r2 == 1)) && grep -q "in use by another TomoDEM run (pid $p1, tomodem simulate" e2 ||
  sim_problems+=("the second was not refused naming pid $p1 (rc $r2): $(cat e2 | sed "s#$tmp/##g")")
[[ -s twin_sim/final.csv && -s twin_sim/summary.json ]] || sim_problems+=("twin_sim/ lacks final.csv or summary.json")
find twin_sim -name '*.partial*' -o -name '.tomodem.lock' | grep -q . && sim_problems+=("partial or lock files left")
for p in "${sim_problems[@]}"; do bad "concurrent simulate: $p"; done
((${#sim_problems[@]})) || echo "ok   concurrent simulate (second refused)"
printf '| concurrency | second `simulate` into a folder a simulation is writing | `tomodem simulate scene_2.json --out twin_sim` twice | 0, then 1 | `twin_sim: in use by another TomoDEM run (pid N, tomodem simulate, since T) writing into this folder; wait for it to end or choose another --out` | the first run completes, nothing of the second |\n' >>"$table"
echo "done concurrency rows"

# ---- the table in the doc must be this one -----------------------------------
if [[ "${TOMODEM_UPDATE_DOCS:-}" == 1 ]]; then
  /usr/bin/python3 - "$DOC" "$table" <<'PY'
import sys
doc, table = sys.argv[1], open(sys.argv[2]).read()
s = open(doc).read()
a, b = s.index("<!-- table:begin -->"), s.index("<!-- table:end -->")
head = "| class | case | command | exit | what the user sees (stderr, one line) | nothing lost |\n|---|---|---|---|---|---|\n"
open(doc, "w").write(s[:a] + "<!-- table:begin -->\n" + head + table + s[b:])
PY
  echo "rewrote the table in $DOC"
else
  sed -n '/<!-- table:begin -->/,/<!-- table:end -->/p' "$DOC" | sed '1,3d;$d' >"$tmp/doc_table.md"
  if ! diff -u "$tmp/doc_table.md" "$table" >"$tmp/table.diff"; then
    bad "docs/reliability.md's table is out of date (TOMODEM_UPDATE_DOCS=1 rewrites it):"; cat "$tmp/table.diff"
  fi
fi
((fail == 0)) && echo "all rows pass"
exit $fail
