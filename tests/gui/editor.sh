#!/usr/bin/env bash
# GUI test of the bead editor (ctest label gui), run under xvfb-run like smoke.sh:
#   xvfb-run -a -s "-screen 0 1280x1024x24" tests/gui/editor.sh IMAGEJ_DIR OUT_DIR
# ImageJ starts as a person starts it (java -jar ij.jar, TomoDEM_.jar in its plugins folder);
# editor.ijm generates a phantom, runs Segment Beads, merges two touching beads into one
# flagged bead, opens the macro recorder and Edit Beads on the slice of that bead. Then, with
# xdotool as a person would: click the bead (selects it), press s (the native split into 2 on
# that bead's region), press ctrl-s (save). Checks: the saved CSV holds one bead more, two of
# status split, each within half a voxel of one of the two beads that were merged; the
# journal; screenshots (selected.png, split.png of the image window, editor.png, not blank);
# and the recorder's lines, replayed headless on a copy of the list as it was before the
# edits, give the same bytes as the list saved from the GUI.
set -euo pipefail
ij_dir="$1"; out="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$out"; mkdir -p "$out"
java -Xmx1g -Dplugins.dir="$ij_dir" -jar /usr/share/java/ij.jar -port0 \
  -macro "$here/editor.ijm" "$out" >"$out/imagej.log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null || true' EXIT
fail() { echo "editor: $*"; import -window root "$out/failure.png" 2>/dev/null || true; cat "$out/imagej.log"; exit 1; }
for _ in $(seq 1 1800); do
  [[ -f "$out/ready" || -f "$out/failed" ]] && break
  kill -0 "$pid" 2>/dev/null || fail "ImageJ exited early"
  sleep 0.1
done
[[ -f "$out/failed" ]] && fail "the macro failed: $(cat "$out/failed")"
[[ -f "$out/ready" ]] || fail "ImageJ was not ready within 180 s"
read -r sx sy id csv <"$out/ready" || true  # no newline at its end
echo "editor: flagged (fused) bead $id at screen ($sx, $sy) in $csv"
cp "$csv" "$out/before_edit.csv"
before=$(( $(wc -l <"$csv") - 1 ))
journal="${csv%.csv}.edits.jsonl"
# The Log, the Beads table and the Recorder may cover the image with no window manager.
for w in Log Beads Recorder; do
  for wid in $(xdotool search --name "^$w\$" 2>/dev/null || true); do xdotool windowmove "$wid" 900 600 || true; done
done
sleep 0.5
image=$(xdotool search --name 'tomogram.tif' | head -1)
xdotool windowfocus --sync "$image" || true
xdotool mousemove "$sx" "$sy" click 1
sleep 0.5
import -window "$image" "$out/selected.png"
splits_before=$(grep -c '"action":"split"' "$journal" 2>/dev/null || true)
xdotool key s
# The split runs off the event thread: wait for its journal line (or an error dialog).
for _ in $(seq 1 600); do
  [[ $(grep -c '"action":"split"' "$journal" 2>/dev/null || true) -gt $splits_before ]] && break
  if xdotool search --name '^Edit Beads$' >/dev/null 2>&1; then
    sleep 0.5; fail "the split showed an error dialog (failure.png)"
  fi
  sleep 0.1
done
[[ $(grep -c '"action":"split"' "$journal") -gt $splits_before ]] || fail "no split within 60 s"
sleep 0.5
import -window "$image" "$out/split.png"
xdotool key ctrl+s
expect=$((before + 1))
for _ in $(seq 1 50); do
  now=$(( $(wc -l <"$csv") - 1 ))
  [[ "$now" == "$expect" ]] && break
  sleep 0.1
done
now=$(( $(wc -l <"$csv") - 1 ))
[[ "$now" == "$expect" ]] || fail "saved $now beads, expected $expect (bead $id split into 2)"
[[ $(grep -c ',split' "$csv") -ge 2 ]] || fail "the saved list has no two split beads"
grep -q '"action":"saved"' "$journal" || fail "the journal has no save mark"
# Each of the two merged beads has a split part within half a voxel of it.
read -r vox x1 y1 z1 x2 y2 z2 <"$out/pair" || true
awk -F, -v v="$vox" -v x1="$x1" -v y1="$y1" -v z1="$z1" -v x2="$x2" -v y2="$y2" -v z2="$z2" '
  NR == 1 { for (c = 1; c <= NF; c++) col[$c] = c; next }
  $col["status"] == "split" {
    for (q = 1; q <= 2; q++) {
      X = q == 1 ? x1 : x2; Y = q == 1 ? y1 : y2; Z = q == 1 ? z1 : z2
      d = sqrt(($col["x_um"] - X)^2 + ($col["y_um"] - Y)^2 + ($col["z_um"] - Z)^2) / v
      if (!(q in best) || d < best[q]) best[q] = d
    }
  }
  END {
    printf "editor: split parts %.3f and %.3f voxel from the two merged beads\n", best[1], best[2]
    exit !(best[1] < 0.5 && best[2] < 0.5)
  }' "$csv" || fail "a split part is more than half a voxel from the bead it stands for"
shot="$out/editor.png"
import -window root "$shot"
colors=$(identify -format '%k' "$shot")
(( colors >= 32 )) || fail "the screenshot looks blank ($colors colours)"
# The recorder's lines replay headless to the same list.
touch "$out/dump"
for _ in $(seq 1 100); do [[ -f "$out/recorded.ijm" ]] && break; sleep 0.1; done
[[ -f "$out/recorded.ijm" ]] || fail "the macro did not write the recorder's text"
grep -q 'action=split id='"$id"' k=2 image=\[' "$out/recorded.ijm" || fail "the recorder has no split line naming the tomograph: $(cat "$out/recorded.ijm")"
grep -q 'action=save' "$out/recorded.ijm" || fail "the recorder has no save line"
kill -0 "$pid" 2>/dev/null || fail "ImageJ died"
mkdir -p "$out/replay"
cp "$out/before_edit.csv" "$out/replay/beads.csv"
{ echo 'setBatchMode(true);'; grep '^run("Edit Beads"' "$out/recorded.ijm" | sed "s#beads=\[$csv\]#beads=[$out/replay/beads.csv]#"; } >"$out/replay.ijm"
grep -q "$out/replay/beads.csv" "$out/replay.ijm" || fail "the recorded lines do not name $csv"
timeout 120 java -Xmx1g -Djava.awt.headless=false -Dplugins.dir="$ij_dir" \
  -cp "/usr/share/java/ij.jar:$ij_dir/plugins/TomoDEM_.jar" org.tomodem.ij.MacroRunner "$out/replay.ijm" \
  >"$out/replay.log" 2>&1 || { cat "$out/replay.log"; fail "the recorded macro did not replay"; }
cmp -s "$out/replay/beads.csv" "$csv" || { diff "$out/replay/beads.csv" "$csv" | head; fail "the replayed list differs from the one saved in the GUI"; }
echo "editor: bead $id split into 2 by mouse and keys, $now beads saved, journal marked, screenshot $shot ($colors colours)"
echo "editor: the recorded macro ($(grep -c '^run(' "$out/recorded.ijm") lines) replays headless to the same $now beads"
echo "editor: passed"
