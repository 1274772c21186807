#!/usr/bin/env bash
# Analysis: `tomodem compare` of two ~2000-bead lists (truth of 3b_1 against a
# type III perturbation of itself, eps 30 um, different ids order kept) by
# position, against SciPy's linear_sum_assignment on the same lists; and the
# sweep-time target of issue 7: a sensitivity sweep of the S4_5 scene (1105
# beads, 0.07 + 0.23 s) beside one plain `tomodem simulate` of the same scene
# (the peer: the same simulation outside the sweep). --quick: types I and III
# at eps 50 um, 1 replicate (2 runs + the unperturbed reference); full: the
# whole 114-run sweep (types I-III, eps 10:100:5, 2 replicates).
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
# the sweep-time target: S4_5 on the 4_5 phantom's truth (cached by section 50)
d45=$(phantom_cached 4_5 4_5_v50 --voxel-um 50)
"$T" scene "$d45/truth.csv" "$d45/container.json" --preset S4_5 --out "$WORK/sens_scene.json" >/dev/null
nb=$(($(wc -l <"$d45/truth.csv") - 1))
if ((QUICK)); then types=I,III; eps=50; reps_=1; else types=I,II,III; eps=10:100:5; reps_=2; fi
cpu_of() { awk -F': ' '/User time|System time/ {s += $2} END {printf "%.1f\n", s}' "$1.time"; }
rm -rf "$WORK/sens_plain" "$WORK/sens"
measure "$WORK/sens_plain" "$T" simulate "$WORK/sens_scene.json" --out "$WORK/sens_plain" --threads 1 --energy-every-s 1
measure "$WORK/sens" "$T" sensitivity "$WORK/sens_scene.json" --type "$types" --eps-um "$eps" --replicates "$reps_" --workers 2 --out "$WORK/sens"
runs=$(($(wc -l <"$WORK/sens/runs.csv") - 1))
sims=$((runs + 1))  # the runs and the unperturbed reference
w1=$(cat "$WORK/sens_plain.wall"); ws=$(cat "$WORK/sens.wall")
c1=$(cpu_of "$WORK/sens_plain"); cs=$(cpu_of "$WORK/sens")
echo "### Sensitivity sweep time (issue 7 target: 114 runs of a ~1000-bead scene under 15 min on 2 cores)"
echo
echo "Scene S4_5 on the 4_5 phantom's truth ($nb beads, dt 10 µs, 0.07 s closed + 0.23 s open), types $types, eps $eps µm, $reps_ replicate(s), \`--workers 2\`: $runs runs + the unperturbed reference = $sims simulations. Peer: one \`tomodem simulate --threads 1\` of the same scene, run just before in this section. Load average now: $(cut -d' ' -f1-3 /proc/loadavg)."
echo
echo "| run | simulations | wall (s) | CPU user+sys (s) | wall per simulation (s) | peak RSS (MB) |"
echo "|---|---|---|---|---|---|"
printf '| tomodem simulate (peer) | 1 | %s | %s | %s | %s |\n' "$w1" "$c1" "$w1" "$(cat "$WORK/sens_plain.rss")"
printf '| tomodem sensitivity --workers 2 | %s | %s | %s | %s | %s |\n' "$sims" "$ws" "$cs" "$(awk -v a="$ws" -v n="$sims" 'BEGIN {printf "%.1f", a / n}')" "$(cat "$WORK/sens.rss")"
echo
echo "Sweep wall / ($sims x peer wall): $(ratio "$ws" "$(awk -v a="$w1" -v n="$sims" 'BEGIN {print a * n}')") (0.5 would be two workers on two free cores)."
if ((QUICK)); then
  echo "Projected full sweep (115 simulations) at this sweep's wall per simulation: $(awk -v a="$ws" -v n="$sims" 'BEGIN {printf "%.1f", a / n * 115 / 60}') min; on two free cores (CPU per simulation / 2): $(awk -v c="$cs" -v n="$sims" 'BEGIN {printf "%.1f", c / n * 115 / 2 / 60}') min."
else
  echo "The full sweep took $(awk -v a="$ws" 'BEGIN {printf "%.1f", a / 60}') min wall ($(awk -v c="$cs" 'BEGIN {printf "%.1f", c / 60}') CPU min; on two free cores CPU / 2 = $(awk -v c="$cs" 'BEGIN {printf "%.1f", c / 2 / 60}') min)."
fi
