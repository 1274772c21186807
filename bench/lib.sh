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
