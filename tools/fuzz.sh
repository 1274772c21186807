#!/usr/bin/env bash
# tools/fuzz.sh [SECONDS] [TARGET...]: builds the libFuzzer targets of
# tests/fuzz/ with clang (-fsanitize=fuzzer,address,undefined on the whole core)
# into build-fuzz/ and runs each for SECONDS (default 15). Targets: tiff
# beads_csv container_json scene_json liggghts_dump (default: all).
# Exits non-zero if any target crashes, leaks or exceeds its memory limit; the
# crashing input is copied to tests/fuzz/regressions/<target>/, where the
# fuzz.<target>.replay ctest replays it from then on (commit it with the fix).
# CI: `tools/fuzz.sh 10`. Longer (docs/reliability.md): `tools/fuzz.sh 3600`.
# FUZZ_JOBS=N runs N processes per target (default 1); FUZZ_BUILD_DIR moves build-fuzz/.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SECONDS_EACH="${1:-15}"
shift || true
TARGETS=("$@")
((${#TARGETS[@]})) || TARGETS=(tiff beads_csv container_json scene_json liggghts_dump)
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
JOBS="${FUZZ_JOBS:-1}"
say() { echo "fuzz: $*" >&2; }

command -v clang++ >/dev/null || { say "clang++ not found (./tomodem setup installs clang and libclang-rt-14-dev)"; exit 2; }
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g"
cmake -S "$ROOT" -B "$BUILD" -DTOMODEM_FUZZ=ON -DTOMODEM_JAVA=OFF -DTOMODEM_BENCH=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" >"$BUILD.configure.log" 2>&1 ||
  { tail -30 "$BUILD.configure.log" >&2; say "configure failed (log: $BUILD.configure.log)"; exit 2; }
build_targets=()
for t in "${TARGETS[@]}"; do build_targets+=(--target "fuzz_$t"); done
cmake --build "$BUILD" "${build_targets[@]}" -j"${FUZZ_BUILD_JOBS:-2}" >"$BUILD.build.log" 2>&1 ||
  { grep -E -A8 'error' "$BUILD.build.log" | head -60 >&2; say "build failed (log: $BUILD.build.log)"; exit 2; }

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
rc=0
for t in "${TARGETS[@]}"; do
  seeds="$ROOT/tests/fuzz/corpus/$t"
  work="$BUILD/corpus/$t"        # grows across runs; the seed corpus is never written
  crashes="$BUILD/crashes/$t"
  mkdir -p "$work" "$crashes"
  regress=()
  [[ -d "$ROOT/tests/fuzz/regressions/$t" ]] && regress=("$ROOT/tests/fuzz/regressions/$t")
  say "$t: ${SECONDS_EACH}s"
  before=$(ls "$crashes" | wc -l)
  "$BUILD/bin/fuzz_$t" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=1024 -malloc_limit_mb=512 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$crashes/" \
    ${JOBS:+$( ((JOBS > 1)) && echo "-jobs=$JOBS -workers=$JOBS")} \
    "$work" "$seeds" "${regress[@]}" >"$BUILD/$t.log" 2>&1
  trc=$?
  after=$(ls "$crashes" | wc -l)
  if ((trc != 0 || after > before)); then
    rc=1
    say "$t: FAILED (rc $trc); log $BUILD/$t.log"
    grep -E 'ERROR|SUMMARY|==[0-9]+==|runtime error|deadly signal' "$BUILD/$t.log" | head -8 >&2
    mkdir -p "$ROOT/tests/fuzz/regressions/$t"
    for f in "$crashes"/*; do
      [[ -e "$f" ]] || continue
      cp -n "$f" "$ROOT/tests/fuzz/regressions/$t/" && say "$t: saved $(basename "$f") as a regression input"
    done
  else
    say "$t: ok ($(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$BUILD/$t.log" | grep -Eo '[0-9]+$' || echo '?') runs)"
  fi
done
exit $rc
