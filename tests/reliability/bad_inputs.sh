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
rm -rf twin
"$T" phantom --preset tiny --seed 2 --out ph2 >/dev/null 2>&1 || bad "phantom tiny seed 2"
"$T" phantom --preset tiny --seed 1 --out twin >/dev/null 2>e1 & p1=$!
"$T" phantom --preset tiny --seed 2 --out twin >/dev/null 2>e2 & p2=$!
wait $p1; r1=$?; wait $p2; r2=$?
twin_bug="TiffStackWriter's temporary name \`<path>.partial\` carries no pid, so two writers share it (volume/tiff_writer.cpp)"
twin_problems=()
((r1 == 0 || r2 == 0)) || twin_problems+=("both failed: $(cat e1 e2)")
for f in tomogram.tif truth.csv container.json; do
  cmp -s "twin/$f" "ph/$f" || cmp -s "twin/$f" "ph2/$f" || twin_problems+=("twin/$f is neither run's output (corrupt or missing)")
done
if ((r1 != 0 || r2 != 0)); then
  # A refusal must say so; an accidental failure (a shared temporary name) is a bug.
  grep -qi "in use\|another\|locked\|busy" e1 e2 || twin_problems+=("the failing run gave no refusal: $(cat e1 e2 | sed "s#$tmp/##g")")
fi
find twin -name '*.partial*' | grep -q . && twin_problems+=("partial files left")
if ((${#twin_problems[@]})); then
  echo "XFAIL concurrent phantom (known bug: $twin_bug): ${twin_problems[0]}"
  twin_verdict="**known bug**: $twin_bug"
else
  # A race that went well once proves nothing: say so, keep the row as it is.
  echo "note concurrent phantom: no corruption this time (known bug: $twin_bug); once fixed, drop twin_bug"
  twin_verdict="**known bug**: $twin_bug"
fi
printf '| concurrency | two `phantom` into one folder | `tomodem phantom --preset tiny --seed 1 --out twin` and `--seed 2` at once | 0 or refused | (see verdict) | %s |\n' "$twin_verdict" >>"$table"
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
