#!/usr/bin/env bash
# tools/fuzz.sh [SECONDS] [TARGET...]: builds the libFuzzer targets of
# tests/fuzz/ with clang (-fsanitize=fuzzer,address,undefined on the whole core)
# into build-fuzz/ and runs each for SECONDS (default 15). Targets: tiff
# beads_csv container_json scene_json liggghts_dump (default: all).
# Per target, first a replay of the committed corpus (tests/fuzz/corpus/<target>/
# and every saved crash in tests/fuzz/regressions/<target>/): a crash there is
# fatal (exit 1), the change under test brought an old bug back. Then random
# exploration: a new crash found there is printed loudly (sanitizer summary, the
# input as base64, the path it was saved under) but the exit stays 0, because a
# bug found by chance in CI is rarely the change's doing. TOMODEM_FUZZ_STRICT=1
# makes new crashes fatal too and copies them to tests/fuzz/regressions/<target>/,
# where the fuzz.<target>.replay ctest replays them (commit them with the fix).
# Exit 2: clang missing, configure or build failed.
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
STRICT="${TOMODEM_FUZZ_STRICT:-0}"
rc=0
found=0
for t in "${TARGETS[@]}"; do
  seeds="$ROOT/tests/fuzz/corpus/$t"
  work="$BUILD/corpus/$t"        # grows across runs; the seed corpus is never written
  crashes="$BUILD/crashes/$t"
  mkdir -p "$work" "$crashes"
  regress=()
  [[ -d "$ROOT/tests/fuzz/regressions/$t" ]] && regress=("$ROOT/tests/fuzz/regressions/$t")

  # 1. Replay of the committed corpus (seeds + every saved crash): a failure here
  #    is a regression of the change under test, so it is always fatal.
  if ! bash "$ROOT/tests/fuzz/replay.sh" "$BUILD/bin/fuzz_$t" "$seeds" "${regress[@]}" >"$BUILD/$t.replay.log" 2>&1; then
    rc=1
    say "$t: REPLAY FAILED: an input of tests/fuzz/corpus/$t or tests/fuzz/regressions/$t crashes again; log $BUILD/$t.replay.log"
    grep -E 'ERROR|SUMMARY|==[0-9]+==|runtime error|deadly signal|Running: ' "$BUILD/$t.replay.log" | tail -8 >&2
    continue
  fi

  # 2. Random exploration: a crash found here is most likely an old bug the
  #    change did not cause, so outside TOMODEM_FUZZ_STRICT=1 it is reported
  #    loudly (input as base64, saved under a named path) but does not fail.
  say "$t: replay ok; exploring for ${SECONDS_EACH}s"
  before=$(ls "$crashes" | sort)
  "$BUILD/bin/fuzz_$t" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=1024 -malloc_limit_mb=512 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$crashes/" \
    ${JOBS:+$( ((JOBS > 1)) && echo "-jobs=$JOBS -workers=$JOBS")} \
    "$work" "$seeds" "${regress[@]}" >"$BUILD/$t.log" 2>&1
  trc=$?
  new=$(comm -13 <(echo "$before") <(ls "$crashes" | sort) | grep . || true)
  # A crash found again keeps its old file name: libFuzzer names it in the log.
  new=$( (echo "$new"; grep -o 'Test unit written to .*' "$BUILD/$t.log" | sed 's#.*/##') | grep . | sort -u || true)
  if ((trc == 0)) && [[ -z $new ]]; then
    say "$t: ok ($(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$BUILD/$t.log" | grep -Eo '[0-9]+$' || echo '?') runs)"
    continue
  fi
  found=1
  ((STRICT == 1)) && rc=1
  say "================================================================================"
  say "$t: NEW CRASH FOUND by random exploration (rc $trc); log $BUILD/$t.log"
  grep -E 'ERROR|SUMMARY|==[0-9]+==|runtime error|deadly signal' "$BUILD/$t.log" | head -8 >&2
  for name in $new; do
    f="$crashes/$name"
    [[ -f $f ]] || continue
    if ((STRICT == 1)); then
      mkdir -p "$ROOT/tests/fuzz/regressions/$t"
      cp -n "$f" "$ROOT/tests/fuzz/regressions/$t/" && say "$t: saved as tests/fuzz/regressions/$t/$name (commit it with the fix)"
    else
      say "$t: input saved as $f ($(stat -c %s "$f") bytes); to keep it as a regression input:"
      say "      cp '$f' '$ROOT/tests/fuzz/regressions/$t/'"
    fi
    say "$t: the input as base64 (decode with: base64 -d > $name):"
    base64 -w 76 "$f" | head -200 >&2
  done
  if ((STRICT == 1)); then
    say "$t: FAILED (TOMODEM_FUZZ_STRICT=1)"
  else
    say "$t: not failing the run for it (set TOMODEM_FUZZ_STRICT=1 to make new crashes fatal)"
  fi
  say "================================================================================"
done
((found)) && ((STRICT != 1)) && say "new crashes were found (see above); exit status $rc: only replays of the committed corpus fail a non-strict run"
exit $rc
