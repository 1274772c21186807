#!/usr/bin/env bash
# GUI smoke test (ctest label gui): ImageJ started as a person starts it
# (java -jar ij.jar, TomoDEM_.jar only in its plugins folder, so the native
# library comes out of the jar through ImageJ's plugin class loader), on a
# virtual screen. smoke.ijm opens a calibrated stack with Open Tomograph and
# opens About TomoDEM; then this script checks both windows exist, takes a
# screenshot of the whole screen with `import -window root` and checks it is not
# blank. Then Open Tomograph runs on a corrupt file through its dialog (Enter is
# clicked with xdotool): an error dialog titled "Open Tomograph" must appear
# (error.png), and after it is dismissed the same ImageJ must still be running.
# Keys sent with xdotool do not reach Java's dialogs without a window manager;
# clicks do, so the buttons are clicked where ImageJ puts them (GenericDialog:
# OK rightmost at the bottom; IJ.error: OK centred at the bottom).
# It starts its own Xvfb:
#   tests/gui/smoke.sh IMAGEJ_DIR OUT_DIR
set -euo pipefail
if [[ -z "${TOMODEM_SMOKE_ON_XVFB:-}" ]]; then
  # Own virtual screen, from a random display number (parallel xvfb-run -a race).
  # and our own X authority file (xvfb-run exits 5 when it cannot remove its own).
  auth="$(mktemp -t tomodem-xauth.XXXXXX)"
  rc=0
  env TOMODEM_SMOKE_ON_XVFB=1 xvfb-run -a -n $((100 + RANDOM % 800)) -f "$auth" \
    -s "-screen 0 1280x1024x24" "$0" "$@" || rc=$?
  rm -f "$auth"
  exit "$rc"
fi
ij_dir="$1"; out="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$out"; mkdir -p "$out"
printf 'II*\0this is not a complete TIFF file' >"$out/corrupt.tif"

java -Xmx512m -Dplugins.dir="$ij_dir" -jar /usr/share/java/ij.jar -port0 \
  -macro "$here/smoke.ijm" "$out" >"$out/imagej.log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null || true' EXIT

for _ in $(seq 1 600); do
  [[ -f "$out/ready" || -f "$out/failed" ]] && break
  kill -0 "$pid" 2>/dev/null || { echo "smoke: ImageJ exited early:"; cat "$out/imagej.log"; exit 1; }
  sleep 0.1
done
if [[ -f "$out/failed" ]]; then echo "smoke: the macro failed: $(cat "$out/failed")"; exit 1; fi
[[ -f "$out/ready" ]] || { echo "smoke: no answer from ImageJ within 60 s"; cat "$out/imagej.log"; exit 1; }
echo "smoke: $(cat "$out/ready")"
sleep 1  # let the windows paint

for title in "smoke.tif" "About TomoDEM"; do
  if ! xdotool search --name "$title" >/dev/null; then
    echo "smoke: no window named '$title'"; xdotool search --name '.' getwindowname %@ || true; exit 1
  fi
done
echo "smoke: windows: $(xdotool search --name '.' getwindowname %@ 2>/dev/null | grep -v '^sun-awt' | sort -u | paste -sd '|')"

shot="$out/screenshot.png"
import -window root "$shot"
colors=$(identify -format '%k' "$shot")
spread=$(convert "$shot" -colorspace Gray -format '%[fx:standard_deviation]' info:)
echo "smoke: screenshot $shot: $colors colours, grey standard deviation $spread"
# A blank (black) virtual screen has one colour and no spread; ImageJ's window,
# the ball and the About text give hundreds of colours.
if (( colors < 32 )) || ! awk -v s="$spread" 'BEGIN { exit !(s > 0.05) }'; then
  echo "smoke: the screenshot looks blank"; exit 1
fi

# Windows titled exactly "Open Tomograph": first the command's dialog, then the
# error dialog that replaces it.
dialogs() { xdotool search --name '^Open Tomograph$' 2>/dev/null || true; }
wait_for() {  # wait_for SECONDS CONDITION...
  local n=$(( $1 * 10 )); shift
  for _ in $(seq 1 "$n"); do "$@" && return 0; sleep 0.1; done
  return 1
}
have_dialog() { [[ -n "$(dialogs)" ]]; }
wait_for 20 have_dialog || { echo "smoke: Open Tomograph showed no dialog"; exit 1; }
dialog=$(dialogs | head -1)
sleep 0.5
click_at() {  # click_at WINDOW X Y: X and Y relative to the window, arithmetic on WIDTH and HEIGHT
  local WIDTH HEIGHT X Y SCREEN WINDOW
  eval "$(xdotool getwindowgeometry --shell "$1")"
  xdotool mousemove --window "$1" $(( $2 )) $(( $3 )) click 1
}
click_at "$dialog" 'WIDTH - 38' 'HEIGHT - 22'
error_shown() { local d; d=$(dialogs | grep -vx "$dialog" | head -1); [[ -n "$d" ]] && echo "$d" >"$out/error_window"; }
wait_for 20 error_shown || { echo "smoke: no error dialog after opening corrupt.tif"; exit 1; }
sleep 0.5
import -window root "$out/error.png"
echo "smoke: error dialog shown for corrupt.tif ($out/error.png)"
click_at "$(cat "$out/error_window")" 'WIDTH / 2' 'HEIGHT - 20'
gone() { ! xdotool search --name '^Open Tomograph$' >/dev/null 2>&1; }
wait_for 10 gone || { echo "smoke: the error dialog did not close"; exit 1; }
sleep 0.5
kill -0 "$pid" 2>/dev/null || { echo "smoke: ImageJ died after the error"; cat "$out/imagej.log"; exit 1; }
xdotool search --name '^ImageJ$' >/dev/null || { echo "smoke: the ImageJ window is gone after the error"; exit 1; }
echo "smoke: ImageJ carries on after the error$( [[ -f "$out/after_error" ]] && echo ' (the macro went on too)')"
echo "smoke: passed"
