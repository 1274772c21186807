#!/usr/bin/env bash
# DEM peer: LAMMPS (Debian's `lmp`, GRANULAR package) on the two Table II
# scenes of section 50 (S4_5: 1105 beads; S3b_1: 1950 beads; phantoms at a
# coarse 50 um voxel, which changes nothing in the beads), through the deck of
# bench/peers/lammps_deck.py (docs/validation-lammps.md): particle-steps per
# second of LAMMPS on 1 and 2 MPI ranks beside `tomodem simulate --threads 1`
# and 2 (interleaved, medians), the final states side by side (discharged,
# jammed, eta by id), then e_n and t_n of a two-bead head-on impact at
# dt = 0.1, 1 and 10 us under both laws in both engines.
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
PEERS="$ROOT/bench/peers"
# as the ./tomodem front door does (section 50): threads waiting at a barrier
# sleep after a short spin instead of taking a core from the thread they wait for
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
export GOMP_SPINCOUNT="${GOMP_SPINCOUNT:-2000}"
echo "## DEM peer: LAMMPS"
echo
load_note
echo
if ! command -v lmp >/dev/null; then
  echo "LAMMPS peer not run: \`lmp\` missing (Debian: \`apt-get install lammps\`)."
  exit 0
fi
have_mpi=0
command -v mpirun >/dev/null && have_mpi=1
mpi=(mpirun --allow-run-as-root --oversubscribe)
# --quick: 0.02 s closed + 0.02 s open (4000 steps) and one run each; 0.07 + 0.23 s (30,000 steps) and 3 TomoDEM runs per thread count without it
if ((QUICK)); then settle=0.02; open=0.02; rt=1; else settle=0.07; open=0.23; rt=3; fi
dt=1e-5
steps=$(awk -v a="$settle" -v b="$open" -v dt="$dt" 'BEGIN { printf "%d", (a + b) / dt + 0.5 }')
d45=$(phantom_cached 4_5 4_5_v50 --voxel-um 50)
d3b=$(phantom_cached 3b_1 3b_1_v50 --voxel-um 50)
"$T" scene "$d45/truth.csv" "$d45/container.json" --preset S4_5 --out "$WORK/lmp_dem_S4_5.json" >/dev/null
"$T" scene "$d3b/truth.csv" "$d3b/container.json" --preset S3b_1 --out "$WORK/lmp_dem_S3b_1.json" >/dev/null
for sc in S4_5 S3b_1; do set_protocol "$WORK/lmp_dem_$sc.json" "$settle" "$open"; done
notes="$WORK/lmp_notes.txt"
: >"$notes"
states="$WORK/lmp_states.md"
: >"$states"

