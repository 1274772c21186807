#!/usr/bin/python3
"""Two-bead head-on impact in LAMMPS: the e_n and t_n its integrator gives at each step.

The test of bench/sections/50_dem.sh and docs/validation.md, in LAMMPS: beads of
250 and 325 um (density from the scene, default 2500 kg/m^3) closing at 0.3 m/s,
no gravity, an initial gap of 37.3456 um (no whole number of steps at any dt
here), pair gran/hooke/history with k_n and gamma_n from lammps_deck.py's law,
for THIS pair's m_eff (so the requested e_n, t_n are those of the continuous
law: what remains is the integrator, fix nve/sphere = velocity Verlet). After
the contact the gap grows linearly, so the final state gives e_n (separating /
closing speed) and t_n (exit instant from the final gap and speed, minus the
entry instant g0 / v0) to rounding. Also printed: t_n counted in steps (first
to last step with overlap, +- dt) and the same numbers from a 30-line model of
velocity Verlet with the same constants (it matches LAMMPS to rounding, which
checks that the deck holds the intended law).

    python3 bench/peers/lammps_impact.py [--scene S.json] [--law 0.001 4e-4] [--law 0.0011 7e-4]
        [--dt-us 0.1 1 10] [--work DIR] [--json OUT.json]

Standard library only; needs `lmp` on PATH (or --lmp).
"""
import argparse
import json
import math
import os
import subprocess
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lammps_deck import UM, g, hooke_law, sphere_mass  # noqa: E402  the same law as the hourglass deck

R1, R2 = 250.0, 325.0  # um
X2 = 612.3456  # um: bead 2's centre, bead 1 at 0
V0 = 0.3  # m/s closing speed, split +-0.15
PROG = "lammps_impact.py"


def deck(e, t, rho, mu, dt, duration):
    m1, m2 = sphere_mass(R1, rho), sphere_mass(R2, rho)
    meff = m1 * m2 / (m1 + m2)
    kn, gn = hooke_law(e, t, meff)
    kt, gt = 2.0 / 7.0 * kn, 2.0 / 7.0 * gn
    n = round(duration / dt)
    text = f"""# two-bead head-on impact written by {PROG}: e_n {e:g}, t_n {t:g} s, dt {dt:g} s, k_n for this pair's m_eff
units si
atom_style sphere
atom_modify map array
boundary f f f
newton off
comm_modify vel yes
region box block -0.002 0.002 -0.001 0.001 -0.001 0.001
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single {g(X2 * UM)} 0 0
set atom 1 diameter {g(2 * R1 * UM)}
set atom 2 diameter {g(2 * R2 * UM)}
set group all density {g(rho)}
velocity all set 0 0 0
set atom 1 vx {g(V0 / 2)}
set atom 2 vx {g(-V0 / 2)}
pair_style gran/hooke/history {g(kn)} {g(kt)} {g(gn)} {g(gt)} {g(mu)} 1
pair_coeff * *
neighbor 1e-4 bin
timestep {g(dt)}
fix integrate all nve/sphere
variable gap equal x[2]-x[1]-{g((R1 + R2) * UM)}
thermo_style custom step v_gap
thermo_modify format float %.17g
thermo 1
run {n}
write_dump all custom final.dump id x vx modify sort id format float %.17g
"""
    return text, n, {"kn": kn, "gamma_n": gn, "meff": meff, "m1": m1, "m2": m2}


def velocity_verlet(law, dt, n):
    """The same contact in 1-D, integrated as fix nve/sphere does (the dashpot sees the half-kicked velocity)."""
    x1, x2, v1, v2 = 0.0, X2 * UM, V0 / 2, -V0 / 2
    rs = (R1 + R2) * UM
    kn, gn, meff, m1, m2 = law["kn"], law["gamma_n"], law["meff"], law["m1"], law["m2"]
    f = 0.0
    for _ in range(n):
        v1 += 0.5 * dt * f / m1
        v2 -= 0.5 * dt * f / m2
        x1 += dt * v1
        x2 += dt * v2
        d = rs - (x2 - x1)  # overlap
        f = -(kn * d + meff * gn * (v1 - v2)) if d > 0 else 0.0  # on bead 1
        v1 += 0.5 * dt * f / m1
        v2 -= 0.5 * dt * f / m2
    return x1, x2, v1, v2


def measure(x1, x2, v1, v2, duration, e, t):
    """e_n, t_n from the final state (section 50's `impact`): None when the beads still touch."""
    vout = v2 - v1
    gap = (x2 - x1) - (R1 + R2) * UM
    if gap <= 0 or vout <= 0:
        return None, None
    t_exit = duration - gap / vout
    g0 = (X2 - R1 - R2) * UM
    return vout / V0, t_exit - g0 / V0


