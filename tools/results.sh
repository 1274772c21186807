#!/usr/bin/env bash
# Reproduces every figure and number of docs/results.md from scratch: the
# paper's sensitivity analysis (Tsukahara et al., Phys. Rev. E 77, 061306
# (2008), Sec. V, Figs. 16-17) on two phantom scenes of Table I/II, one that
# jams almost at once and one meant to flow far, plus the unperturbed runs
# against the phantom's after-opening truth (eq. 7).
#
#   tools/results.sh [WORKDIR]        (default out/results)
#
# Environment:
#   TOMODEM=path/to/tomodem   the binary (default build/bin/tomodem)
#   EPS=10:100:5              intensities of both sweeps (the paper's grid);
#   EPS_FLOW=...              the flowing scene's grid if it must be coarser
#   REPLICATES=2  WORKERS=2   replicates per (type, eps); simultaneous runs
#   JAM=4_5:S4_5  FLOW=4b_3:S4b_3_a   phantom preset:scene preset of each scene
#   IMAGES=1                  copy the sweep plots to docs/images/results_*.png
#   STEPS="phantoms sweeps plain detect report"   which steps to run
#   DETECT_ROLES="jam"        scenes that also go through detection (segment)
#   STEPS=target              the sweep-time measurement alone (step 2b); TARGET_LIMIT_S=S stops it after S s
#   ROLES="jam flow"          which scenes
# Every step skips work whose outputs exist (a finished sweep resumes to a
# no-op), so the script can be rerun after an interruption. Sweeps run under
# nice -n 10, one at a time; their wall time and the load average before and
# after go to WORKDIR/<scene>/sweep_time.txt. The closing report
# (WORKDIR/results_numbers.md) holds every number docs/results.md quotes.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
W="$(realpath -m "${1:-$ROOT/out/results}")"
T="$(realpath "${TOMODEM:-$ROOT/build/bin/tomodem}")"
EPS="${EPS:-10:100:5}"
EPS_FLOW="${EPS_FLOW:-$EPS}"
REPLICATES="${REPLICATES:-2}"
WORKERS="${WORKERS:-2}"
JAM="${JAM:-4_5:S4_5}"
FLOW="${FLOW:-4b_3:S4b_3_a}"
IMAGES="${IMAGES:-1}"
STEPS="${STEPS:-phantoms sweeps plain detect report}"
DETECT_ROLES="${DETECT_ROLES:-jam}"
PY=/usr/bin/python3
mkdir -p "$W"
step() { [[ " $STEPS " == *" $1 "* ]]; }
log() { echo "[results $(date -u +%H:%M:%S)] $*" >&2; }
loadavg() { cut -d' ' -f1-3 /proc/loadavg; }

# Voxel size per bead set: mean radius = 10 voxels, the scale detection is
# tuned for (set 1: 275 um, set 2: 230 um), which keeps each tomogram small.
voxel_of() { case "$1" in 4b_* | 3b_*) echo 23 ;; *) echo 27.5 ;; esac; }

ROLES="${ROLES:-jam flow}"
scenes=()
for r in $ROLES; do
  case "$r" in jam) scenes+=("jam:$JAM") ;; flow) scenes+=("flow:$FLOW") ;; *) echo "ROLES: jam and/or flow" >&2; exit 2 ;; esac
done

# 1. Phantoms with the after-opening truth (the packing run through the
#    preset's Table II scene), and their scenes.
if step phantoms; then
  for s in "${scenes[@]}"; do
    role="${s%%:*}" rest="${s#*:}" ph="${rest%%:*}" sp="${rest#*:}"
    d="$W/$role"
    mkdir -p "$d"
    if [[ ! -s "$d/phantom/truth_after.csv" ]]; then
      log "phantom $ph (voxel $(voxel_of "$ph") um, --after-opening --dem-preset $sp)"
      nice -n 10 "$T" phantom --preset "$ph" --seed 1 --voxel-um "$(voxel_of "$ph")" --after-opening \
        --dem-preset "$sp" --out "$d/phantom" >/dev/null
    fi
    [[ -s "$d/scene.json" ]] || "$T" scene "$d/phantom/truth.csv" "$d/phantom/container.json" --preset "$sp" \
      --keep-hole --out "$d/scene.json" >/dev/null
  done
fi

