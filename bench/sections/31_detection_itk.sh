#!/usr/bin/env bash
# Detection against the second peer of issue 4: ITK's Maurer distance map +
# morphological watershed from h-maxima markers (bench/peers/itk_segment.cpp,
# built standalone by bench/peers/build_itk_peer.sh, cached), at 1 and 2 ITK
# threads, side by side in the same invocation with `tomodem segment` on the
# same phantoms and downsample factors; all scored against truth.csv with
# `tomodem compare` by the shared bench/score_detection.py (the columns of
# section 30), plus ITK's wall time per stage. ITK missing: says so, exits 0.
set -euo pipefail
source "$ROOT/bench/lib.sh"
T="$BUILD/bin/tomodem"
echo "## Detection peer: ITK"
echo
if ! peer=$(bash "$ROOT/bench/peers/build_itk_peer.sh" 2>"$WORK/itk_peer_build.err" | tail -1); then
  rc=$(grep -q 'ITK not found' "$WORK/itk_peer_build.err" && echo 3 || echo 1)
  if ((rc == 3)); then
    echo "ITK is not installed here (Debian: \`apt-get install libinsighttoolkit5-dev\`, listed in"
    echo "tools/packages-bench.txt): this section was skipped."
    exit 0
  fi
  cat "$WORK/itk_peer_build.err" >&2
  exit 1
fi
load_note
echo
# the ITK the peer was built against (second field of the build stamp: ITK's cmake dir)
itk_version=$(awk '{print $2}' "$(dirname "$peer")/stamp" | sed 's/.*ITK-//')
# (phantom, downsample factors); --quick keeps the cheap part
if [[ -n "${DET_ITK_RUNS:-}" ]]; then runs=("$DET_ITK_RUNS"); elif ((QUICK)); then runs=("small 1 2" "medium 2"); else runs=("small 1 2" "medium 1 2"); fi
rows="$WORK/detection_itk_rows.csv"
stages="$WORK/detection_itk_stages.csv"
echo "phantom,tool,downsample,wall_s,rss_mb,json,beads_csv" >"$rows"
echo "phantom,downsample,threads,prefix" >"$stages"
same_bytes=yes
for spec in "${runs[@]}"; do
  read -r ph dss <<<"$spec"
  d=$(phantom_cached "$ph" "$ph")
  vox=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["voxel_um"][0])' "$d/params.json")
  for ds in $dss; do
    # full runs at downsample >= 2 are short: median of 3; the rest single runs
    n=1; ((QUICK == 0 && ds >= 2)) && n=$(reps short)
    o="$WORK/detitk_${ph}_ds$ds"
    repeat "$n" "$o" "$T" segment "$d/tomogram.tif" --out "$o.csv" --downsample "$ds" --threads 2
    "$T" compare "$d/truth.csv" "$o.csv" --json "$o.cmp.json" --pairs "$o.pairs.csv" >/dev/null
    echo "$ph,tomodem,$ds,$(cat "$o.wall"),$(cat "$o.rss"),$o.cmp.json,$o.csv" >>"$rows"
    for th in 1 2; do
      p="$WORK/detitk_${ph}_ds${ds}_itk${th}"
      repeat "$n" "$p" "$peer" "$d/tomogram.tif" "$p.csv" --voxel-um "$vox" --bead-radius-um 275 \
        --downsample "$ds" --container "$d/container.json" --threads "$th"
      "$T" compare "$d/truth.csv" "$p.csv" --json "$p.cmp.json" --pairs "$p.pairs.csv" >/dev/null
      echo "$ph,itk-${th}t,$ds,$(cat "$p.wall"),$(cat "$p.rss"),$p.cmp.json,$p.csv" >>"$rows"
      echo "$ph,$ds,$th,$p" >>"$stages"
    done
    cmp -s "$WORK/detitk_${ph}_ds${ds}_itk1.csv" "$WORK/detitk_${ph}_ds${ds}_itk2.csv" || same_bytes=no
  done
done
/usr/bin/python3 "$ROOT/bench/score_detection.py" "$rows" "$WORK" --peer itk-1t --peer itk-2t --ratio-on-peer-rows \
  --labels "tomodem=TomoDEM (2 threads)" "itk-1t=ITK $itk_version (1 thread)" "itk-2t=ITK $itk_version (2 threads)" \
  --png "$ROOT/docs/images/bench_detection_itk.png" --png-ref images/bench_detection_itk.png \
  --title "Detection vs ITK: time against error"
echo
echo "\`time vs peer\` < 1: TomoDEM is faster. On a TomoDEM row it is TomoDEM's wall time over the faster ITK"
echo "run; on an ITK row, TomoDEM's wall time over that row's. Errors are over the matched pairs (\`tomodem"
echo "compare\`); a false bead has no truth partner. The ITK peer is the textbook pipeline in stock ITK $itk_version"
echo "filters: block mean (BinShrink), recursive Gaussian (sigma 1 voxel), Otsu inside the container, opening"
echo "(ball radius 1), fill holes, SignedMaurerDistanceMap, h-maxima markers (h = 0.15 bead radius: tuned"
echo "in the peer's favour against the truth of these phantoms, where 0.3 under-segments and 0.1 over-segments),"
echo "MorphologicalWatershedFromMarkers on the negated distance, centroid and volume-equivalent radius"
echo "(LabelImageToShapeLabelMap), regions outside 0.4-2 bead radii dropped as for the scikit-image peer. It"
echo "is given the true container.json and the mean bead radius (TomoDEM estimates both from the image)."
echo "ITK's bead lists at 1 and 2 threads are byte-identical: $same_bytes. $( ((QUICK)) && echo 'Single runs (--quick).' || echo 'Downsample >= 2: medians of 3 runs; downsample 1: single runs (long).')"
echo
echo "ITK wall time per stage (s, from the peer's stderr; medians over the repetitions):"
echo
/usr/bin/python3 - "$stages" <<'PY'
import csv, glob, re, statistics, sys
names, table = [], []
for r in csv.DictReader(open(sys.argv[1])):
    per = {}
    for f in sorted(glob.glob(r["prefix"] + ".[0-9]*.time")):
        for m in re.finditer(r"^itk_segment: stage (\S+) ([0-9.]+) s$", open(f).read(), re.M):
            per.setdefault(m.group(1), []).append(float(m.group(2)))
            if m.group(1) not in names:
                names.append(m.group(1))
    table.append((r, {k: statistics.median(v) for k, v in per.items()}))
print("| phantom | downsample | ITK threads | " + " | ".join(names) + " | sum |")
print("|---|---|---|" + "---|" * (len(names) + 1))
for r, t in table:
    print(f"| {r['phantom']} | {r['downsample']} | {r['threads']} | "
          + " | ".join(f"{t.get(n, float('nan')):.2f}" for n in names) + f" | {sum(t.values()):.2f} |")
PY
