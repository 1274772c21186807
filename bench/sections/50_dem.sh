#!/usr/bin/env bash
# DEM end to end: `tomodem simulate` of the S4_5 scene (Table II) built on the
# truth of a 4_5 phantom (1105 beads; rendered at a coarse 50 um voxel, which
# changes nothing in the beads), particle-steps per second at --threads 1 and 2,
# LIGGGHTS 3.8 on the same exported deck with mpirun -np 1 and 2 side by side,
# and speed against error over the time step (eta by id against the finest run).
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
echo "## DEM (\`tomodem simulate\` vs LIGGGHTS 3.8)"
echo
load_note
echo
d=$(phantom_cached 4_5 4_5_v50 --voxel-um 50)
"$T" scene "$d/truth.csv" "$d/container.json" --preset S4_5 --out "$WORK/dem_scene.json" >/dev/null
# --quick: the protocol's two phases shortened to 0.5 ms each (same beads, same law)
if ((QUICK)); then settle=0.0005; open=0.0005; else settle=0.07; open=0.23; fi
/usr/bin/python3 - "$WORK/dem_scene.json" "$settle" "$open" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["phases"][0]["duration_s"], s["phases"][1]["duration_s"] = float(sys.argv[2]), float(sys.argv[3])
s["snapshot_every_s"] = float(sys.argv[2]) + float(sys.argv[3])
json.dump(s, open(sys.argv[1], "w"), indent=1)
PY
n=$(($(wc -l <"$d/truth.csv") - 1))
dt=1e-5
steps=$(awk -v a="$settle" -v b="$open" -v dt="$dt" 'BEGIN { printf "%d", (a + b) / dt + 0.5 }')
echo "Scene: $n beads, S4_5 (e_n 0.001, t_n 0.4 ms, friction 0.95), dt 10 µs, settle $settle s closed + open $open s ($steps steps)$( ((QUICK)) && echo '; --quick shortens the protocol (0.07 + 0.23 s without it)')."
echo
r=$( ((QUICK)) && reps short || reps long )
echo "| engine | threads / ranks | runs | median wall (s) | integration loop (s) | particle-steps/s (loop) | LIGGGHTS / TomoDEM, wall | LIGGGHTS / TomoDEM, loop | peak RSS (MB) |"
echo "|---|---|---|---|---|---|---|---|---|"
declare -A wall loop
for th in 1 2; do
  rm -rf "$WORK/dem_t$th"
  repeat "$r" "$WORK/dem_t$th" "$T" simulate "$WORK/dem_scene.json" --out "$WORK/dem_t$th" --threads "$th" --energy-every-s 1
  wall[t$th]=$(cat "$WORK/dem_t$th.wall")
  loop[t$th]=$(json_get "$WORK/dem_t$th/summary.json" wall_s)
done
lig=0
if command -v liggghts >/dev/null && command -v mpirun >/dev/null; then
  "$T" export-liggghts "$WORK/dem_scene.json" --out "$WORK/lig" --time-step-s "$dt" >/dev/null 2>&1 && lig=1
fi
mpi=(mpirun --allow-run-as-root --oversubscribe)
if ((lig)); then
  for np in 1 2; do
    rm -rf "$WORK/lig/post"; mkdir -p "$WORK/lig/post"
    # one run each: LIGGGHTS' set-up (hundreds of atom types) takes most of a short run
    if (cd "$WORK/lig" && repeat 1 "$WORK/lig_np$np" timeout 240 "${mpi[@]}" -np "$np" liggghts -in in.liggghts -log none); then
      wall[l$np]=$(cat "$WORK/lig_np$np.wall")
      # LIGGGHTS' own "Loop time" lines: the integration alone, summed over the runs of the deck
      loop[l$np]=$(awk '/^Loop time of/ {s += $4} END {print s}' "$WORK/lig_np$np.1.stdout")
    else lig=0; fi
  done