echo "### Particle-steps per second"
echo
echo "Scenes: S4_5 (1105 beads, e_n 0.001, t_n 0.4 ms) and S3b_1 (1950 beads, e_n 0.0011, t_n 0.7 ms), friction 0.95, dt 10 µs, settle $settle s closed + open $open s ($steps steps)$( ((QUICK)) && echo '; --quick shortens the protocol (0.07 + 0.23 s without it)'). LAMMPS: \`bench/peers/lammps_deck.py\`'s deck (one atom type, pair gran/hooke/history, region walls; docs/validation-lammps.md)."
echo
echo "| scene | engine | threads / ranks | runs | median wall (s) | median CPU (s) | integration loop (s) | particle-steps/s (loop wall) | particle-steps per CPU s | LAMMPS / TomoDEM, loop | peak RSS (MB) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
# LAMMPS on one rank once per round of TomoDEM's interleaved runs (medians,
# as TomoDEM's: one LAMMPS run moved its ratio by a quarter from one bench to
# the next), on two ranks in the first round only (its set-up is short, but
# a full run is long beside TomoDEM's); each between TomoDEM's runs, so that
# both see the same load
lammps_run() {  # lammps_run NP K: uses the loop's sc, n, deck; adds to walls[lNP] ...; the first run fills disch[lNP] jam[lNP]
  local np="$1" k="$2" o="$WORK/lmp_${sc}_np$1"
  ((k > 1)) && o="$o.run$k"
  local cmd=(lmp)
  ((np > 1 || have_mpi)) && cmd=("${mpi[@]}" -np "$np" lmp)
  rm -rf "$deck/post"; mkdir -p "$deck/post"
  if (cd "$deck" && measure "$o" timeout 600 "${cmd[@]}" -in in.lammps -log none) && grep -q '^BEADS_LEFT' "$o.stdout"; then
    walls[l$np]+=" $(cat "$o.wall")"; cpus[l$np]+=" $(cpu_of "$o")"; rsss[l$np]+=" $(cat "$o.rss")"
    # LAMMPS' own "Loop time" lines: the integration alone, summed over the runs of the deck
    loops[l$np]+=" $(awk '/^Loop time of/ {s += $4} END {print s}' "$o.stdout")"
    runs[l$np]=$((${runs[l$np]:-0} + 1))
    ((k > 1)) && return 0
    disch[l$np]=$((n - $(awk '/^BEADS_LEFT/ {print $2}' "$o.stdout")))
    # jammed as TomoDEM's summary (docs/dem.md): over the last 20 ms no bead left and none faster than 1 mm/s
    jam[l$np]=$(awk '/^JAM_WINDOW start/ {a = $4} /^JAM_WINDOW end/ {b = $4; v = $6} END { if (a == "" || b == "") print "n/a"; else print (a == b && v < 1e-3) ? "true" : "false" }' "$o.stdout")
    cp "$deck/post/final.dump" "$o.final.dump"
    /usr/bin/python3 "$PEERS/lammps_deck.py" --to-csv "$o.final.dump" "$o.final.csv" --frame "$deck/frame.json" >/dev/null
  else
    echo "LAMMPS -np $np on $sc failed or ran past 600 s: $(tail -1 "$o.stdout" 2>/dev/null)" >>"$notes"
  fi
}
for sc in S4_5 S3b_1; do
  scene="$WORK/lmp_dem_$sc.json"
  n=$(/usr/bin/python3 -c 'import csv,json,os,sys; s=json.load(open(sys.argv[1])); print(sum(1 for _ in csv.DictReader(open(os.path.join(os.path.dirname(sys.argv[1]), s["beads_csv"])))))' "$scene")
  ps=$((n * steps))
  declare -A wall=() cpu=() loop=() rss=() disch=() jam=() walls=() cpus=() loops=() rsss=() runs=()
  deck="$WORK/lmp_$sc"
  lmp_ok=1
  /usr/bin/python3 "$PEERS/lammps_deck.py" "$scene" "$deck" --time-step-s "$dt" >"$WORK/lmp_${sc}_deck.txt" 2>&1 \
    || { lmp_ok=0; echo "LAMMPS deck for $sc not written: $(tail -1 "$WORK/lmp_${sc}_deck.txt")" >>"$notes"; }
  # a scratch folder may hold an earlier run's files: the medians below must see only this one's
  rm -f "$WORK/lmp_dem_${sc}"_t[12].[0-9]*.* "$WORK/lmp_${sc}"_np[12].*
  for ((k = 1; k <= rt; k++)); do
    for th in 1 2; do dem_run "$WORK/lmp_dem_${sc}" "$k" "$scene" "$th"; done
    if ((lmp_ok)); then
      lammps_run 1 "$k"
      if ((k == 1 && have_mpi)); then lammps_run 2 1; fi
    fi
  done
  for np in 1 2; do
    [[ -n "${loops[l$np]:-}" ]] || continue
    # the runs' values, one per line, to lib.sh's median
    loop[l$np]=$(printf '%s\n' ${loops[l$np]} | median); wall[l$np]=$(printf '%s\n' ${walls[l$np]} | median)
    cpu[l$np]=$(printf '%s\n' ${cpus[l$np]} | median); rss[l$np]=$(printf '%s\n' ${rsss[l$np]} | median)
  done
  dem_medians "$WORK/lmp_dem_${sc}"
  for th in 1 2; do
    rl="-"; [[ -n "${loop[l$th]:-}" ]] && rl=$(ratio "${loop[l$th]}" "${loop[t$th]}")
    dem_row "$sc" "$n" "$th" "$rt" "$ps" "$rl"
  done
  for np in 1 2; do
    [[ -n "${loop[l$np]:-}" ]] || continue
    printf '| %s | LAMMPS (%s) | %s | %s | %s | %s | %.3g | %.3g M | %.3g M | %s | %s%s |\n' "$sc" \
      "$( ((have_mpi)) && echo mpirun || echo lmp)" "$np" "${runs[l$np]}" "${wall[l$np]}" "${cpu[l$np]}" "${loop[l$np]}" \
      "$(awk -v p="$ps" -v w="${loop[l$np]}" 'BEGIN { print p / w / 1e6 }')" \
      "$(awk -v p="$ps" -v w="${cpu[l$np]}" 'BEGIN { print p / w / 1e6 }')" "$(ratio "${loop[l$np]}" "${loop[t$np]}")" \
      "${rss[l$np]}" "$( ((np > 1)) && echo ' (largest process)')"
  done
  # final states: TomoDEM (1 thread; 2 threads give the same bytes) against LAMMPS on each rank count
  t1="$WORK/lmp_dem_${sc}_t1"
  cmp -s "$t1/final.csv" "$WORK/lmp_dem_${sc}_t2/final.csv" && same="same bytes" || same="DIFFERENT bytes"
  printf '| %s | TomoDEM, 1 and 2 threads (%s) | %s | %s | - | - |\n' "$sc" "$same" "$(json_get "$t1/summary.json" discharged)" \
    "$(json_get "$t1/summary.json" jammed | tr 'TF' 'tf')" >>"$states"
  for np in 1 2; do
    [[ -n "${disch[l$np]:-}" ]] || continue
    c="$WORK/lmp_${sc}_np$np.cmp.json"
    eta="-"; med="-"
    if "$T" compare "$t1/final.csv" "$WORK/lmp_${sc}_np$np.final.csv" --pair id --json "$c" >/dev/null 2>&1; then
      eta="$(printf '%.1f' "$(json_get "$c" eta_um)") ($(json_get "$c" matched) beads)"
      med=$(printf '%.2f' "$(json_get "$c" median_displacement_um)")
    fi
    printf '| %s | LAMMPS, %s rank%s | %s | %s | %s | %s |\n' "$sc" "$np" "$( ((np > 1)) && echo s)" "${disch[l$np]}" "${jam[l$np]}" "$eta" "$med" >>"$states"
  done
  if [[ -s "$WORK/lmp_${sc}_np1.final.csv" && -s "$WORK/lmp_${sc}_np2.final.csv" ]] \
    && "$T" compare "$WORK/lmp_${sc}_np1.final.csv" "$WORK/lmp_${sc}_np2.final.csv" --pair id --json "$WORK/lmp_${sc}_ranks.cmp.json" >/dev/null 2>&1; then
    echo "$sc, LAMMPS 1 rank vs 2 ranks by id: eta $(printf '%.3g' "$(json_get "$WORK/lmp_${sc}_ranks.cmp.json" eta_um)") µm over $(json_get "$WORK/lmp_${sc}_ranks.cmp.json" matched) beads (the ranks change the order of floating-point sums, which the draining flow amplifies)." >>"$notes"
  fi
  sed -n "s/^lammps_deck.py: contact law: /$sc deck: /p" "$WORK/lmp_${sc}_deck.txt" | sed 's/$/ (docs\/validation-lammps.md)./' >>"$notes"
  unset wall cpu loop rss disch jam
