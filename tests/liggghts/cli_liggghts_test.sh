#!/usr/bin/env bash
# The two LIGGGHTS commands end to end: export-liggghts on a hand-written scene
# (files of the deck, one-line errors), import-liggghts on good and malformed
# dumps (line named, exit 2, no output file left), and, when liggghts is
# installed, the exported deck run on 2 MPI ranks and read back.
# usage: cli_liggghts_test.sh TOMODEM_BINARY
set -uo pipefail
TOMODEM="$1"
fail=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }

cat >"$tmp/beads.csv" <<'CSV'
id,x_um,y_um,z_um,r_um,status
11,0,0,-400,300,manual
12,-1200,0,400,250,auto
13,1200,0,400,260,auto
14,0,0,1100,270,flagged
15,0,1200,400,280,auto
CSV
cat >"$tmp/scene.json" <<'JSON'
{"beads_csv": "beads.csv",
 "container": {"axis_point_um": [0, 0, 0], "axis_dir": [0, 0, 1], "radius_um": 3000,
               "bottom_point_um": [0, 0, 0], "bottom_normal": [0, 0, 1],
               "hole_radius_um": 1000, "hole_depth_um": 1000},
 "material": {"density_kg_m3": 2500, "restitution": 0.001, "contact_time_s": 0.0004, "friction": 0.95},
 "gravity_m_s2": [0, 0, -9.81], "time_step_s": 1e-5,
 "phases": [{"name": "settle", "duration_s": 0.02, "hole": "closed"},
            {"name": "open", "duration_s": 0.03, "hole": "open"}],
 "snapshot_every_s": 0.01, "seed": 1}
JSON

if "$TOMODEM" export-liggghts "$tmp/scene.json" --out "$tmp/deck" >"$tmp/out" 2>"$tmp/err"; then
  grep -q "5 beads (1 frozen while closed)" "$tmp/out" && ok "export summary: $(head -1 "$tmp/out")" || { bad "export summary"; cat "$tmp/out"; }
  for f in in.liggghts beads.data README.md export.json meshes/cylinder.stl meshes/bottom.stl meshes/tube.stl meshes/shutter.stl; do
    [[ -s "$tmp/deck/$f" ]] || bad "deck lacks $f"
  done
  grep -q "mpirun -np 2 liggghts -in in.liggghts" "$tmp/deck/README.md" && ok "README says how to run" || bad "README"
  ls "$tmp/deck" | grep -q partial && bad "partial files left" || ok "no partial files"
else
  bad "export-liggghts failed: $(cat "$tmp/err")"
fi

# One-line errors naming the bead, and no deck written.
sed 's/^13,1200,0,400,/13,3100,0,400,/' "$tmp/beads.csv" >"$tmp/out_beads.csv"
sed 's/"beads\.csv"/"out_beads.csv"/' "$tmp/scene.json" >"$tmp/bad_scene.json"
"$TOMODEM" export-liggghts "$tmp/bad_scene.json" --out "$tmp/bad_deck" >/dev/null 2>"$tmp/err"; rc=$?
if ((rc == 2)) && (( $(wc -l <"$tmp/err") == 1 )) && grep -q "bead id 13" "$tmp/err"; then ok "bead outside: $(cat "$tmp/err")"; else bad "bead outside (rc $rc): $(cat "$tmp/err")"; fi
[[ -e "$tmp/bad_deck/in.liggghts" ]] && bad "deck written for a bad scene" || ok "no deck for a bad scene"

# Import: a hand-written dump, then malformed ones.
cat >"$tmp/d.dump" <<'DUMP'
ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
1
ITEM: BOX BOUNDS ff ff ff
-0.01 0.01
-0.01 0.01
-0.01 0.01
ITEM: ATOMS id type radius x y z vx vy vz
14 1 0.00027 0.001 0 0.0011 0 0 -0.5
DUMP
if "$TOMODEM" import-liggghts "$tmp/d.dump" --out "$tmp/i.csv" --reference "$tmp/beads.csv" >/dev/null 2>"$tmp/err"; then
  line=$(sed -n 2p "$tmp/i.csv")
  [[ "$line" == 14,1000,0,1100,270,flagged* ]] && ok "import: $line" || bad "import row: $line"
  head -1 "$tmp/i.csv" | grep -q "^id,x_um,y_um,z_um,r_um,status" && ok "import header" || bad "import header"
else
  bad "import-liggghts failed: $(cat "$tmp/err")"
fi
sed 's/0.0011 0 0 -0.5/0.00x1 0 0 -0.5/' "$tmp/d.dump" >"$tmp/bad.dump"
"$TOMODEM" import-liggghts "$tmp/bad.dump" --out "$tmp/j.csv" >/dev/null 2>"$tmp/err"; rc=$?
if ((rc == 2)) && (( $(wc -l <"$tmp/err") == 1 )) && grep -q "bad.dump line 10" "$tmp/err"; then ok "malformed dump: $(cat "$tmp/err")"; else bad "malformed dump (rc $rc): $(cat "$tmp/err")"; fi
[[ -e "$tmp/j.csv" ]] && bad "output left for a malformed dump" || ok "no output for a malformed dump"
"$TOMODEM" import-liggghts "$tmp/d.dump" --out "$tmp/k.csv" --timestep 7 >/dev/null 2>"$tmp/err"; rc=$?
((rc == 2)) && grep -q "timesteps present: 0" "$tmp/err" && ok "missing timestep: $(cat "$tmp/err")" || bad "missing timestep (rc $rc): $(cat "$tmp/err")"

# The deck in LIGGGHTS on two ranks, read back.
if command -v liggghts >/dev/null && [[ -s "$tmp/deck/in.liggghts" ]]; then
  root=(); (( $(id -u) == 0 )) && root=(--allow-run-as-root)
  if (cd "$tmp/deck" && timeout 600 mpirun "${root[@]}" --oversubscribe --mca mpi_yield_when_idle 1 -np 2 \
        liggghts -in in.liggghts -screen run.screen >run.out 2>&1); then
    "$TOMODEM" import-liggghts "$tmp/deck/post/final.dump" --out "$tmp/final.csv" --reference "$tmp/beads.csv" >"$tmp/out" 2>&1 \
      && ok "mpirun -np 2 + import: $(cat "$tmp/out")" || bad "import of final.dump: $(cat "$tmp/out")"
    n=$(($(wc -l <"$tmp/final.csv") - 1))
    ((n >= 1 && n <= 5)) && ok "$n of 5 beads left" || bad "$n beads in final.csv"
  else
    bad "liggghts on 2 ranks failed: $(tail -5 "$tmp/deck/log.liggghts")"
  fi
else
  bad "liggghts is not installed (apt-get install --no-install-recommends liggghts)"
fi
exit $fail
