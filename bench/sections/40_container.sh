#!/usr/bin/env bash
# Container fit end to end: `tomodem fit-container` on a ~2000-bead list (the
# truth.csv of the 3b_1 preset rendered at a coarse 40 um voxel: the beads and
# container are the paper's, only the grid is coarse), scored against the
# phantom's container.json, on the three lists issue 5 names: exact, 1 % noise
# on radii and centres, and the same with 2 % of the beads replaced by false
# detections just outside the wall or deep inside the packing. SciPy
# least-squares cylinder fit (what a user writes in a few lines) as the peer,
# on the same three lists.
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
echo "## Container fit (\`tomodem fit-container\`)"
echo
load_note
echo
d=$(phantom_cached 3b_1 3b_1_v40 --voxel-um 40)
# the three bead lists, seeded (numpy default_rng(1))
/usr/bin/python3 - "$d/truth.csv" "$d/container.json" "$WORK/fc_lists" <<'PY'
import csv, json, os, sys
import numpy as np
src, cj, out = sys.argv[1:4]
os.makedirs(out, exist_ok=True)
rows = list(csv.DictReader(open(src)))
fields = list(rows[0].keys())
c = json.load(open(cj))
a = np.array(c["axis_dir"], float); a /= np.linalg.norm(a)
p0 = np.array(c["axis_point_um"], float)
R = float(c["radius_um"])
rng = np.random.default_rng(1)
def write(name, rs):
    with open(f"{out}/{name}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields); w.writeheader(); w.writerows(rs)
write("exact", rows)
noisy = []
for r in rows:
    q = dict(r); rad = float(r["r_um"])
    for k in ("x_um", "y_um", "z_um"):
        q[k] = f"{float(r[k]) + rng.normal(0, 0.01 * rad):.6f}"
    q["r_um"] = f"{rad * (1 + rng.normal(0, 0.01)):.6f}"
    noisy.append(q)
write("noise1", noisy)
# 2 %: half just outside the wall (centre at R + 0.3 r from the axis), half deep inside (< R/2)
false = [dict(q) for q in noisy]
idx = rng.choice(len(false), size=max(1, round(0.02 * len(false))), replace=False)
u = np.cross(a, [1.0, 0, 0]); u /= np.linalg.norm(u); v = np.cross(a, u)
for j, i in enumerate(idx):
    q = false[i]; rad = float(q["r_um"])
    x = np.array([float(q["x_um"]), float(q["y_um"]), float(q["z_um"])])
    h = (x - p0) @ a
    phi = rng.uniform(0, 2 * np.pi)
    rho = R + 0.3 * rad if j % 2 == 0 else rng.uniform(0, 0.5 * R)
    y = p0 + h * a + rho * (np.cos(phi) * u + np.sin(phi) * v)
    q["x_um"], q["y_um"], q["z_um"] = (f"{t:.6f}" for t in y)
write("false2", false)
PY
lists="exact noise1 false2"
for l in $lists; do
  repeat 3 "$WORK/fc_$l" "$T" fit-container "$WORK/fc_lists/$l.csv" --out "$WORK/fc_$l.json"
done
/usr/bin/python3 - "$WORK/fc_lists" <<'PY' >"$WORK/fc_peer.json"
# peer: beads whose outer surface lies within 5 % of the farthest are the wall
# beads; scipy.optimize.least_squares fits axis (point, direction) and R to
# |dist(centre, axis)| + r = R (plain squares). Median of 3 timings per list.
import csv, json, statistics, sys, time
import numpy as np
from scipy.optimize import least_squares
res_all = {}
for name in ("exact", "noise1", "false2"):
    b = np.array([[float(r["x_um"]), float(r["y_um"]), float(r["z_um"]), float(r["r_um"])]
                  for r in csv.DictReader(open(f"{sys.argv[1]}/{name}.csv"))])
    ts = []
    for _ in range(3):
        t = time.perf_counter()
        c0 = b[:, :2].mean(0)
        rho = np.hypot(b[:, 0] - c0[0], b[:, 1] - c0[1]) + b[:, 3]
        w = b[rho > 0.95 * rho.max()]
        z0 = w[:, 2].mean()
        def res(p):
            cx, cy, tx, ty, R = p
            a = np.array([tx, ty, 1.0]); a /= np.linalg.norm(a)
            d = w[:, :3] - np.array([cx, cy, z0])
            return np.linalg.norm(np.cross(d, a), axis=1) + w[:, 3] - R
        f = least_squares(res, [c0[0], c0[1], 0, 0, rho.max()], xtol=1e-15, ftol=1e-15, gtol=1e-15)
        ts.append(time.perf_counter() - t)
    cx, cy, tx, ty, R = f.x
    ad = np.array([tx, ty, 1.0]); ad /= np.linalg.norm(ad)
    res_all[name] = {"radius_um": R, "axis_point_um": [cx, cy, z0], "axis_dir": list(ad), "n_wall": int(len(w)),
                     "time_s": statistics.median(ts)}
json.dump(res_all, sys.stdout)
PY
/usr/bin/python3 - "$d/container.json" "$WORK" "$WORK/fc_peer.json" "$(($(wc -l <"$d/truth.csv") - 1))" <<'PY'
import json, math, sys
import numpy as np
t = json.load(open(sys.argv[1])); work = sys.argv[2]; peer = json.load(open(sys.argv[3])); n = sys.argv[4]
def errs(c):
    a = np.array(t["axis_dir"], float); a /= np.linalg.norm(a)
    b = np.array(c["axis_dir"], float); b /= np.linalg.norm(b)
    ang = math.degrees(math.acos(min(1.0, abs(a @ b))))
    d = np.array(c["axis_point_um"]) - np.array(t["axis_point_um"])
    off = np.linalg.norm(d - (d @ a) * a)
    return c["radius_um"] - t["radius_um"], ang, off
label = {"exact": "exact (truth.csv)", "noise1": "1 % noise on radii and centres",
         "false2": "1 % noise + 2 % false detections"}
target = {"exact": "< 0.001°, < 0.01 µm", "noise1": "< 0.02°, < 0.5 µm", "false2": "< 0.02°, < 0.5 µm"}
print(f"{n} beads (3b_1, seed 1, container radius {t['radius_um']:.0f} µm, axis tilt "
      f"{math.degrees(math.acos(abs(t['axis_dir'][2]) / np.linalg.norm(t['axis_dir']))):.2f}°). Noise: each centre "
      "coordinate and each radius gets N(0, (0.01 r)^2); false detections: 2 % of the beads moved to just outside "
      "the wall (axis distance R + 0.3 r) or deep inside (< R/2), half each (numpy seed 1). TomoDEM time is the CLI end "
      "to end (process start, CSV read, fit, JSON write), median of 3; the peer's is the fit alone inside Python, "
      "median of 3.")
print()
print("| bead list | tool | wall (s) | peak RSS (MB) | radius err (µm) | axis angle err (°) | axis offset (µm) | target | extra |")
print("|---|---|---|---|---|---|---|---|---|")
for name in ("exact", "noise1", "false2"):
    f = json.load(open(f"{work}/fc_{name}.json"))
    wall = float(open(f"{work}/fc_{name}.wall").read()); rss = open(f"{work}/fc_{name}.rss").read().strip()
    dr, ang, off = errs(f)
    print(f"| {label[name]} | tomodem fit-container | {wall:.3f} | {rss} | {dr:+.4f} | {ang:.5f} | {off:.3f} | "
          f"{target[name]} | bottom + hole too; rms {f.get('rms_residual_um', float('nan')):.3f} µm, "
          f"{f.get('n_beads_used', '?')} beads, reported stderr r {f.get('stderr_radius_um', float('nan')):.2f} µm, "
          f"axis {f.get('stderr_axis_deg', float('nan')):.4f}° |")
    p = peer[name]
    dr, ang, off = errs(p)
    print(f"| {label[name]} | SciPy least_squares | {p['time_s']:.3f} | | {dr:+.4f} | {ang:.5f} | {off:.3f} | | "
          f"cylinder only, {p['n_wall']} wall beads |")
print()
print("Time ratio TomoDEM CLI / peer fit: " + ", ".join(
    f"{name} {float(open(f'{work}/fc_{name}.wall').read()) / peer[name]['time_s']:.1f}" for name in ("exact", "noise1", "false2"))
    + " (the CLI figure includes process start-up and both files' I/O; the issue's target is each fit under 50 ms for 2000 beads).")
print()
print("The exact list's wall beads touch the wall to within the packing's overlap tolerance (a DEM-made packing "
      "presses beads a fraction of a micrometre into the wall), so the fit measures the radius the beads see.")
PY
# the fit alone (no process start, no I/O), on the noisy list with false detections
if [[ -x "$BUILD/bin/tomodem_bench" ]]; then
  TOMODEM_BENCH_CONTAINER_BEADS="$WORK/fc_lists/false2.csv" "$BUILD/bin/tomodem_bench" --benchmark_filter=FitContainer \
    --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_format=json >"$WORK/fc_kernel.json" 2>/dev/null || true
  /usr/bin/python3 - "$WORK/fc_kernel.json" <<'PY' || true
import json, sys
b = [x for x in json.load(open(sys.argv[1]))["benchmarks"] if x.get("aggregate_name") == "median"][0]
print()
print(f"The fit alone (`fit_container`: cylinder, bottom plane, hole; Google Benchmark, median of 5) on the "
      f"{b['beads']:.0f}-bead list with noise and false detections: {b['real_time']:.1f} ms wall, "
      f"{b['cpu_time']:.1f} ms CPU (target: under 50 ms for 2000 beads; wall exceeds CPU by the machine's load).")
PY
fi