done
echo
echo "Particle-steps = beads in the scene × steps, the same count for both engines. Loop: the integration alone (TomoDEM's summary.json \`wall_s\`; LAMMPS' \"Loop time\" lines summed over the deck's runs, which leave out its set-up: reading the data file, the first neighbour list); CPU: user + sys of the whole process (\`/usr/bin/time\`; with 2 threads or ranks the sum of both). LAMMPS / TomoDEM > 1: TomoDEM faster. TomoDEM: $rt interleaved run(s) per thread count, medians; LAMMPS: one run on one rank in each round of TomoDEM's runs (medians of $rt), one on two ranks, between TomoDEM's first runs. LAMMPS' \"with K atoms\" also counts the deck's ring of immobilised rim atoms; immobilised beads cost neither engine integration."
((have_mpi)) || { echo; echo "LAMMPS on 2 ranks not run: \`mpirun\` missing."; }
echo
echo "### Final states"
echo
echo "| scene | engine | discharged | jammed | eta vs TomoDEM (µm) | median displacement vs TomoDEM (µm) |"
echo "|---|---|---|---|---|---|"
cat "$states"
echo
echo "Jammed: the hole open over the whole last 20 ms, during which no bead left and none moved faster than 1 mm/s (TomoDEM's summary, docs/dem.md; the LAMMPS deck keeps every step's largest speed over that window). eta = sqrt(sum |x_TomoDEM - x_LAMMPS|²) over beads present in both, paired by id (eq. 7). The flow through the hole is chaotic, and the LAMMPS deck's contacts are not TomoDEM's law (one k for all pairs, velocity Verlet at 10 µs): the counts and the jam outcome are the comparison, eta is the size of the difference."
if [[ -s "$notes" ]]; then echo; cat "$notes"; fi
echo

