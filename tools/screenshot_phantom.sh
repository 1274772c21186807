#!/usr/bin/env bash
# Takes the ImageJ screenshot of docs/phantom.md: the mid slice of the medium
# phantom (seed 1) in ImageJ with the TomoDEM plugins, under a virtual screen.
#   tools/screenshot_phantom.sh [OUT.png]
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="$(realpath -m "${1:-$ROOT/docs/images/phantom_medium_imagej_screenshot.png}")"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
"$ROOT/build/bin/tomodem" phantom --preset medium --seed 1 --out "$WORK/medium" >/dev/null
cat >"$WORK/show.sh" <<SH
#!/usr/bin/env bash
java -Dplugins.dir="$ROOT/build/imagej" -jar /usr/share/java/ij.jar -port0 \
  -eval 'open("$WORK/medium/tomogram.tif"); setSlice(round(nSlices/2)); run("Set... ", "zoom=300"); setLocation(0, 100);' &
pid=\$!
sleep 12
import -window root "$OUT"
kill \$pid
SH
chmod +x "$WORK/show.sh"
timeout 90 xvfb-run -a -s "-screen 0 900x900x24" "$WORK/show.sh"
echo "wrote $OUT"
