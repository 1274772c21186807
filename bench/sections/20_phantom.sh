#!/usr/bin/env bash
# Phantom generation end to end through the CLI: wall time and peak RSS of the
# presets tiny, small, medium (and the full-size 4_5 without --quick).
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
echo "## Phantom generation (\`tomodem phantom\`)"
echo
load_note
echo
presets="tiny small medium"
((QUICK)) || presets="$presets 4_5"
echo "| preset | beads | grid (voxels) | runs | median wall (s) | median CPU (s) | CPU use | median peak RSS (MB) | tomogram size (MB) |"
echo "|---|---|---|---|---|---|---|---|---|"
for p in $presets; do
  case $p in tiny) n=3 ;; small) n=$( ((QUICK)) && echo 1 || echo 3 ) ;; *) n=1 ;; esac
  d="$WORK/phantom_$p"
  rm -rf "$d"
  repeat "$n" "$WORK/ph_$p" "$T" phantom --preset "$p" --seed 1 --out "$d"
  beads=$(($(wc -l <"$d/truth.csv") - 1))
  grid=$(/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); g=d.get("grid") or d.get("dims") or [d.get("nx"),d.get("ny"),d.get("nz")]; print(" x ".join(str(v) for v in g))' "$d/params.json" 2>/dev/null || echo "?")
  size=$(du -m "$d/tomogram.tif" | cut -f1)
  # CPU seconds (user + system) of each run, median; CPU use = CPU / wall, which
  # shows how much of the 2 cores the run got on the shared machine
  cpu=$(for f in "$WORK/ph_$p".[0-9]*.time; do awk -F': ' '/User time|System time/ {s += $2} END {print s}' "$f"; done | median)
  use=$(awk -v c="$cpu" -v w="$(cat "$WORK/ph_$p.wall")" 'BEGIN { if (w > 0) printf "%.0f %%", 100 * c / w; else print "n/a" }')
  echo "| $p | $beads | $grid | $n | $(cat "$WORK/ph_$p.wall") | $cpu | $use | $(cat "$WORK/ph_$p.rss") | $size |"
  # later sections reuse these bytes (same seed, same binary)
  mkdir -p "$WORK/phantoms"; rm -rf "$WORK/phantoms/$p"; mv "$d" "$WORK/phantoms/$p"
done
((QUICK)) && { echo; echo "The full-size 4_5 preset (1599 x 1599 x ~2115, 5.4 GB) runs only without --quick."; }
echo
echo "Peak RSS stays far below the tomogram size for the large presets: the phantom is rendered slab by slab."
echo "CPU use above 100 % means both cores worked; on this shared machine a run gets what the other jobs leave, so CPU seconds are the figure that carries to an idle machine (wall there is about CPU / 2 with --threads 2)."
