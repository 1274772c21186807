#!/usr/bin/env bash
# Detection end to end: `tomodem segment` on the small and medium phantoms at
# several --downsample factors, scored against truth.csv with `tomodem compare`
# (detection rate, false beads, centre and radius errors), side by side with the
# scikit-image + SciPy peer (bench/peers/skimage_segment.py) on the same files;
# a PNG plot of time against centre error.
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
echo "## Detection (\`tomodem segment\` vs scikit-image + SciPy)"
echo
load_note
echo
# (phantom, voxel um, downsample factors): detection at full, 1/2 and 1/4
# scale, each with refinement at full resolution and without (--no-refine);
# --quick keeps the small phantom at full and 1/2 scale
if [[ -n "${DET_RUNS:-}" ]]; then runs=("$DET_RUNS"); elif ((QUICK)); then runs=("small 25 1 2"); else runs=("small 25 1 2 4" "medium 27.5 1 2 4"); fi
# skimage_run PREFIX PHANTOM_DIR VOXEL_UM K: the peer on that phantom at 1/K, under measure
skimage_run() {
  measure "$1" /usr/bin/python3 "$ROOT/bench/peers/skimage_segment.py" "$2/tomogram.tif" "$1.csv" \
    --voxel-um "$3" --bead-radius-um 275 --downsample "$4" --container "$2/container.json"
}
rows="$WORK/detection_rows.csv"
echo "phantom,tool,downsample,wall_s,rss_mb,json,beads_csv" >"$rows"
for spec in "${runs[@]}"; do
  read -r ph vox dss <<<"$spec"
  d=$(phantom_cached "$ph" "$ph")
  for ds in $dss; do
    o="$WORK/det_${ph}_ds$ds"
    measure "$o" "$T" segment "$d/tomogram.tif" --out "$o.csv" --downsample "$ds" --threads 2
    "$T" compare "$d/truth.csv" "$o.csv" --json "$o.cmp.json" --pairs "$o.pairs.csv" >/dev/null
    echo "$ph,tomodem,$ds,$(cat "$o.wall"),$(cat "$o.rss"),$o.cmp.json,$o.csv" >>"$rows"
    n="$WORK/det_${ph}_ds${ds}_norefine"
    measure "$n" "$T" segment "$d/tomogram.tif" --out "$n.csv" --downsample "$ds" --threads 2 --no-refine
    "$T" compare "$d/truth.csv" "$n.csv" --json "$n.cmp.json" --pairs "$n.pairs.csv" >/dev/null
    echo "$ph,tomodem --no-refine,$ds,$(cat "$n.wall"),$(cat "$n.rss"),$n.cmp.json,$n.csv" >>"$rows"
    p="$WORK/det_${ph}_ds${ds}_skimage"
    if skimage_run "$p" "$d" "$vox" "$ds"; then
      "$T" compare "$d/truth.csv" "$p.csv" --json "$p.cmp.json" --pairs "$p.pairs.csv" >/dev/null
      echo "$ph,skimage,$ds,$(cat "$p.wall"),$(cat "$p.rss"),$p.cmp.json,$p.csv" >>"$rows"
    fi
  done
done
# The issue's speed target, side by side: TomoDEM detecting at 1/2 (refined at
# full resolution) against the peer at full scale, its most accurate and the
# one with the most beads found per false bead; 3 interleaved pairs, medians.
# (Not in --quick: the full-scale peer is most of this section's time.)
target="$WORK/detection_target.csv"
echo "phantom,rep,tomodem_s,peer_s" >"$target"
if ((!QUICK)) && [[ -z "${DET_RUNS:-}" ]]; then
  for spec in "small 25" "medium 27.5"; do
    read -r ph vox <<<"$spec"
    d=$(phantom_cached "$ph" "$ph")
    for rep in 1 2 3; do
      o="$WORK/det_target_${ph}_$rep"
      measure "$o" "$T" segment "$d/tomogram.tif" --out "$o.csv" --downsample 2 --threads 2
      skimage_run "$o.peer" "$d" "$vox" 1
      echo "$ph,$rep,$(cat "$o.wall"),$(cat "$o.peer.wall")" >>"$target"
    done
  done