fi
for th in 1 2; do
  w=${wall[t$th]}
  lp=${loop[t$th]}
  rw=""; rl=""; ((lig)) && { rw=$(ratio "${wall[l$th]}" "$w"); rl=$(ratio "${loop[l$th]}" "$lp"); }
  echo "| tomodem simulate | $th | $r | $w | $(printf '%.3g' "$lp") | $(awk -v n="$n" -v s="$steps" -v w="$lp" 'BEGIN { printf "%.3g", n * s / w }') | $rw | $rl | $(cat "$WORK/dem_t$th.rss") |"
done
if ((lig)); then
  for np in 1 2; do
    w=${wall[l$np]}
    lp=${loop[l$np]}
    echo "| LIGGGHTS 3.8 (mpirun) | $np | 1 | $w | $(printf '%.3g' "$lp") | $(awk -v n="$n" -v s="$steps" -v w="$lp" 'BEGIN { printf "%.3g", n * s / w }') | 1 | 1 | $(cat "$WORK/lig_np$np.rss") (rank 0) |"
  done
  "$T" import-liggghts "$WORK/lig/post/final.dump" --out "$WORK/lig_final.csv" >/dev/null 2>&1 \
    && "$T" compare "$WORK/dem_t1/final.csv" "$WORK/lig_final.csv" --pair id --json "$WORK/lig_cmp.json" >/dev/null 2>&1 \
    && { echo; echo "Final state, TomoDEM vs LIGGGHTS by id: eta $(printf '%.1f' "$(json_get "$WORK/lig_cmp.json" eta_um)") µm, median displacement $(printf '%.2f' "$(json_get "$WORK/lig_cmp.json" median_displacement_um)") µm over $(json_get "$WORK/lig_cmp.json" matched) beads (different integrators: docs/validation-liggghts.md)."; }
  echo
  echo "Ratios: LIGGGHTS / TomoDEM at the same thread / rank count (> 1: TomoDEM faster). Wall is the whole process (LIGGGHTS: deck, STL meshes, pair tables of every atom type, dumps; TomoDEM: scene, CSVs, energy log); loop is the integration alone (LIGGGHTS' \"Loop time\" lines, TomoDEM's summary.json wall_s). LIGGGHTS runs once (its set-up dominates a short run), TomoDEM $r times (median)."
else
  echo; echo "LIGGGHTS peer not run: \`liggghts\` / \`mpirun\` missing or the export failed."
fi
if cmp -s "$WORK/dem_t1/final.csv" "$WORK/dem_t2/final.csv"; then echo; echo "final.csv with --threads 1 and 2: identical bytes."; else echo; echo "**final.csv differs between --threads 1 and 2.**"; fi
echo
# speed against error over the time step; the finest is the reference
dts="1 5 10 20"; ((QUICK)) || dts="0.1 $dts"
ref=""
echo "| dt (µs) | steps | wall (s) | eta vs finest (µm) | median displacement vs finest (µm) | discharged | jammed |"
echo "|---|---|---|---|---|---|---|"
for u in $dts; do
  o="$WORK/dem_dt$u"; rm -rf "$o"
  s=$(awk -v u="$u" 'BEGIN { printf "%.10g", u * 1e-6 }')
  measure "$o" "$T" simulate "$WORK/dem_scene.json" --out "$o" --threads 1 --time-step-s "$s" --allow-large-time-step --energy-every-s 1
  [[ -z "$ref" ]] && ref="$o"
  "$T" compare "$ref/final.csv" "$o/final.csv" --pair id --json "$o.cmp.json" >/dev/null
  printf '| %s | %s | %s | %.2f | %.3f | %s | %s |\n' "$u" "$(json_get "$o/summary.json" steps)" "$(cat "$o.wall")" \
    "$(json_get "$o.cmp.json" eta_um)" "$(json_get "$o.cmp.json" median_displacement_um)" \
    "$(json_get "$o/summary.json" discharged)" "$(json_get "$o/summary.json" jammed)"
done
echo
echo "Single runs, --threads 1, \`--allow-large-time-step\` so every step runs; eta = sqrt(sum |x_ref - x|^2) over beads paired by id (eq. 7)$( ((QUICK)) && echo '; with the shortened --quick protocol nothing discharges and jam is not decided (jammed needs the last 20 ms open)')."
