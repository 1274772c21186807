# Helpers for bench sections: source "$ROOT/bench/lib.sh".
# measure OUT_PREFIX CMD...: runs CMD under /usr/bin/time -v, writes
#   OUT_PREFIX.wall (seconds) and OUT_PREFIX.rss (peak resident MB).
measure() {
  local prefix="$1"; shift
  /usr/bin/time -v "$@" >"$prefix.stdout" 2>"$prefix.time" || { tail -5 "$prefix.time" >&2; return 1; }
  awk -F': ' '/Elapsed \(wall clock\)/ {n=split($2,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; print s}' "$prefix.time" >"$prefix.wall"
  awk -F': ' '/Maximum resident set size/ {printf "%.0f\n", $2/1024}' "$prefix.time" >"$prefix.rss"
}
# median of numbers on stdin
median() { sort -g | awk '{a[NR]=$1} END {if (NR==0) {print "nan"} else if (NR%2) {print a[(NR+1)/2]} else {print (a[NR/2]+a[NR/2+1])/2}}'; }
# repeat N OUT_PREFIX CMD...: runs CMD N times under measure; writes
#   OUT_PREFIX.wall / .rss as the medians of the N runs (one value each).
repeat() {
  local n="$1" prefix="$2"; shift 2
  local i
  for ((i = 1; i <= n; i++)); do measure "$prefix.$i" "$@" || return 1; done
  cat "$prefix".[0-9]*.wall | median >"$prefix.wall"
  cat "$prefix".[0-9]*.rss | median >"$prefix.rss"
}
# reps SHORT: 3 repetitions for short runs, 1 for long ones (the brief's rule).
reps() { [[ "$1" == short ]] && echo 3 || echo 1; }
# phantom_cached PRESET DIR [ARGS...]: a phantom of seed 1 in $WORK/phantoms/DIR,
#   generated once per scratch dir and reused by later sections (same seed,
#   same bytes, so reuse changes no figure; section 20 times fresh ones).
phantom_cached() {
  local preset="$1" dir="$WORK/phantoms/$2"; shift 2
  if [[ ! -s "$dir/truth.csv" ]]; then
    mkdir -p "$WORK/phantoms"
    "$BUILD/bin/tomodem" phantom --preset "$preset" --seed 1 --out "$dir" "$@" >&2 || return 1
  fi
  echo "$dir"
}
# json_get FILE KEY: a top-level value of a JSON file.
json_get() { /usr/bin/python3 -c 'import json,sys; v=json.load(open(sys.argv[1])).get(sys.argv[2]); print("" if v is None else v)' "$1" "$2"; }
# load_note: the load average now, for the caveat every section prints.
load_note() { echo "*Load average at the start of this section: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores (shared machine).*"; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "n/a" }'; }
# DEM sections (50, 51):
# cpu_of PREFIX: user + sys CPU seconds of a `measure`d run
cpu_of() { awk -F': ' '/User time|System time/ {s += $2} END {printf "%.3f\n", s}' "$1.time"; }
# set_protocol SCENE SETTLE_S OPEN_S: the two phases' durations, snapshots only at the end
set_protocol() {
  /usr/bin/python3 - "$@" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["phases"][0]["duration_s"], s["phases"][1]["duration_s"] = float(sys.argv[2]), float(sys.argv[3])
s["snapshot_every_s"] = float(sys.argv[2]) + float(sys.argv[3])
json.dump(s, open(sys.argv[1], "w"), indent=1)
PY
}
# The two-bead head-on impact of sections 50 and 51: 250 and 325 um beads
# closing at 0.3 m/s with no gravity, a gap that is no whole number of steps.
# After the contact the gap grows linearly, so the final state gives both e_n
# (relative speed out / in) and t_n (exit instant, from the final gap and
# speed, minus the entry instant g0 / v0) to rounding, whatever the step.
# impact_scene SRC_SCENE OUT_DIR: OUT_DIR/scene.json with SRC_SCENE's material
impact_scene() {  # impact_scene SRC_SCENE OUT_DIR
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, os, sys
src, out = sys.argv[1:3]
os.makedirs(out, exist_ok=True)
m = json.load(open(src))["material"]
with open(os.path.join(out, "beads.csv"), "w") as f:
    f.write("id,x_um,y_um,z_um,r_um,vx_um_s\n")
    f.write("1,0,0,5000,250,150000\n")
    f.write("2,612.3456,0,5000,325,-150000\n")
json.dump({"beads_csv": "beads.csv",
           "container": {"axis_point_um": [0, 0, 0], "axis_dir": [0, 0, 1], "radius_um": 1e5,
                         "bottom_point_um": [0, 0, 0], "bottom_normal": [0, 0, 1],
                         "hole_radius_um": 0, "hole_depth_um": 0},
           "material": m, "gravity_m_s2": [0, 0, 0], "time_step_s": 1e-5,
           "phases": [{"name": "impact", "duration_s": 0.002, "hole": "open"}],
           "snapshot_every_s": 0.002, "seed": 1}, open(os.path.join(out, "scene.json"), "w"), indent=1)
PY
}
impact() {  # impact OUT_DIR E_N T_N_S: "e_n(rel. error) t_n_ms(rel. error)" from the final state
  /usr/bin/python3 - "$1/final.csv" "$2" "$3" <<'PY'
import csv, math, sys
e_req, t_req = float(sys.argv[2]), float(sys.argv[3])
b = {int(r["id"]): r for r in csv.DictReader(open(sys.argv[1]))}
x1, x2 = float(b[1]["x_um"]), float(b[2]["x_um"])
v1, v2 = float(b[1]["vx_um_s"]), float(b[2]["vx_um_s"])
v0, g0, T = 300000.0, 612.3456 - 575.0, 0.002   # um/s, um, s
vout = v2 - v1                     # separating speed after the contact
gT = (x2 - x1) - 575.0             # final gap
t_exit = T - gT / vout
e, t = vout / v0, t_exit - g0 / v0
print("%.6g(%+.1e) %.6g(%+.1e)" % (e, e / e_req - 1, 1e3 * t, t / t_req - 1))
PY
}
# dem_run PREFIX RUN SCENE THREADS: one `$T simulate` run under measure into
#   PREFIX_tTHREADS, its CPU and loop seconds beside (PREFIX_tTHREADS.RUN.cpu, .loop)
dem_run() {
  local o="$1_t$4"
  rm -rf "$o"
  measure "$o.$2" "$T" simulate "$3" --out "$o" --threads "$4" --energy-every-s 1
  cpu_of "$o.$2" >"$o.$2.cpu"
  json_get "$o/summary.json" wall_s >"$o.$2.loop"
}
# dem_medians PREFIX: wall, cpu, loop, rss [t1] and [t2] (the calling section's
#   associative arrays) as the medians of dem_run's runs
dem_medians() {
  local th q o
  for th in 1 2; do
    o="$1_t$th"
    for q in wall cpu loop rss; do eval "$q[t$th]=\$(cat \"$o\".[0-9]*.$q | median)"; done
  done
}
# dem_row SCENE BEADS THREADS RUNS PARTICLE_STEPS RATIO: the table row of
#   `tomodem simulate` on THREADS threads from those medians
dem_row() {
  local th="$3" ps="$5"
  printf '| %s (%s beads) | tomodem simulate | %s | %s | %s | %s | %.3g | %.3g M | %.3g M | %s | %s |\n' "$1" "$2" "$th" "$4" \
    "${wall[t$th]}" "${cpu[t$th]}" "${loop[t$th]}" \
    "$(awk -v p="$ps" -v w="${loop[t$th]}" 'BEGIN { print p / w / 1e6 }')" \
    "$(awk -v p="$ps" -v w="${cpu[t$th]}" 'BEGIN { print p / w / 1e6 }')" "$6" "${rss[t$th]}"
}
