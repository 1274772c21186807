#!/usr/bin/env bash
# Container fit end to end: `tomodem fit-container` on a ~2000-bead list (the
# truth.csv of the 3b_1 preset rendered at a coarse 40 um voxel: the beads and
# container are the paper's, only the grid is coarse), scored against the
# phantom's container.json; SciPy least-squares cylinder fit as the peer.
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
echo "## Container fit (\`tomodem fit-container\`)"
echo
load_note
echo
d=$(phantom_cached 3b_1 3b_1_v40 --voxel-um 40)
repeat 3 "$WORK/fc" "$T" fit-container "$d/truth.csv" --out "$WORK/fc.json"
/usr/bin/python3 - "$d/truth.csv" "$WORK/fc_peer.json" <<'PY' >"$WORK/fc_peer.time"
# peer: beads whose outer surface lies within 5 % of the farthest are the wall
# beads; scipy.optimize.least_squares fits axis (point, direction) and R to
# |dist(centre, axis)| + r = R. Median of 3 timings.
import csv, json, statistics, sys, time
import numpy as np
from scipy.optimize import least_squares
b = np.array([[float(r["x_um"]), float(r["y_um"]), float(r["z_um"]), float(r["r_um"])] for r in csv.DictReader(open(sys.argv[1]))])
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
    f = least_squares(res, [c0[0], c0[1], 0, 0, rho.max()], loss="soft_l1", f_scale=10.0)
    ts.append(time.perf_counter() - t)
cx, cy, tx, ty, R = f.x
json.dump({"radius_um": R, "axis_point_um": [cx, cy, z0], "n_wall": int(len(w))}, open(sys.argv[2], "w"))
print(statistics.median(ts))
PY
/usr/bin/python3 - "$d/container.json" "$WORK/fc.json" "$WORK/fc_peer.json" "$(cat "$WORK/fc.wall")" "$(cat "$WORK/fc.rss")" "$(cat "$WORK/fc_peer.time")" "$(($(wc -l <"$d/truth.csv") - 1))" <<'PY'
import json, math, sys
import numpy as np
t, f, p = (json.load(open(x)) for x in sys.argv[1:4])
wall, rss, peer_s, n = float(sys.argv[4]), sys.argv[5], float(sys.argv[6]), sys.argv[7]
def axis_err(c):
    a, b = np.array(t["axis_dir"]), np.array(c.get("axis_dir", t["axis_dir"]))
    ang = math.degrees(math.acos(min(1, abs(a @ b) / np.linalg.norm(a) / np.linalg.norm(b))))
    d = np.array(c["axis_point_um"]) - np.array(t["axis_point_um"])
    off = np.linalg.norm(d - (d @ a) * a)
    return ang, off
a1, o1 = axis_err(f)
print(f"{n} beads (3b_1, seed 1). TomoDEM time is the CLI end to end (process start, CSV read, fit, JSON write), "
      "median of 3; the peer's is the fit alone inside Python, median of 3.")
print()
print("| tool | wall (s) | peak RSS (MB) | radius err (µm) | axis angle err (°) | axis offset (µm) | extra |")
print("|---|---|---|---|---|---|---|")
print(f"| tomodem fit-container | {wall:.2f} | {rss} | {f['radius_um'] - t['radius_um']:+.3f} | {a1:.4f} | {o1:.3f} | "
      f"bottom plane + hole too; rms {f.get('rms_residual_um', float('nan')):.3f} µm, {f.get('n_beads_used', '?')} beads |")
pp = dict(p, axis_dir=None)
pa = np.array(t["axis_dir"])
print(f"| SciPy least_squares (cylinder only) | {peer_s:.3f} | | {p['radius_um'] - t['radius_um']:+.2f} | | "
      f"{np.linalg.norm((np.array(p['axis_point_um']) - np.array(t['axis_point_um']))[:2]):.2f} (xy) | {p['n_wall']} wall beads |")
print()
print(f"Time ratio TomoDEM CLI / peer fit: {wall / peer_s:.1f} (the CLI figure includes process start-up and I/O).")
PY
