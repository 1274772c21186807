#!/usr/bin/env bash
# replay.sh FUZZER DIR...: runs the fuzz target once on every file in the given
# folders (seed corpus, saved crashes); non-zero if any input crashes it.
set -uo pipefail
fuzzer="$1"; shift
shopt -s nullglob
files=()
for d in "$@"; do files+=("$d"/*); done
((${#files[@]})) || { echo "no inputs in $*"; exit 1; }
exec "$fuzzer" -rss_limit_mb=1024 -malloc_limit_mb=512 "${files[@]}"