# 2. The sweeps, one at a time.
if step sweeps; then
  for s in "${scenes[@]}"; do
    role="${s%%:*}" d="$W/$role"
    eps="$EPS"; [[ "$role" == flow ]] && eps="$EPS_FLOW"
    log "sensitivity $role: types I,II,III, eps $eps, $REPLICATES replicates, $WORKERS workers"
    l0="$(loadavg)" rc=0
    nice -n 10 /usr/bin/time -v -o "$d/sweep.time" "$T" sensitivity "$d/scene.json" --type I,II,III --eps-um "$eps" \
      --replicates "$REPLICATES" --workers "$WORKERS" --out "$d/sweep" 2>"$d/sweep.log" >"$d/sweep.stdout" || rc=$?
    # wall and CPU (user + sys) of this call; a resumed sweep reports only its own part
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n=split($2,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; print s}' "$d/sweep.time")
    cpu=$(awk -F': ' '/User time/ {u=$2} /System time/ {s=$2} END {print u+s}' "$d/sweep.time")
    echo "$(date -u +%FT%TZ) $(cat "$d/sweep.stdout" | tr -d '\n'); wall_s=$wall cpu_s=$cpu eps=$eps replicates=$REPLICATES" \
      "workers=$WORKERS load_before=\"$l0\" load_after=\"$(loadavg)\" exit=$rc binary=$T" >>"$d/sweep_time.txt"
    ((rc == 0)) || { log "sensitivity $role stopped (exit $rc); rerun to resume"; exit "$rc"; }
  done
fi

# 2b. The sweep-time target of issue 7 (only with STEPS=target): the paper's
#     full grid (types I-III, eps 10:100:5, 2 replicates: 114 runs) on the jam
#     scene, in a fresh folder, timed as one invocation. TARGET_LIMIT_S stops it
#     (SIGTERM) after that many seconds; the runs finished by then are kept.
if step target; then
  d="$W/jam" o="$W/jam/sweep_target"
  rm -rf "$o"
  l0="$(loadavg)" rc=0
  log "sweep-time target: 114 runs into $o (limit ${TARGET_LIMIT_S:-none} s)"
  nice -n 10 /usr/bin/time -v -o "$o.time" timeout "${TARGET_LIMIT_S:-0}" "$T" sensitivity "$d/scene.json" \
    --type I,II,III --eps-um 10:100:5 --replicates 2 --workers "$WORKERS" --out "$o" 2>/dev/null >/dev/null || rc=$?
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n=split($2,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; print s}' "$o.time")
  cpu=$(awk -F': ' '/User time/ {u=$2} /System time/ {s=$2} END {print u+s}' "$o.time")
  echo "$(date -u +%FT%TZ) runs_finished=$(($(wc -l <"$o/runs.csv") - 1)) wall_s=$wall cpu_s=$cpu workers=$WORKERS" \
    "load_before=\"$l0\" load_after=\"$(loadavg)\" exit=$rc binary=$T" >>"$d/target_time.txt"
fi

# 3. The unperturbed runs (each sweep's reference run, simulated exactly as
#    `tomodem simulate` would): jammed or not, discharged beads, and the final
#    state against the after-opening truth (same ids: --pair id).
if step plain; then
  for s in "${scenes[@]}"; do
    role="${s%%:*}" d="$W/$role"
    "$T" compare "$d/phantom/truth_after.csv" "$d/sweep/reference_final.csv" --pair id --json "$d/plain_vs_after.json" >/dev/null
    "$T" compare "$d/phantom/truth.csv" "$d/phantom/truth_after.csv" --pair id --json "$d/before_vs_after.json" >/dev/null
  done
fi

# 4. The paper's route: beads detected in the phantom tomograph, container
#    fitted to them, simulated, and compared by position with the
#    after-opening truth (the paper's eta_t between simulation and experiment).
if step detect; then
  for s in "${scenes[@]}"; do
    role="${s%%:*}" rest="${s#*:}" sp="${rest#*:}" d="$W/$role"
    [[ " $DETECT_ROLES " == *" $role "* ]] || continue
    [[ -s "$d/detected.csv" ]] || { log "segment $role"; nice -n 10 "$T" segment "$d/phantom/tomogram.tif" \
      --out "$d/detected.csv" --threads 2 --report "$d/segment_report.json" >/dev/null; }
    [[ -s "$d/detected_container.json" ]] || "$T" fit-container "$d/detected.csv" --out "$d/detected_container.json" \
      --hole-radius-um "$($PY -c 'import json,sys; print(json.load(open(sys.argv[1]))["hole_radius_um"])' "$d/phantom/container.json")" >/dev/null
    "$T" compare "$d/phantom/truth.csv" "$d/detected.csv" --json "$d/detected_vs_truth.json" >/dev/null
    # The scene refuses a bead whose centre lies outside the fitted container
    # (false detections in the bottom plate): drop those, as a person would in
    # the bead editor, and count them.
    $PY - "$d/detected.csv" "$d/detected_container.json" "$d/detected_in_container.csv" <<'PY' >"$d/detected_dropped.txt"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
