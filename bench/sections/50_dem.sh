#!/usr/bin/env bash
# DEM end to end: `tomodem simulate` of two Table II scenes built on the truth
# of their phantoms (S4_5: 1105 beads; S3b_1: 1950 beads; rendered at a coarse
# 50 um voxel, which changes nothing in the beads), particle-steps per second
# at --threads 1 and 2 beside LIGGGHTS 3.8 on the same exported decks with
# mpirun -np 1 and 2; then speed against error over the time step (dt = 0.1,
# 1, 5, 10, 20 us): wall and CPU time, eta of the final state and the jam
# outcome against the dt = 0.1 us run, and e_n, t_n measured on a two-bead
# head-on impact at each dt.
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
# as the ./tomodem front door does: threads that wait at a barrier sleep
# instead of spinning (on a shared machine a spinning waiter takes a core
# from the thread it waits for)
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
export GOMP_SPINCOUNT="${GOMP_SPINCOUNT:-2000}"  # after a short spin, as the front door
echo "## DEM (\`tomodem simulate\` vs LIGGGHTS 3.8)"
echo
load_note
echo
# --quick: the protocol shortened to 0.02 s closed + 0.02 s open (4000 steps,
# set-up negligible); 0.07 + 0.23 s (30,000 steps) without it.
if ((QUICK)); then settle=0.02; open=0.02; else settle=0.07; open=0.23; fi
dt=1e-5
steps=$(awk -v a="$settle" -v b="$open" -v dt="$dt" 'BEGIN { printf "%d", (a + b) / dt + 0.5 }')
# TomoDEM's runs are short beside LIGGGHTS' set-up: 5 interleaved runs per
# thread count on a full run (one run of a noisy shared machine can be 15 %
# off), 3 with --quick
rt=$( ((QUICK)) && echo 3 || echo 5 )
d45=$(phantom_cached 4_5 4_5_v50 --voxel-um 50)
d3b=$(phantom_cached 3b_1 3b_1_v50 --voxel-um 50)
"$T" scene "$d45/truth.csv" "$d45/container.json" --preset S4_5 --out "$WORK/dem_S4_5.json" >/dev/null
"$T" scene "$d3b/truth.csv" "$d3b/container.json" --preset S3b_1 --out "$WORK/dem_S3b_1.json" >/dev/null
for sc in S4_5 S3b_1; do set_protocol "$WORK/dem_$sc.json" "$settle" "$open"; done
echo "### Particle-steps per second"
echo
echo "Scenes: S4_5 (1105 beads, e_n 0.001, t_n 0.4 ms) and S3b_1 (1950 beads, e_n 0.0011, t_n 0.7 ms), friction 0.95, dt 10 µs, settle $settle s closed + open $open s ($steps steps)$( ((QUICK)) && echo '; --quick shortens the protocol (0.07 + 0.23 s without it)')."
echo
mpi=(mpirun --allow-run-as-root --oversubscribe)
have_lig=0
command -v liggghts >/dev/null && command -v mpirun >/dev/null && have_lig=1
echo "| scene | engine | threads / ranks | runs | median wall (s) | median CPU (s) | integration loop (s) | particle-steps/s (loop wall) | particle-steps per CPU s | LIGGGHTS / TomoDEM, loop | peak RSS (MB) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
same_bytes=""
for sc in S4_5 S3b_1; do
  scene="$WORK/dem_$sc.json"
  n=$(/usr/bin/python3 -c 'import csv,json,os,sys; s=json.load(open(sys.argv[1])); print(sum(1 for _ in csv.DictReader(open(os.path.join(os.path.dirname(sys.argv[1]), s["beads_csv"])))))' "$scene")
  ps=$((n * steps))
  declare -A wall=() cpu=() loop=() rss=()
  # a scratch folder may hold an earlier run's files (5 runs in full mode, 3
  # with --quick): the medians below must see only this run's
  rm -f "$WORK/dem_${sc}"_t[12].[0-9]*.* "$WORK/dem_${sc}_pair".[0-9]*.*
  # TomoDEM, 1 and 2 threads interleaved run by run, medians
  for ((k = 1; k <= rt; k++)); do
    for th in 1 2; do dem_run "$WORK/dem_${sc}" "$k" "$scene" "$th"; done
    # The machine's own two-core ceiling, measured beside them: the one-thread
    # run twice at once, one per core. On a VM whose two cores share a
    # physical core or a host's power budget, each run slows, and no program
    # can gain more from its second thread than this pair gains together.
    o="$WORK/dem_${sc}_pair"; rm -rf "$o.a" "$o.b"
    taskset -c 0 "$T" simulate "$scene" --out "$o.a" --threads 1 --energy-every-s 1 >/dev/null 2>&1 &
    taskset -c 1 "$T" simulate "$scene" --out "$o.b" --threads 1 --energy-every-s 1 >/dev/null 2>&1
    wait
    awk -v a="$(json_get "$o.a/summary.json" wall_s)" -v b="$(json_get "$o.b/summary.json" wall_s)" \
      'BEGIN { print (a > b ? a : b) }' >"$o.$k.loop"
  done
  loop[pair]=$(cat "$WORK/dem_${sc}_pair".[0-9]*.loop | median)
  dem_medians "$WORK/dem_${sc}"
  cmp -s "$WORK/dem_${sc}_t1/final.csv" "$WORK/dem_${sc}_t2/final.csv" && same_bytes="$same_bytes $sc:same" || same_bytes="$same_bytes $sc:DIFFERENT"
  lig=$have_lig
  if ((lig)); then
    "$T" export-liggghts "$scene" --out "$WORK/lig_$sc" --time-step-s "$dt" >/dev/null 2>&1 || lig=0
  fi
  if ((lig)); then
    for np in 1 2; do
      rm -rf "$WORK/lig_$sc/post"; mkdir -p "$WORK/lig_$sc/post"
      # one run each: LIGGGHTS' set-up (hundreds of atom types) is long and the same every run
      if (cd "$WORK/lig_$sc" && measure "$WORK/lig_${sc}_np$np" timeout 600 "${mpi[@]}" -np "$np" liggghts -in in.liggghts -log none); then
        wall[l$np]=$(cat "$WORK/lig_${sc}_np$np.wall")
        cpu[l$np]=$(cpu_of "$WORK/lig_${sc}_np$np")
        rss[l$np]=$(cat "$WORK/lig_${sc}_np$np.rss")
        # LIGGGHTS' own "Loop time" lines: the integration alone, summed over the runs of the deck
        loop[l$np]=$(awk '/^Loop time of/ {s += $4} END {print s}' "$WORK/lig_${sc}_np$np.stdout")
      else echo "LIGGGHTS -np $np on $sc failed or ran past 600 s (oversubscribed MPI ranks busy-wait)." >>"$WORK/dem_lig_notes.txt"; fi
    done
  fi
  for th in 1 2; do
    rl=""; [[ -n "${loop[l$th]:-}" ]] && rl=$(ratio "${loop[l$th]}" "${loop[t$th]}")
    dem_row "$sc" "$n" "$th" "$rt" "$ps" "$rl"
  done
  awk -v sc="$sc" -v t1="${loop[t1]}" -v t2="${loop[t2]}" -v tp="${loop[pair]}" -v rt="$rt" 'BEGIN {
    printf "%s two-core ceiling: two one-thread runs at once (one per core) took %.3g s (the slower; median of %d), against %.3g s alone: this machine gave its two cores together %.2fx one core'"'"'s throughput, against TomoDEM'"'"'s 2-thread speed-up of %.2fx.\n", sc, tp, rt, t1, 2 * t1 / tp, t1 / t2
  }' >>"$WORK/dem_ceiling_notes.txt"
  if ((lig)); then
    for np in 1 2; do
      [[ -n "${loop[l$np]:-}" ]] || continue
      printf '| %s | LIGGGHTS 3.8 (mpirun) | %s | 1 | %s | %s | %.3g | %.3g M | (set-up included: %.3g M) | 1 | %s (rank 0) |\n' "$sc" "$np" \
        "${wall[l$np]}" "${cpu[l$np]}" "${loop[l$np]}" \
        "$(awk -v p="$ps" -v w="${loop[l$np]}" 'BEGIN { print p / w / 1e6 }')" \
        "$(awk -v p="$ps" -v w="${cpu[l$np]}" 'BEGIN { print p / w / 1e6 }')" "${rss[l$np]}"
    done
    [[ -s "$WORK/lig_$sc/post/final.dump" ]] && "$T" import-liggghts "$WORK/lig_$sc/post/final.dump" --out "$WORK/lig_${sc}_final.csv" >/dev/null 2>&1 \
      && "$T" compare "$WORK/dem_${sc}_t1/final.csv" "$WORK/lig_${sc}_final.csv" --pair id --json "$WORK/lig_${sc}_cmp.json" >/dev/null 2>&1 \
      && echo "$sc final state, TomoDEM vs LIGGGHTS by id: eta $(printf '%.1f' "$(json_get "$WORK/lig_${sc}_cmp.json" eta_um)") µm, median displacement $(printf '%.2f' "$(json_get "$WORK/lig_${sc}_cmp.json" median_displacement_um)") µm over $(json_get "$WORK/lig_${sc}_cmp.json" matched) beads." >>"$WORK/dem_lig_notes.txt"
  fi