# ---- two-bead head-on impact: e_n and t_n at each step ----
# Section 50's test: 250 and 325 um beads closing at 0.3 m/s with no gravity,
# a gap that is no whole number of steps; after the contact the gap grows
# linearly, so the final state gives e_n (speed out / in) and t_n (exit instant
# from the final gap and speed, minus the entry instant g0 / v0). One law per
# scene's material: S4_5 (0.001, 0.4 ms) and S3b_1, the paper's (0.0011, 0.7 ms).
echo "### Two-bead impact: e_n and t_n against the step"
echo
echo "250 and 325 µm beads (2500 kg/m³) head on at 0.3 m/s, no gravity, initial gap 37.3456 µm (no whole number of steps), 2 ms; e_n = separating / closing speed, t_n = exit instant (from the final gap and speed) minus entry instant, relative errors against the requested law in brackets. LAMMPS: \`bench/peers/lammps_impact.py\`, pair gran/hooke/history with k_n for this pair's m_eff (so only the integrator differs from the law); TomoDEM: \`tomodem simulate\` on the same two-bead scene."
echo
echo "| law (e_n, t_n) | dt (µs) | TomoDEM e_n | TomoDEM t_n (ms) | LAMMPS e_n | LAMMPS t_n (ms) | LAMMPS t_n, first to last step in contact (ms) |"
echo "|---|---|---|---|---|---|---|"
for sc in S4_5 S3b_1; do
  ib="$WORK/lmp_impact_$sc"
  impact_scene "$WORK/lmp_dem_$sc.json" "$ib"
  e_req=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["material"]["restitution"])' "$ib/scene.json")
  t_req=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["material"]["contact_time_s"])' "$ib/scene.json")
  lj="$ib/lammps.json"; rm -f "$lj"
  timeout 600 /usr/bin/python3 "$PEERS/lammps_impact.py" --scene "$ib/scene.json" --law "$e_req" "$t_req" \
    --dt-us 0.1 1 10 --work "$ib/lammps" --json "$lj" >"$ib/lammps.txt" 2>&1 || echo "LAMMPS impact ($sc law) failed: $(tail -1 "$ib/lammps.txt")" >>"$WORK/lmp_impact_notes.txt"
  for u in 0.1 1 10; do
    s=$(awk -v u="$u" 'BEGIN { printf "%.10g", u * 1e-6 }')
    o="$ib/tomodem_dt$u"; rm -rf "$o"
    "$T" simulate "$ib/scene.json" --out "$o" --threads 1 --time-step-s "$s" --allow-large-time-step --energy-every-s 1 >/dev/null
    read -r en tn < <(impact "$o" "$e_req" "$t_req")
    l0="-"; l1="-"; l2="-"
    if [[ -s "$lj" ]]; then
      read -r l0 l1 l2 < <(/usr/bin/python3 - "$lj" "$s" <<'PY'
import json, sys
for r in json.load(open(sys.argv[1])):
    if abs(r["dt_s"] / float(sys.argv[2]) - 1) < 1e-9:
        if r["e_n"] is None:
            e = t = "no_rebound"
        else:
            e = "%.6g_(%+.1e)" % (r["e_n"], r["e_rel"])
            t = "%.6g_(%+.1e)" % (1e3 * r["t_n_s"], r["t_rel"])
        c = "-" if r["t_n_steps_s"] is None else "%.4g%s" % (1e3 * r["t_n_steps_s"], "_(still_touching)" if r["in_contact_at_end"] else "")
        print(e, t, c)
PY
      ) || true
    fi
    printf '| %s, %s ms | %s | %s | %s | %s | %s | %s |\n' "$e_req" "$(awk -v t="$t_req" 'BEGIN { print 1e3 * t }')" "$u" \
      "${en/(/ (}" "${tn/(/ (}" "${l0//_/ }" "${l1//_/ }" "${l2//_/ }"
  done
done
echo
echo "TomoDEM integrates each contact's spring-dashpot exactly over a step, so its e_n and t_n hold at every dt; LAMMPS' velocity Verlet (fix nve/sphere) evaluates the dashpot at the half-kicked velocity, which adds dissipation at first order in a dt (a = -ln(e_n)/t_n: 17,300 /s for S4_5, 9,700 /s for the paper's law). \"no rebound\": the contact is over-damped, the overlap decays without the beads separating within 2 ms. \`lammps_impact.py\` also integrates the same constants with a 30-line velocity-Verlet model, which matches LAMMPS to about 1e-12 (\`lammps.txt\` beside the impact decks in the scratch folder)."
if [[ -s "$WORK/lmp_impact_notes.txt" ]]; then echo; cat "$WORK/lmp_impact_notes.txt"; rm -f "$WORK/lmp_impact_notes.txt"; fi
