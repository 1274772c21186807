#!/usr/bin/env bash
# GUI test of the bead editor (ctest label gui), run under xvfb-run like smoke.sh:
#   xvfb-run -a -s "-screen 0 1280x1024x24" tests/gui/editor.sh IMAGEJ_DIR OUT_DIR
# ImageJ starts as a person starts it (java -jar ij.jar, TomoDEM_.jar in its plugins folder);
# editor.ijm generates a phantom, runs Segment Beads and opens Edit Beads on the slice of a
# flagged bead. Then, with xdotool as a person would: click the bead (selects it), press s
# (split it into 2; where this build has no native split, the error dialog that says so is
# photographed and dismissed, and the bead is fixed by Delete instead), press ctrl-s (save),
# and check the saved CSV, the journal beside it, and a screenshot (editor.png, not blank).
set -euo pipefail
ij_dir="$1"; out="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$out"; mkdir -p "$out"
java -Xmx1g -Dplugins.dir="$ij_dir" -jar /usr/share/java/ij.jar -port0 \
  -macro "$here/editor.ijm" "$out" >"$out/imagej.log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null || true' EXIT
for _ in $(seq 1 1800); do
  [[ -f "$out/ready" || -f "$out/failed" ]] && break
  kill -0 "$pid" 2>/dev/null || { echo "editor: ImageJ exited early:"; cat "$out/imagej.log"; exit 1; }
  sleep 0.1
done
[[ -f "$out/failed" ]] && { echo "editor: the macro failed: $(cat "$out/failed")"; exit 1; }
[[ -f "$out/ready" ]] || { echo "editor: ImageJ was not ready within 180 s"; cat "$out/imagej.log"; exit 1; }
read -r sx sy id csv <"$out/ready" || true  # no newline at its end
echo "editor: flagged bead $id at screen ($sx, $sy) in $csv"
before=$(( $(wc -l <"$csv") - 1 ))
# The Log and the Beads table may cover the image with no window manager: move them away.
for w in Log Beads; do
  for wid in $(xdotool search --name "^$w\$" 2>/dev/null || true); do xdotool windowmove "$wid" 900 600 || true; done
done
sleep 0.5
image=$(xdotool search --name 'tomogram.tif' | head -1)
xdotool windowfocus --sync "$image" || true
xdotool mousemove "$sx" "$sy" click 1
sleep 0.5
import -window root "$out/selected.png"
xdotool key s
sleep 2
split_dialog=$(xdotool search --name '^Edit Beads$' 2>/dev/null | head -1 || true)
if [[ -n "$split_dialog" ]]; then
  import -window root "$out/split_unavailable.png"
  echo "editor: split is unavailable in this build (dialog photographed); fixing the bead by Delete"
  # Its OK button, at the middle of the bottom edge, as a person would click it.
  eval "$(xdotool getwindowgeometry --shell "$split_dialog")"
  xdotool mousemove $((X + WIDTH / 2)) $((Y + HEIGHT - 16)) click 1
  sleep 0.3
  xdotool search --name '^Edit Beads$' >/dev/null 2>&1 && xdotool windowfocus --sync "$split_dialog" key Return
  for _ in $(seq 1 30); do xdotool search --name '^Edit Beads$' >/dev/null 2>&1 || break; sleep 0.1; done
  sleep 0.5
  xdotool windowfocus --sync "$image" || true
  xdotool mousemove "$sx" "$sy" click 1
  sleep 0.5
  xdotool key Delete
  sleep 0.5
  import -window root "$out/deleted.png"
  expect=$((before - 1)); how="deleted"
else
  expect=$((before + 1)); how="split into 2"
fi
sleep 0.5
xdotool key ctrl+s
for _ in $(seq 1 50); do
  now=$(( $(wc -l <"$csv") - 1 ))
  [[ "$now" == "$expect" ]] && break
  sleep 0.1
done
now=$(( $(wc -l <"$csv") - 1 ))
[[ "$now" == "$expect" ]] || { echo "editor: saved $now beads, expected $expect ($how bead $id)"; cat "$out/imagej.log"; exit 1; }
if [[ "$how" == "deleted" ]]; then
  ! grep -q "^$id," "$csv" || { echo "editor: bead $id is still in the saved list"; exit 1; }
else
  [[ $(grep -c ',split' "$csv") -ge 2 ]] || { echo "editor: the saved list has no split beads"; exit 1; }
fi
journal="${csv%.csv}.edits.jsonl"
grep -q '"action":"saved"' "$journal" || { echo "editor: the journal has no save mark"; exit 1; }
shot="$out/editor.png"
import -window root "$shot"
colors=$(identify -format '%k' "$shot")
(( colors >= 32 )) || { echo "editor: the screenshot looks blank ($colors colours)"; exit 1; }
kill -0 "$pid" 2>/dev/null || { echo "editor: ImageJ died"; exit 1; }
echo "editor: bead $id $how by mouse and keys, $now beads saved, journal marked, screenshot $shot ($colors colours)"
echo "editor: passed"
