#!/usr/bin/env bash
# Detection on the paper-size tomograph (issue 4: 1599 x 1599 x ~2000 voxels of
# 4 um, 5 GB, end to end in at most 10 minutes with at most 8 GB): the 4_5
# preset rendered at full resolution (section 20 renders it without --quick and
# leaves it in the scratch folder), `tomodem segment` with every default (the
# automatic detection scale, refinement at full resolution from the TIFF by
# slabs), scored against truth.csv. No peer here: both peers hold the whole
# stack in memory as floats (over 20 GB), which this machine does not have.
# Only without --quick.
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
echo "## Detection at the paper's size (\`tomodem segment\` on the full 4_5 phantom)"
echo
load_note
echo
if ((QUICK)); then echo "Runs only without --quick (it renders or reuses a 5.4 GB phantom)."; exit 0; fi
d=$(phantom_cached 4_5 4_5)
o="$WORK/det_4_5_full"
measure "$o" "$T" segment "$d/tomogram.tif" --out "$o.csv" --report "$o.report.json" --threads 2
"$T" compare "$d/truth.csv" "$o.csv" --json "$o.cmp.json" --pairs "$o.pairs.csv" >/dev/null
/usr/bin/python3 - "$d" "$o" <<'PY'
import csv, json, math, statistics, sys, os
d, o = sys.argv[1:3]
tr = {r["id"]: r for r in csv.DictReader(open(f"{d}/truth.csv"))}
ot = {r["id"]: r for r in csv.DictReader(open(f"{o}.csv"))}
pairs = list(csv.DictReader(open(f"{o}.pairs.csv")))
cmp = json.load(open(f"{o}.cmp.json")); rep = json.load(open(f"{o}.report.json"))
R = statistics.mean(float(r["r_um"]) for r in tr.values())
dc = [float(p["displacement_um"]) for p in pairs]
dr = [float(ot[p["id_other"]]["r_um"]) - float(tr[p["id_ref"]]["r_um"]) for p in pairs]
rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))
time = open(f"{o}.time").read()
cpu = sum(float(l.split(": ")[1]) for l in time.splitlines() if "User time" in l or "System time" in l)
wall = float(open(f"{o}.wall").read()); rss = open(f"{o}.rss").read().strip()
size = os.path.getsize(f"{d}/tomogram.tif") / 1e9
vox = json.load(open(f"{d}/params.json"))["voxel_um"]
vox = vox[0] if isinstance(vox, list) else vox
print(f"Tomogram {size:.1f} GB, {' x '.join(str(v) for v in json.load(open(f'{d}/params.json'))['dims'])} voxels of {vox} µm, "
      f"{len(tr)} beads, mean radius {R:.1f} µm ({R / vox:.0f} voxels). Detection at 1/{rep['downsample']} scale "
      f"(bead radius {rep['detection_radius_vox']:.1f} voxels there), refinement at full resolution.")
print()
print("| wall (s) | CPU (s) | peak RSS (MB) | found / truth | false | centre RMS | centre median | radius RMS | radius median abs | radius bias |")
print("|---|---|---|---|---|---|---|---|---|---|")
print(f"| {wall:.0f} | {cpu:.0f} | {rss} | {cmp['matched']} / {len(tr)} | {cmp['unmatched_other']} | "
      f"{rms(dc):.2f} µm ({100 * rms(dc) / R:.2f} % of R) | {statistics.median(dc):.3f} µm | "
      f"{rms(dr):.2f} µm ({100 * rms(dr) / R:.2f} %) | {statistics.median(abs(x) for x in dr):.3f} µm | "
      f"{statistics.mean(dr):+.3f} µm ({statistics.mean(dr) / vox:+.3f} voxel) |")
print()
print("Per stage (wall s / peak RSS MB): " + ", ".join(f"{s['stage']} {s['wall_s']:.0f} / {s['peak_rss_mb']:.0f}" for s in rep["stages"]) + ".")
big = sorted(dr, key=abs)[-max(1, len(dr) // 100):]
print(f"The worst 1 % of radius errors ({len(big)} beads) lie between {min(big):+.1f} and {max(big):+.1f} µm; without them the "
      f"radius RMS is {rms(sorted(dr, key=abs)[:-len(big)]):.2f} µm. Targets (issue 4): 10 min, 8 GB, 0.5 % of R.")
PY
