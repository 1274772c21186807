#!/usr/bin/env bash
# GUI test of the bead editor's crash recovery (issue 10, item 3; ctest gui.editor_crash),
# run under xvfb-run like editor.sh:
#   xvfb-run -a -s "-screen 0 1280x1024x24" tests/gui/editor_crash.sh IMAGEJ_DIR OUT_DIR
# A person edits beads in the interactive editor (editor_crash.ijm "OUT session"): with
# xdotool, click a bead and press Delete, click another and press ] (radius + half a voxel),
# never saving. The JVM is then killed with kill -9, as a crash or the OOM killer would.
# Checks: the list file is untouched, its journal holds both edits; a new ImageJ reopening
# the list (editor_crash.ijm "OUT restore", journal=restore: the answer the Edit Beads dialog
# offers when unsaved edits are found) restores both, and the list saved then has the first
# bead gone and the second one's radius grown by half a voxel.
set -euo pipefail
ij_dir="$1"; out="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$out"; mkdir -p "$out"
java -Xmx1g -Dplugins.dir="$ij_dir" -jar /usr/share/java/ij.jar -port0 \
  -macro "$here/editor_crash.ijm" "$out session" >"$out/imagej.log" 2>&1 &
pid=$!
trap 'kill -9 "$pid" 2>/dev/null || true' EXIT
for _ in $(seq 1 1800); do
  [[ -f "$out/ready" || -f "$out/failed" ]] && break
  kill -0 "$pid" 2>/dev/null || { echo "editor_crash: ImageJ exited early:"; cat "$out/imagej.log"; exit 1; }
  sleep 0.1
done
[[ -f "$out/failed" ]] && { echo "editor_crash: the macro failed: $(cat "$out/failed")"; exit 1; }
[[ -f "$out/ready" ]] || { echo "editor_crash: ImageJ was not ready within 180 s"; cat "$out/imagej.log"; exit 1; }
# The macro creates "ready" and then writes it: wait until its last field (the CSV) is there.
csv=""
for _ in $(seq 1 50); do
  read -r x1 y1 id1 x2 y2 id2 r2 voxel csv <"$out/ready" || true  # no newline at its end
  [[ -n "$csv" && -f "$csv" ]] && break
  sleep 0.1
done
[[ -n "$csv" && -f "$csv" ]] || { echo "editor_crash: the ready file holds no bead list: '$(cat "$out/ready")'"; exit 1; }
journal="${csv%.csv}.edits.jsonl"
saved_sum=$(sha256sum <"$csv")
before=$(( $(wc -l <"$csv") - 1 ))
echo "editor_crash: $before beads; delete bead $id1 at ($x1, $y1), resize bead $id2 at ($x2, $y2)"
edits() { if [[ -f "$journal" ]]; then grep -c '"action":"\(delete\|resize\)"' "$journal" || true; else echo 0; fi; }
wait_edits() {  # wait_edits N: the journal holds N edit lines (it is written after every edit)
  for _ in $(seq 1 50); do (($(edits) >= $1)) && return 0; sleep 0.1; done
  echo "editor_crash: the journal holds $(edits) edits, expected $1: $(cat "$journal" 2>/dev/null)"; cat "$out/imagej.log"; exit 1
}
for w in Log Beads; do
  for wid in $(xdotool search --name "^$w\$" 2>/dev/null || true); do xdotool windowmove "$wid" 900 600 || true; done
done
sleep 0.5
image=$(xdotool search --name 'tomogram.tif' | head -1)
xdotool windowfocus --sync "$image" || true
xdotool mousemove "$x1" "$y1" click 1
sleep 0.5
xdotool key Delete
wait_edits 1
xdotool mousemove "$x2" "$y2" click 1
sleep 0.5
xdotool key bracketright
wait_edits 2
import -window root "$out/before_kill.png"
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
echo "editor_crash: ImageJ killed with 2 unsaved edits in the journal"
[[ $(sha256sum <"$csv") == "$saved_sum" ]] || { echo "editor_crash: the list file changed without a save"; exit 1; }

java -Xmx1g -Djava.awt.headless=false -Dplugins.dir="$ij_dir" -cp "/usr/share/java/ij.jar:$ij_dir/plugins/TomoDEM_.jar" \
  org.tomodem.ij.MacroRunner "$here/editor_crash.ijm" "$out restore" >"$out/restore.log" 2>&1 ||
  { echo "editor_crash: the restoring ImageJ failed:"; cat "$out/restore.log"; [[ -f "$out/failed" ]] && cat "$out/failed"; exit 1; }
read -r count line <"$out/restored" || true
echo "editor_crash: reopened: $line; $count beads in the session"
[[ $line == "Edit Beads: restored 2 unsaved edits of "* ]] || { echo "editor_crash: want 2 edits restored, log says: $line"; exit 1; }
((count == before - 1)) || { echo "editor_crash: $count beads after restoring, want $((before - 1))"; exit 1; }
now=$(( $(wc -l <"$csv") - 1 ))
((now == before - 1)) || { echo "editor_crash: saved $now beads, want $((before - 1))"; exit 1; }
! grep -q "^$id1," "$csv" || { echo "editor_crash: deleted bead $id1 is back in the saved list"; exit 1; }
r2_now=$(awk -F, -v id="$id2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "r_um") c = i } $1 == id { print $c }' "$csv")
awk -v a="$r2_now" -v b="$r2" -v s="$voxel" 'BEGIN { d = a - b - 0.5 * s; exit !(d < 1e-3 && d > -1e-3) }' ||
  { echo "editor_crash: bead $id2 has r = $r2_now um, want $r2 + 0.5 x $voxel"; exit 1; }
echo "editor_crash: passed (bead $id1 deleted and bead $id2 resized to $r2_now um survived kill -9)"