import json
c = json.load(open(sys.argv[2]))
ap, ad, bp, bn = c["axis_point_um"], c["axis_dir"], c["bottom_point_um"], c["bottom_normal"]
hc, h, depth, R = c.get("hole_center_um", bp), c["hole_radius_um"], c["hole_depth_um"], c["radius_um"]
def dot(a, b): return sum(x * y for x, y in zip(a, b))
def sub(a, b): return [x - y for x, y in zip(a, b)]
keep, drop = [], []
for r in rows:
    x = [float(r["x_um"]), float(r["y_um"]), float(r["z_um"])]
    v = sub(x, ap); rho = math.sqrt(max(dot(v, v) - dot(v, ad) ** 2, 0.0))
    height = dot(sub(x, bp), bn)
    w = sub(x, hc); rho_h = math.sqrt(max(dot(w, w) - dot(w, bn) ** 2, 0.0))
    inside = rho < R and (height >= 0 or (rho_h < h and height > -depth))
    (keep if inside else drop).append(r)
with open(sys.argv[3], "w", newline="") as f:
    wr = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    wr.writeheader(); wr.writerows(keep)
print(len(drop), " ".join(r["id"] + ":" + r.get("status", "") + ":" + r.get("flag_reason", "") for r in drop))
PY
    [[ -s "$d/detected_scene.json" ]] || "$T" scene "$d/detected_in_container.csv" "$d/detected_container.json" --preset "$sp" \
      --keep-hole --out "$d/detected_scene.json" >/dev/null
    [[ -s "$d/detected_sim/summary.json" ]] || { log "simulate detected $role"; nice -n 10 "$T" simulate \
      "$d/detected_scene.json" --out "$d/detected_sim" --threads 1 >/dev/null; }
    "$T" compare "$d/phantom/truth_after.csv" "$d/detected_sim/final.csv" --json "$d/detected_sim_vs_after.json" >/dev/null
  done
fi

# 5. The numbers docs/results.md quotes, and its images.
if step report; then
  if ((IMAGES)); then
    for s in "${scenes[@]}"; do
      role="${s%%:*}"
      for f in eta_settle eta_final energy; do
        src="$W/$role/sweep/$f.png" dst="$ROOT/docs/images/results_${role}_$f.png"
        [[ -s "$src" ]] || continue
        # -strip drops the metadata ImageMagick would add; the plotter already deflates
        if command -v convert >/dev/null; then convert "$src" -strip "PNG24:$dst"; else cp "$src" "$dst"; fi
      done
    done
    for f in eta_final energy; do  # the full-grid sweep of the sweep-time target, when run
      src="$W/jam/sweep_target/$f.png"
      if [[ -s "$src" ]]; then convert "$src" -strip "PNG24:$ROOT/docs/images/results_jam_full_$f.png"; fi
    done
  fi
  $PY - "$W" <<'PY' | tee "$W/results_numbers.md"
import csv, json, math, os, statistics, sys
W = sys.argv[1]
def j(p):
    return json.load(open(p)) if os.path.exists(p) else None
def rows(role):
    p = os.path.join(W, role, "sweep", "runs.csv")
    return list(csv.DictReader(open(p))) if os.path.exists(p) else []
def gmean(v):
    v = [x for x in v if x > 0]
    return math.exp(sum(map(math.log, v)) / len(v)) if v else float("nan")
def by(rs, key, t):
    out = {}
    for r in rs:
        if r["type"] == t:
            out.setdefault(float(r["eps_um"]), []).append(float(r[key]))
    return {e: statistics.mean(v) for e, v in out.items()}
def ratio_stats(a, b):
    rs = [a[e] / b[e] for e in sorted(a) if e in b and b[e] > 0]
    if not rs:
        return "n/a"
    return f"{statistics.median(rs):.3g} (range {min(rs):.3g}-{max(rs):.3g}, {len(rs)} eps)"
print("## Unperturbed runs (each sweep's reference)\n")
print("| scene | beads | jammed | discharged | eta final vs after-opening truth (um) | eta truth before vs after opening (um) |")
print("|---|---|---|---|---|---|")
n_beads = {}
for role in ("jam", "flow"):
    ref = j(os.path.join(W, role, "sweep", "reference.json"))
    if not ref:
        continue
    n = sum(1 for _ in open(os.path.join(W, role, "phantom", "truth.csv"))) - 1
    n_beads[role] = n
    pa, ba = j(os.path.join(W, role, "plain_vs_after.json")), j(os.path.join(W, role, "before_vs_after.json"))
    if not (pa and ba):
        continue
    print(f"| {role} | {n} | {ref['jammed']} | {ref['discharged']} | {pa['eta_um']:.4g} (matched {pa['matched']}, unmatched {pa['unmatched_reference']} / {pa['unmatched_other']}) | {ba['eta_um']:.4g} (matched {ba['matched']}) |")