def run_one(e, t, rho, mu, dt, duration, work, lmp):
    d = os.path.join(work, f"impact_e{e:g}_t{t * 1e3:g}ms_dt{dt * 1e6:g}us")
    os.makedirs(d, exist_ok=True)
    text, n, law = deck(e, t, rho, mu, dt, duration)
    with open(os.path.join(d, "in.lammps"), "w") as f:
        f.write(text)
    p = subprocess.run([lmp, "-in", "in.lammps", "-log", "none"], cwd=d, capture_output=True, text=True, timeout=600)
    with open(os.path.join(d, "stdout"), "w") as f:
        f.write(p.stdout + p.stderr)
    if p.returncode != 0:
        raise RuntimeError(f"lmp failed in {d}: " + (p.stdout + p.stderr).strip().splitlines()[-1])
    rows = {}
    with open(os.path.join(d, "final.dump")) as f:
        lines = f.read().split("\n")
    k = lines.index(next(x for x in lines if x.startswith("ITEM: ATOMS")))
    for ln in lines[k + 1:k + 3]:
        w = ln.split()
        rows[int(w[0])] = (float(w[1]), float(w[2]))
    (x1, v1), (x2, v2) = rows[1], rows[2]
    # steps with overlap, from the thermo lines "step gap"
    touching = []
    thermo = False
    for ln in p.stdout.split("\n"):
        w = ln.split()
        if w[:2] == ["Step", "v_gap"]:
            thermo = True
            continue
        if thermo:
            if len(w) != 2:
                thermo = False
                continue
            if float(w[1]) < 0:
                touching.append(int(w[0]))
    e_m, t_m = measure(x1, x2, v1, v2, duration, e, t)
    mx1, mx2, mv1, mv2 = velocity_verlet(law, dt, n)
    e_vv, t_vv = measure(mx1, mx2, mv1, mv2, duration, e, t)
    rec = {"e_req": e, "t_req_s": t, "dt_s": dt, "steps": n, "duration_s": duration,
           "e_n": e_m, "t_n_s": t_m,
           "e_rel": None if e_m is None else e_m / e - 1, "t_rel": None if t_m is None else t_m / t - 1,
           "t_n_steps_s": (touching[-1] - touching[0] + 1) * dt if touching else None,
           "in_contact_at_end": bool(touching) and touching[-1] == n,
           "vv_model_e_n": e_vv, "vv_model_t_n_s": t_vv,
           "vv_model_vs_lammps_rel": None if (e_vv is None or e_m is None) else max(abs(e_vv / e_m - 1), abs(t_vv / t_m - 1)),
           "final_relative_speed_m_s": v2 - v1, "final_gap_m": (x2 - x1) - (R1 + R2) * UM,
           "kn_N_m": law["kn"], "gamma_n_s": law["gamma_n"], "meff_kg": law["meff"], "dir": d}
    return rec


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    ap.add_argument("--scene", help="take the density (and friction) from this scene's material")
    ap.add_argument("--law", nargs=2, type=float, action="append", metavar=("E_N", "T_N_S"),
                    help="restitution and contact time (repeatable; default: 0.001 4e-4 and 0.0011 7e-4)")
    ap.add_argument("--dt-us", nargs="+", type=float, default=[0.1, 1.0, 10.0])
    ap.add_argument("--duration-s", type=float, default=0.002, help="run length (default 0.002 s, as section 50)")
    ap.add_argument("--work", default="lammps_impact", help="folder for the decks and their output")
    ap.add_argument("--lmp", default="lmp")
    ap.add_argument("--json", help="write the records there")
    a = ap.parse_args(argv)
    rho, mu = 2500.0, 0.95
    if a.scene:
        try:
            with open(a.scene) as f:
                m = json.load(f).get("material", {})
        except (OSError, json.JSONDecodeError) as err:
            print(f"{PROG}: {a.scene}: {err}", file=sys.stderr)
            return 1
        rho, mu = float(m.get("density_kg_m3", rho)), float(m.get("friction", mu))
    laws = a.law or [[0.001, 4e-4], [0.0011, 7e-4]]
    for e, t in laws:
        if not (0 < e <= 1 and t > 0):
            print(f"{PROG}: --law {e} {t}: need 0 < e_n <= 1 and t_n > 0", file=sys.stderr)
            return 1
    recs = []
    try:
        for e, t in laws:
            for u in a.dt_us:
                recs.append(run_one(e, t, rho, mu, u * 1e-6, a.duration_s, a.work, a.lmp))
    except (OSError, RuntimeError, subprocess.TimeoutExpired) as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 1

    def fmt(v, rel, scale=1.0):
        return "no rebound" if v is None else f"{v * scale:.6g} ({rel:+.2e})"

    print("| e_n, t_n requested | dt (us) | LAMMPS e_n (rel. error) | LAMMPS t_n ms (rel. error) | t_n from overlap steps (ms) | velocity-Verlet model vs LAMMPS |")
    print("|---|---:|---|---|---:|---:|")
    for r in recs:
        ts = "-" if r["t_n_steps_s"] is None else f"{r['t_n_steps_s'] * 1e3:.4g}" + (" (still touching)" if r["in_contact_at_end"] else "")
        vv = "-" if r["vv_model_vs_lammps_rel"] is None else f"{r['vv_model_vs_lammps_rel']:.1e}"
        print(f"| {r['e_req']:g}, {r['t_req_s'] * 1e3:g} ms | {r['dt_s'] * 1e6:g} | {fmt(r['e_n'], r['e_rel'] or 0)} | "
              f"{fmt(r['t_n_s'], r['t_rel'] or 0, 1e3)} | {ts} | {vv} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(recs, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
