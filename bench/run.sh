#!/usr/bin/env bash
# ./tomodem bench: runs every bench/sections/NN_*.sh in order and writes
# docs/benchmarks.md with the machine, the date and every figure. Each section
# prints Markdown on stdout; it gets BUILD (the build dir), ROOT, WORK (a
# scratch dir) and QUICK=1 with --quick. A failed section is reported as
# failed in the document, never hidden.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ROOT BUILD="${TOMODEM_BUILD_DIR:-$ROOT/build}"
export QUICK=0
ONLY=""
while (($#)); do
  case "$1" in
    --quick) QUICK=1 ;;
    --only) ONLY="$2"; shift ;;
    --help) echo "usage: ./tomodem bench [--quick] [--only PATTERN]"; exit 0 ;;
    *) echo "tomodem bench: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
export WORK="${TOMODEM_BENCH_WORK:-$(mktemp -d /tmp/tomodem-bench.XXXXXX)}"
out="$ROOT/docs/benchmarks.md"
tmp="$out.partial.$$"
{
  echo "# Benchmarks"
  echo
  echo "Written by \`./tomodem bench\`$( ((QUICK)) && echo ' --quick'). Do not edit by hand."
  echo
  echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "- machine: $(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2; exit}'), $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GB", $2/1048576}' /proc/meminfo) memory, $(. /etc/os-release; echo "$PRETTY_NAME")"
  echo "- TomoDEM: $("$BUILD/bin/tomodem" --version | head -1), commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)"
  echo "- This machine is shared and noisy: times are medians of repeated runs, and every speed"
  echo "  figure is a ratio against a peer run side by side in the same invocation."
  echo
} >"$tmp"
for s in "$ROOT"/bench/sections/*.sh; do
  [[ -n "$ONLY" && "$s" != *"$ONLY"* ]] && continue
  name=$(basename "$s" .sh)
  echo "tomodem bench: $name ..." >&2
  start=$(date +%s)
  if bash "$s" >"$WORK/$name.md" 2>"$WORK/$name.err"; then
    cat "$WORK/$name.md" >>"$tmp"
  else
    { echo "## $name"; echo; echo "**This section failed** (exit $?); its last lines:"; echo; echo '```'; tail -20 "$WORK/$name.err"; echo '```'; } >>"$tmp"
  fi
  echo >>"$tmp"
  echo "tomodem bench: $name done in $(( $(date +%s) - start )) s" >&2
done
mv "$tmp" "$out"
echo "tomodem bench: wrote docs/benchmarks.md (scratch in $WORK)" >&2
