#!/usr/bin/env bash
# Google Benchmark kernels (medians of 5 repetitions).
set -euo pipefail
echo "## Kernels (Google Benchmark, median of 5)"
echo
if [[ ! -x "$BUILD/bin/tomodem_bench" ]]; then echo "No kernel benchmarks built."; exit 0; fi
# the TIFF I/O kernels and the container fit are reported in their own sections (10, 40)
if [[ -z "$("$BUILD/bin/tomodem_bench" --benchmark_list_tests '--benchmark_filter=-Tiff|FitContainer' 2>/dev/null)" ]]; then
  echo "No kernels beyond the volume I/O ones, which the Volume I/O section reports."; exit 0
fi
"$BUILD/bin/tomodem_bench" '--benchmark_filter=-Tiff|FitContainer' --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_format=json --benchmark_min_time=$( ((QUICK)) && echo 0.05 || echo 0.3 ) >"$WORK/kernels.json"
/usr/bin/python3 - "$WORK/kernels.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print("| kernel | median time | items/s |")
print("|---|---|---|")
for b in d["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    ips = b.get("items_per_second")
    print(f"| {b['run_name']} | {b['real_time']:.3g} {b['time_unit']} | {ips:.3g} |" if ips else f"| {b['run_name']} | {b['real_time']:.3g} {b['time_unit']} | |")
PY