done
echo
echo "Particle-steps = beads in the scene × steps, the same count for both engines (TomoDEM integrates only the free beads; immobilised and discharged ones cost it nothing). Loop: the integration alone (TomoDEM's summary.json \`wall_s\`, LIGGGHTS' \"Loop time\" lines); CPU: user + sys of the whole process from getrusage (\`/usr/bin/time\`; with 2 threads the two threads' sum, so per-CPU-second figures measure efficiency and loop wall figures the speed-up). LIGGGHTS / TomoDEM > 1: TomoDEM faster. TomoDEM: $rt interleaved runs per thread count, medians; LIGGGHTS runs once (its set-up, pair tables of hundreds of atom types and STL meshes, dominates its wall and CPU time)."
if [[ -s "$WORK/dem_ceiling_notes.txt" ]]; then echo; sed 's/$/\n/' "$WORK/dem_ceiling_notes.txt"; rm -f "$WORK/dem_ceiling_notes.txt"; fi
if [[ -s "$WORK/dem_lig_notes.txt" ]]; then echo; cat "$WORK/dem_lig_notes.txt"; echo "(Different integrators: docs/validation-liggghts.md.)"; rm -f "$WORK/dem_lig_notes.txt"; fi
((have_lig)) || { echo; echo "LIGGGHTS peer not run: \`liggghts\` / \`mpirun\` missing."; }
echo
echo "final.csv with --threads 1 and 2:$(for x in $same_bytes; do echo -n " ${x%%:*} ${x#*:},"; done | sed 's/,$//') bytes."
echo

# ---- speed against error over the time step ----
# The reference is the finest step, dt = 0.1 us, never dropped. --quick: the
# 'small' phantom (about 300 beads) under the S4_5 law, 0.01 s closed + 0.05 s
# open (jam decided over the last 20 ms); without --quick: the S4_5 scene, full protocol.
if ((QUICK)); then
  ds=$(phantom_cached small small_v50 --voxel-um 50)
  "$T" scene "$ds/truth.csv" "$ds/container.json" --preset S4_5 --out "$WORK/dem_dt_scene.json" >/dev/null
  set_protocol "$WORK/dem_dt_scene.json" 0.01 0.05
  dtdesc="the \`small\` phantom's $(($(wc -l <"$ds/truth.csv") - 1)) beads under the S4_5 law (e_n 0.001, t_n 0.4 ms, friction 0.95), 0.01 s closed + 0.05 s open (--quick)"
else
  cp "$WORK/dem_S4_5.json" "$WORK/dem_dt_scene.json"
  set_protocol "$WORK/dem_dt_scene.json" 0.07 0.23
  dtdesc="the S4_5 scene (1105 beads), 0.07 s closed + 0.23 s open"
fi
impact_scene "$WORK/dem_dt_scene.json" "$WORK/dem_impact"
echo "### Speed against error over the time step"
echo
echo "Scene: $dtdesc. Every run --threads 1 with \`--allow-large-time-step\` (so 20 µs runs for S4_5, whose largest stable step is 23.5 µs; it would run anyway). eta = sqrt(sum |x_ref - x|²) over beads paired by id (eq. 7) against the dt = 0.1 µs run; e_n and t_n measured on a two-bead head-on impact (250 and 325 µm beads at 0.3 m/s, gap not a whole number of steps) at the same dt: requested e_n $(json_get "$WORK/dem_impact/scene.json" material | /usr/bin/python3 -c 'import sys,ast; m=ast.literal_eval(sys.stdin.read()); print(m["restitution"], "and t_n", 1e3*m["contact_time_s"], "ms")')."
echo
echo "| dt (µs) | steps | wall (s) | CPU (s) | eta vs dt 0.1 µs (µm) | median displacement vs dt 0.1 µs (µm) | discharged | jammed | two-bead e_n | two-bead t_n (ms) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
e_req=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["material"]["restitution"])' "$WORK/dem_impact/scene.json")
t_req=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["material"]["contact_time_s"])' "$WORK/dem_impact/scene.json")
ref=""
for u in 0.1 1 5 10 20; do
  o="$WORK/dem_dt$u"; rm -rf "$o" "$o.imp"
  s=$(awk -v u="$u" 'BEGIN { printf "%.10g", u * 1e-6 }')
  measure "$o" "$T" simulate "$WORK/dem_dt_scene.json" --out "$o" --threads 1 --time-step-s "$s" --allow-large-time-step --energy-every-s 1
  [[ -z "$ref" ]] && ref="$o"
  "$T" compare "$ref/final.csv" "$o/final.csv" --pair id --json "$o.cmp.json" >/dev/null
  "$T" simulate "$WORK/dem_impact/scene.json" --out "$o.imp" --threads 1 --time-step-s "$s" --allow-large-time-step --energy-every-s 1 >/dev/null
  read -r en tn < <(impact "$o.imp" "$e_req" "$t_req")
  printf '| %s | %s | %s | %s | %.2f | %.3f | %s | %s | %s | %s |\n' "$u" "$(json_get "$o/summary.json" steps)" "$(cat "$o.wall")" "$(cpu_of "$o")" \
    "$(json_get "$o.cmp.json" eta_um)" "$(json_get "$o.cmp.json" median_displacement_um)" \
    "$(json_get "$o/summary.json" discharged)" "$(json_get "$o/summary.json" jammed)" "${en/(/ (}" "${tn/(/ (}"
done
echo
echo "Single runs (the dt = 0.1 µs one is the reference, so its eta is 0 by construction); e_n, t_n with their relative error against the requested values in brackets (TomoDEM integrates each contact's spring-dashpot exactly over a step, so they hold at every dt; plain velocity Verlet, as in LIGGGHTS and LAMMPS, gives e_n 3e-5 and t_n 0.96 ms at 10 µs for the paper's 0.0011 / 0.7 ms: docs/validation.md). The flow through the hole is chaotic: runs that differ in the last bits part ways once beads discharge, so eta measures that divergence as much as the step's error; the jam outcome and the number discharged are the robust comparison."