print("\n## Detected beads, simulated, against the after-opening truth\n")
print("| scene | truth beads | detected | matched to truth | centre RMS vs truth (um) | sim jammed | sim discharged | eta vs after-opening truth (um) | matched | unmatched truth / sim |")
print("|---|---|---|---|---|---|---|---|---|---|")
for role in ("jam", "flow"):
    dt, ds, dv = (j(os.path.join(W, role, f)) for f in ("detected_vs_truth.json", "detected_sim/summary.json", "detected_sim_vs_after.json"))
    if not (dt and ds and dv):
        continue
    nd = sum(1 for _ in open(os.path.join(W, role, "detected.csv"))) - 1
    print(f"| {role} | {n_beads.get(role, '')} | {nd} | {dt['matched']} | {dt['rms_displacement_um']:.3g} | {ds['jammed']} | {ds['discharged']} | {dv['eta_um']:.4g} | {dv['matched']} | {dv['unmatched_reference']} / {dv['unmatched_other']} |")
print("\n## Sweeps\n")
for role in ("jam", "flow"):
    rs = rows(role)
    if not rs:
        continue
    ref = j(os.path.join(W, role, "sweep", "reference.json"))
    times = open(os.path.join(W, role, "sweep_time.txt")).read().strip().splitlines() if os.path.exists(os.path.join(W, role, "sweep_time.txt")) else []
    print(f"### {role}: {len(rs)} runs; reference jammed {ref['jammed']}, discharged {ref.get('discharged')}, E0 = {ref['energy_J']:.3g} J\n")
    for t in times:
        print(f"- time: {t}")
    jam_counts = {t: sum(r["jammed"] == "1" for r in rs if r["type"] == t) for t in ("I", "II", "III")}
    tot = {t: sum(1 for r in rs if r["type"] == t) for t in ("I", "II", "III")}
    dis = {t: statistics.mean(int(r["discharged"]) for r in rs if r["type"] == t) for t in ("I", "II", "III") if tot[t]}
    print(f"- perturbed runs jammed: " + ", ".join(f"{t} {jam_counts[t]}/{tot[t]}" for t in tot) + "; mean discharged: " + ", ".join(f"{t} {dis[t]:.1f}" for t in dis))
    print(f"- redraws: {sum(int(r['redraws']) for r in rs)}")
    print()
    print("| type | geo-mean eta_settle (um) | geo-mean eta_final (um) | geo-mean E (J) |")
    print("|---|---|---|---|")
    for t in ("I", "II", "III"):
        sel = [r for r in rs if r["type"] == t]
        print(f"| {t} | {gmean([float(r['eta_settle_um']) for r in sel]):.4g} | {gmean([float(r['eta_final_um']) for r in sel]):.4g} | {gmean([float(r['energy_J']) for r in sel]):.3g} |")
    print()
    print("Per-eps ratios of the replicate means, median over eps:\n")
    for key in ("eta_settle_um", "eta_final_um", "energy_J"):
        m = {t: by(rs, key, t) for t in ("I", "II", "III")}
        print(f"- {key}: I/III {ratio_stats(m['I'], m['III'])}; II/III {ratio_stats(m['II'], m['III'])}; I/II {ratio_stats(m['I'], m['II'])}")
    print()
    print("| eps (um) | eta_final I | II | III | E I (J) | II | III |")
    print("|---|---|---|---|---|---|---|")
    mf = {t: by(rs, "eta_final_um", t) for t in ("I", "II", "III")}
    me = {t: by(rs, "energy_J", t) for t in ("I", "II", "III")}
    for e in sorted(mf["I"]):
        print(f"| {e:g} | " + " | ".join(f"{mf[t].get(e, float('nan')):.3g}" for t in ("I", "II", "III")) + " | " + " | ".join(f"{me[t].get(e, float('nan')):.3g}" for t in ("I", "II", "III")) + " |")
    print()
tt = os.path.join(W, "jam", "target_time.txt")
if os.path.exists(tt):
    print("## Sweep-time target (full grid, jam scene, one invocation)\n")
    for line in open(tt).read().strip().splitlines():
        print(f"- {line}")
    print()
jr, fr = rows("jam"), rows("flow")
if jr and fr:
    print("## Flowing against jamming scene\n")
    nj, nf = n_beads.get("jam"), n_beads.get("flow")
    for key in ("eta_settle_um", "eta_final_um"):
        for t in ("I", "II", "III"):
            a, b = by(fr, key, t), by(jr, key, t)
            print(f"- {key}, type {t}: flow/jam {ratio_stats(a, b)}")
    if nj and nf:
        print(f"\n(eta sums over beads: sqrt(N_flow/N_jam) = {math.sqrt(nf / nj):.3g} of any ratio comes from the bead counts {nf} / {nj})")
PY
fi
