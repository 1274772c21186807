#!/usr/bin/env bash
# Analysis: `tomodem compare` of two ~2000-bead lists (truth of 3b_1 against a
# type III perturbation of itself, eps 30 um, different ids order kept) by
# position, against SciPy's linear_sum_assignment on the same lists; and the
# timing of a reduced sensitivity sweep.
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
echo "## Analysis (\`tomodem compare\`, \`tomodem sensitivity\`)"
echo
load_note
echo
d=$(phantom_cached 3b_1 3b_1_v40 --voxel-um 40)
"$T" perturb "$d/truth.csv" --type III --eps-um 30 --seed 7 --out "$WORK/an_pert.csv" >/dev/null
repeat 3 "$WORK/cmp" "$T" compare "$d/truth.csv" "$WORK/an_pert.csv" --json "$WORK/cmp.json"
peer=$(/usr/bin/python3 - "$d/truth.csv" "$WORK/an_pert.csv" <<'PY'
# peer: the same optimal assignment with SciPy (dense cost, gated pairs), median of 3
import csv, statistics, sys, time
import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist
def load(p):
    return np.array([[float(r["x_um"]), float(r["y_um"]), float(r["z_um"]), float(r["r_um"])] for r in csv.DictReader(open(p))])
ts = []
for _ in range(3):
    t = time.perf_counter()
    a, b = load(sys.argv[1]), load(sys.argv[2])
    c = cdist(a[:, :3], b[:, :3])
    gate = 2 * np.median(a[:, 3])
    c[c > gate] = 1e9
    i, j = linear_sum_assignment(c)
    ok = c[i, j] < 1e9
    eta = float(np.sqrt((c[i, j][ok] ** 2).sum()))
    ts.append(time.perf_counter() - t)
print(statistics.median(ts), int(ok.sum()), eta)
PY
)
read -r peer_s peer_m peer_eta <<<"$peer"
m=$(json_get "$WORK/cmp.json" matched); eta=$(json_get "$WORK/cmp.json" eta_um)
n=$(($(wc -l <"$d/truth.csv") - 1))
echo "| $n vs $n beads | wall (s) | peak RSS (MB) | matched | eta (µm) |"
echo "|---|---|---|---|---|"
printf '| tomodem compare (CLI, median of 3) | %s | %s | %s | %.1f |\n' "$(cat "$WORK/cmp.wall")" "$(cat "$WORK/cmp.rss")" "$m" "$eta"
printf '| SciPy cdist + linear_sum_assignment (in Python, median of 3) | %.3f | | %s | %.1f |\n' "$peer_s" "$peer_m" "$peer_eta"
echo
echo "Time ratio TomoDEM CLI / SciPy: $(ratio "$(cat "$WORK/cmp.wall")" "$peer_s") (the CLI figure includes process start-up, both CSV reads and the JSON write)."
echo
# reduced sensitivity sweep on the tiny phantom's scene, short phases
t=$(phantom_cached tiny tiny)
"$T" scene "$t/truth.csv" "$t/container.json" --preset S4_5 --out "$WORK/sens_scene.json" >/dev/null
/usr/bin/python3 - "$WORK/sens_scene.json" "$QUICK" <<'PY'
import json, sys
p, quick = sys.argv[1], sys.argv[2] == "1"
s = json.load(open(p))
s["phases"][0]["duration_s"], s["phases"][1]["duration_s"] = (0.05, 0.05) if quick else (0.07, 0.23)
s["beads_csv"] = s["beads_csv"]
json.dump(s, open(p, "w"), indent=1)
PY
# the scene refers to the beads by a path relative to itself: keep it reachable
cp "$t/truth.csv" "$WORK/$(json_get "$WORK/sens_scene.json" beads_csv)" 2>/dev/null || true
eps=$( ((QUICK)) && echo "10,40,70" || echo "10:100:30" )
rm -rf "$WORK/sens"
measure "$WORK/sens" "$T" sensitivity "$WORK/sens_scene.json" --type I,III --eps-um "$eps" --replicates 1 --workers 2 --out "$WORK/sens"
runs=$(($(wc -l <"$WORK/sens/runs.csv") - 1))
echo "Reduced sensitivity sweep (tiny phantom, $(($(wc -l <"$t/truth.csv") - 1)) beads, S4_5 law, phases $( ((QUICK)) && echo '0.05 + 0.05 s' || echo '0.07 + 0.23 s'), types I and III, eps $eps µm, 1 replicate, 2 workers): $runs runs in $(cat "$WORK/sens.wall") s wall, peak RSS $(cat "$WORK/sens.rss") MB."