fi
/usr/bin/python3 - "$rows" "$WORK" "$ROOT/docs/images/bench_detection.png" "$target" <<'PY'
import csv, json, math, statistics, sys
rows, work, png, target = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
out = []
for r in csv.DictReader(open(rows)):
    c = json.load(open(r["json"]))
    truth_n = c["matched"] + c["unmatched_reference"]
    pairs = list(csv.DictReader(open(r["json"].replace(".cmp.json", ".pairs.csv"))))
    phantom_dir = f"{work}/phantoms/{r['phantom']}"
    tr = {p["id"]: float(p["r_um"]) for p in csv.DictReader(open(f"{phantom_dir}/truth.csv"))}
    ot = {p["id"]: float(p["r_um"]) for p in csv.DictReader(open(r["beads_csv"]))}
    d = [float(p["displacement_um"]) for p in pairs]
    dr = [ot[p["id_other"]] - tr[p["id_ref"]] for p in pairs]
    out.append(dict(r, truth=truth_n, matched=c["matched"], false=c["unmatched_other"],
                    rate=c["matched"] / truth_n, med=statistics.median(d) if d else math.nan,
                    rms=math.sqrt(sum(x * x for x in d) / len(d)) if d else math.nan,
                    rbias=statistics.mean(dr) if dr else math.nan,
                    rrms=math.sqrt(sum(x * x for x in dr) / len(dr)) if dr else math.nan))
print("| phantom | tool | downsample | wall (s) | peak RSS (MB) | detected / truth | false beads | median centre err (µm) | RMS centre err (µm) | radius bias (µm) | RMS radius err (µm) | time vs peer |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
wall = {(o["phantom"], o["tool"], o["downsample"]): float(o["wall_s"]) for o in out}
for o in out:
    peer = wall.get((o["phantom"], "skimage", o["downsample"]))
    ratio = f"{float(o['wall_s']) / peer:.2f}" if o["tool"] != "skimage" and peer else ""
    print(f"| {o['phantom']} | {o['tool']} | {o['downsample']} | {float(o['wall_s']):.1f} | {o['rss_mb']} | "
          f"{o['matched']} / {o['truth']} ({100 * o['rate']:.1f} %) | {o['false']} | {o['med']:.2f} | {o['rms']:.2f} | "
          f"{o['rbias']:+.2f} | {o['rrms']:.2f} | {ratio} |")
print()
print("Centre and radius errors are over the matched pairs (`tomodem compare`, optimal assignment with radius "
      "agreement); a false bead is one in the detected list with no truth partner. `time vs peer` < 1: TomoDEM "
      "is faster. `downsample` K: detection on K x K x K block means (1 = full scale); `tomodem` then refines every "
      "bead at full resolution, `tomodem --no-refine` keeps the detection-scale fit (volume-equivalent sphere). "
      "The peer runs one thread (SciPy/scikit-image), TomoDEM `--threads 2`; single runs (long). The peer is given "
      "the true container.json and bead radius (TomoDEM estimates both from the image).")
pairs_t = list(csv.DictReader(open(target)))
if pairs_t:
    print()
    print("Speed target (issue 4), 3 interleaved pairs: `tomodem segment --downsample 2` (refined at full resolution) "
          "against the peer at full scale; medians, and the errors of the table's rows for these two runs.")
    print()
    print("| phantom | TomoDEM 1/2 (s) | skimage full (s) | TomoDEM faster by | TomoDEM found / RMS centre | skimage found / RMS centre |")
    print("|---|---|---|---|---|---|")
    for ph in dict.fromkeys(p["phantom"] for p in pairs_t):
        t = statistics.median(float(p["tomodem_s"]) for p in pairs_t if p["phantom"] == ph)
        k = statistics.median(float(p["peer_s"]) for p in pairs_t if p["phantom"] == ph)
        acc = {o["tool"]: o for o in out if o["phantom"] == ph and
               ((o["tool"] == "tomodem" and o["downsample"] == "2") or (o["tool"] == "skimage" and o["downsample"] == "1"))}
        a = lambda tool: (f"{100 * acc[tool]['rate']:.1f} % / {acc[tool]['rms']:.2f} µm" if tool in acc else "")
        print(f"| {ph} | {t:.2f} | {k:.2f} | {k / t:.1f}x | {a('tomodem')} | {a('skimage')} |")
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for tool, m in (("tomodem", "o"), ("tomodem --no-refine", "^"), ("skimage", "s")):
        pts = [o for o in out if o["tool"] == tool]
        ax.scatter([float(o["wall_s"]) for o in pts], [o["rms"] for o in pts], marker=m, label=tool)
        for o in pts:
            ax.annotate(f"{o['phantom']} /{o['downsample']}", (float(o["wall_s"]), o["rms"]), fontsize=7)
    ax.set_xscale("log"); ax.set_yscale("log")
    ax.set_xlabel("wall time (s)"); ax.set_ylabel("RMS centre error (µm)"); ax.legend()
    ax.set_title("Detection: time against error")
    fig.tight_layout(); fig.savefig(png, dpi=100)
    print(); print("![time against centre error](images/bench_detection.png)")
except ImportError:
    print(); print("(matplotlib missing: no plot)")
PY
