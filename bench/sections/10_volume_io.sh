#!/usr/bin/env bash
# Volume I/O: slab throughput of TiffStackWriter / TiffSlabReader (Google
# Benchmark kernels in bench/kernels/volume_io.cpp, 512 x 512 x 128 8-bit),
# the kernel binary's peak memory, and tifffile (Python) writing and reading
# the same-sized stack side by side as the peer.
set -euo pipefail
source "$ROOT/bench/lib.sh"
echo "## Volume I/O"
echo
load_note
echo
if [[ ! -x "$BUILD/bin/tomodem_bench" ]]; then echo "tomodem_bench not built (libbenchmark-dev missing?)."; exit 0; fi
measure "$WORK/vio" "$BUILD/bin/tomodem_bench" --benchmark_filter=Tiff --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_format=json \
  --benchmark_min_time=$( ((QUICK)) && echo 0.05 || echo 0.5 )
cp "$WORK/vio.stdout" "$WORK/vio.json"
peer="$WORK/vio_peer.json"
/usr/bin/python3 - "$peer" "$WORK" <<'PY' || echo '{}' >"$peer"
# tifffile peer: the same 512 x 512 x 128 8-bit pattern, written and read whole.
import json, os, statistics, sys, time
import numpy as np, tifffile
out, work = sys.argv[1], sys.argv[2]
path = os.path.join(work, "vio_peer.tif")
a = (np.random.default_rng(1).integers(0, 256, size=(128, 512, 512))).astype(np.uint8)
w, r = [], []
for _ in range(3):
    t = time.perf_counter(); tifffile.imwrite(path, a, imagej=True); w.append(time.perf_counter() - t)
    t = time.perf_counter(); b = tifffile.imread(path); r.append(time.perf_counter() - t)
    assert b.shape == a.shape
os.remove(path)
json.dump({"write_s": statistics.median(w), "read_s": statistics.median(r), "bytes": a.nbytes}, open(out, "w"))
PY
/usr/bin/python3 - "$WORK/vio.json" "$peer" "$(cat "$WORK/vio.rss")" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); p = json.load(open(sys.argv[2])); rss = sys.argv[3]
print("| kernel (slab height in slices) | median time per 32 MiB stack | throughput MB/s |")
print("|---|---|---|")
best = {}
for b in d["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    mbs = b["bytes_per_second"] / 1e6
    kind = "write" if "Writer" in b["run_name"] else "read"
    best[kind] = max(best.get(kind, 0), mbs)
    print(f"| {b['run_name']} | {b['real_time']:.3g} {b['time_unit']} | {mbs:.0f} |")
print()
if p.get("bytes"):
    pw, pr = p["bytes"] / p["write_s"] / 1e6, p["bytes"] / p["read_s"] / 1e6
    print("| peer, same stack, whole in memory (median of 3) | throughput MB/s | TomoDEM best slab / peer |")
    print("|---|---|---|")
    print(f"| tifffile.imwrite (imagej=True) | {pw:.0f} | {best.get('write', 0) / pw:.2f} |")
    print(f"| tifffile.imread | {pr:.0f} | {best.get('read', 0) / pr:.2f} |")
    print()
print(f"Peak resident memory of the kernel binary (writer slabs + one 32 MiB reference stack): {rss} MB. "
      "The reader holds only the slab it is asked for; the peer holds the whole stack.")
print("Files are in the page cache after the first pass, so these are CPU/memcpy-bound figures, not disk figures.")
PY
