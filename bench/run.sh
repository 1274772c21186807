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
    --help) echo "usage: ./tomodem bench [--quick] [--only PATTERN]"; echo "  runs bench/sections/*.sh (only those whose name contains PATTERN) and merges them into docs/benchmarks.md"; exit 0 ;;
    *) echo "tomodem bench: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
export WORK="${TOMODEM_BENCH_WORK:-$(mktemp -d /tmp/tomodem-bench.XXXXXX)}"
# the ITK peer compiles in minutes: keep it beside the build so runs reuse it
export ITK_PEER_DIR="${ITK_PEER_DIR:-$BUILD/itk-peer}"
out="$ROOT/docs/benchmarks.md"
mode=$( ((QUICK)) && echo "--quick" || echo "full")
commit=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
mkdir -p "$WORK/sections"
for s in "$ROOT"/bench/sections/*.sh; do
  [[ -n "$ONLY" && "$s" != *"$ONLY"* ]] && continue
  name=$(basename "$s" .sh)
  echo "tomodem bench: $name ..." >&2
  start=$(date +%s)
  body="$WORK/$name.md"
  if bash "$s" >"$body" 2>"$WORK/$name.err"; then status=ok; else
    rc=$?; status=failed
    { echo "## $name"; echo; echo "**This section failed** (exit $rc); its last lines:"; echo; echo '```'; tail -20 "$WORK/$name.err"; echo '```'; } >"$body"
  fi
  # each section carries its own stamp, so a section rerun with --only replaces
  # just that section and the others keep theirs
  { echo "<!-- bench:$name -->"
    sed -n '1p' "$body"
    echo
    echo "*Section run $(date -u '+%Y-%m-%d %H:%M UTC'), $mode, commit $commit, $(( $(date +%s) - start )) s.*"
    sed -n '2,$p' "$body"
    echo "<!-- /bench:$name -->"
  } >"$WORK/sections/$name.md"
  echo "tomodem bench: $name $status in $(( $(date +%s) - start )) s" >&2
done
# merge: sections run now replace their namesakes in the existing document;
# sections not run keep their previous text (dropped only when their script is gone)
/usr/bin/python3 - "$out" "$WORK/sections" "$ROOT/bench/sections" "$BUILD/bin/tomodem" <<'PY'
import os, re, subprocess, sys
out, new_dir, scripts_dir, tool = sys.argv[1:5]
old = {}
if os.path.exists(out):
    text = open(out, encoding="utf-8").read()
    for m in re.finditer(r"<!-- bench:(\S+) -->\n.*?<!-- /bench:\1 -->\n", text, re.S):
        old[m.group(1)] = m.group(0)
names = sorted(os.path.splitext(f)[0] for f in os.listdir(scripts_dir) if f.endswith(".sh"))
fresh = {os.path.splitext(f)[0]: open(os.path.join(new_dir, f), encoding="utf-8").read()
         for f in os.listdir(new_dir) if f.endswith(".md")}
def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True).stdout.strip()
    except OSError:
        return "unknown"
cpu = sh("lscpu | awk -F: '/Model name/ {gsub(/^ +/, \"\", $2); print $2; exit}'")
mem = sh("awk '/MemTotal/ {printf \"%.0f GB\", $2/1048576}' /proc/meminfo")
osn = sh(". /etc/os-release; echo \"$PRETTY_NAME\"")
ver = sh(f"'{tool}' --version | head -1")
head = f"""# Benchmarks

Written by `./tomodem bench`. Do not edit by hand. Each section states when it ran,
whether with `--quick` (shortened) or in full, and at which commit; `./tomodem bench
--only NAME` reruns one section and keeps the others.

- last written: {sh("date -u '+%Y-%m-%d %H:%M UTC'")}
- machine: {cpu}, {os.cpu_count()} cores, {mem} memory, {osn}
- TomoDEM: {ver}
- This machine is shared and noisy: times are medians of repeated runs, and every speed
  figure is a ratio against a peer run side by side in the same invocation.

"""
body = "".join((fresh.get(n) or old.get(n) or "") + ("\n" if (fresh.get(n) or old.get(n)) else "") for n in names)
tmp = out + ".partial"
with open(tmp, "w", encoding="utf-8") as f:
    f.write(head + body)
os.replace(tmp, out)
PY
echo "tomodem bench: wrote docs/benchmarks.md (scratch in $WORK)" >&2
