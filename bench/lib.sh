# Helpers for bench sections: source "$ROOT/bench/lib.sh".
# measure OUT_PREFIX CMD...: runs CMD under /usr/bin/time -v, writes
#   OUT_PREFIX.wall (seconds) and OUT_PREFIX.rss (peak resident MB).
measure() {
  local prefix="$1"; shift
  /usr/bin/time -v "$@" >"$prefix.stdout" 2>"$prefix.time" || { tail -5 "$prefix.time" >&2; return 1; }
  awk -F': ' '/Elapsed \(wall clock\)/ {n=split($2,a,":"); s=0; for(i=1;i<=n;i++) s=s*60+a[i]; print s}' "$prefix.time" >"$prefix.wall"
  awk -F': ' '/Maximum resident set size/ {printf "%.0f\n", $2/1024}' "$prefix.time" >"$prefix.rss"
}
# median of numbers on stdin
median() { sort -g | awk '{a[NR]=$1} END {if (NR==0) {print "nan"} else if (NR%2) {print a[(NR+1)/2]} else {print (a[NR/2]+a[NR/2+1])/2}}'; }
# repeat N OUT_PREFIX CMD...: runs CMD N times under measure; writes
#   OUT_PREFIX.wall / .rss as the medians of the N runs (one value each).
repeat() {
  local n="$1" prefix="$2"; shift 2
  local i
  for ((i = 1; i <= n; i++)); do measure "$prefix.$i" "$@" || return 1; done
  cat "$prefix".[0-9]*.wall | median >"$prefix.wall"
  cat "$prefix".[0-9]*.rss | median >"$prefix.rss"
}
# reps SHORT: 3 repetitions for short runs, 1 for long ones (the brief's rule).
reps() { [[ "$1" == short ]] && echo 3 || echo 1; }
# phantom_cached PRESET DIR [ARGS...]: a phantom of seed 1 in $WORK/phantoms/DIR,
#   generated once per scratch dir and reused by later sections (same seed,
#   same bytes, so reuse changes no figure; section 20 times fresh ones).
phantom_cached() {
  local preset="$1" dir="$WORK/phantoms/$2"; shift 2
  if [[ ! -s "$dir/truth.csv" ]]; then
    mkdir -p "$WORK/phantoms"
    "$BUILD/bin/tomodem" phantom --preset "$preset" --seed 1 --out "$dir" "$@" >&2 || return 1
  fi
  echo "$dir"
}
# json_get FILE KEY: a top-level value of a JSON file.
json_get() { /usr/bin/python3 -c 'import json,sys; v=json.load(open(sys.argv[1])).get(sys.argv[2]); print("" if v is None else v)' "$1" "$2"; }
# load_note: the load average now, for the caveat every section prints.
load_note() { echo "*Load average at the start of this section: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores (shared machine).*"; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "n/a" }'; }
