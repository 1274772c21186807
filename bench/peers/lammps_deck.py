#!/usr/bin/python3
"""LAMMPS deck of a TomoDEM scene: the second DEM peer of the benchmarks.

Writes OUT_DIR/in.lammps, OUT_DIR/beads.data and OUT_DIR/frame.json from a
scene JSON (CONTRACT.md "Scene"), for Debian's LAMMPS (`lmp`, GRANULAR
package): units si, atom_style sphere, one atom type, pair gran/hooke/history,
walls as fix wall/gran/region, velocity Verlet (fix nve/sphere). The physics
mirrors `tomodem export-liggghts` (docs/liggghts.md) where LAMMPS allows; what
differs is said in the deck's header and in docs/validation-lammps.md.

    python3 bench/peers/lammps_deck.py scene.json deck/ [--time-step-s 1e-6]
    cd deck && lmp -in in.lammps -log none            (or mpirun -np 2 lmp ...)
    python3 bench/peers/lammps_deck.py --to-csv deck/post/final.dump final.csv

--to-csv turns a dump of the deck back into the bead CSV of CONTRACT.md
(id,x_um,y_um,z_um,r_um,status + velocities) in the scene's own frame, reading
the rotation from frame.json beside post/. Standard library only.
"""
import argparse
import csv
import json
import math
import os
import sys

PROG = "lammps_deck.py"
UM = 1e-6  # metres per micrometre
JAM_WINDOW_S = 0.02  # docs/dem.md, "jammed": the last 20 ms
JAM_SPEED_M_S = 1e-3


class SceneError(Exception):
    """A scene this deck cannot be written for; the message names the key or the bead."""


# ---- small vector algebra (3-vectors as lists) ----
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def mul(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def matvec(m, v):
    return [dot(m[0], v), dot(m[1], v), dot(m[2], v)]


def transpose(m):
    return [[m[j][i] for j in range(3)] for i in range(3)]


def rotation_to_z(a):
    """The proper rotation taking the unit vector a to +z along the shortest arc (Rodrigues)."""
    c = a[2]
    v = [a[1], -a[0], 0.0]  # a x ez
    s2 = dot(v, v)
    if s2 < 1e-30:
        return [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]] if c > 0 else [[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]]
    k = (1.0 - c) / s2
    vx = [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]]
    vx2 = [[sum(vx[i][m] * vx[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
    return [[(1.0 if i == j else 0.0) + vx[i][j] + k * vx2[i][j] for j in range(3)] for i in range(3)]


def g(v):
    """Shortest text that reads back as the same double."""
    return repr(float(v))


# ---- the contact law (docs/dem.md "Contact law"; docs/liggghts.md) ----
def hooke_law(e, t, m_ref):
    """k (N/m) for effective mass m_ref and the damping rate gamma (1/s) that LAMMPS multiplies by
    each pair's own m_eff: F = k delta - m_eff gamma v_n. gamma = 2a, a = -ln(e)/t, k = m_ref (pi^2 + ln^2 e)/t^2."""
    L = math.log(e)
    return m_ref * (math.pi ** 2 + L * L) / (t * t), -2.0 * L / t


def law_for_mass(k, gamma, m):
    """(t_n, e_n) of a contact of effective mass m under k and rate gamma; None when over-damped."""
    a = 0.5 * gamma
    wd2 = k / m - a * a
    if wd2 <= 0.0:
        return None
    t = math.pi / math.sqrt(wd2)
    return t, math.exp(-a * t)


def sphere_mass(r_um, rho):
    return rho * 4.0 / 3.0 * math.pi * (r_um * UM) ** 3


# ---- reading the scene ----
def need(obj, key, where):
    if not isinstance(obj, dict) or key not in obj:
        raise SceneError(f'{where}: missing key "{key}"')
    return obj[key]


def number(obj, key, where, default=None):
    if default is not None and (not isinstance(obj, dict) or key not in obj):
        return float(default)
    v = need(obj, key, where)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SceneError(f'{where}: key "{key}" must be a finite number, got {json.dumps(v)}')
    return float(v)


def vec3(obj, key, where, unit=False):
    v = need(obj, key, where)
    if not isinstance(v, list) or len(v) != 3 or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v):
        raise SceneError(f'{where}: key "{key}" must be an array of 3 finite numbers, got {json.dumps(v)}')
    v = [float(x) for x in v]
    if unit:
        n = norm(v)
        if n < 1e-12:
            raise SceneError(f'{where}: key "{key}" is a zero vector')
        v = mul(v, 1.0 / n)
    return v


def read_beads(path):
    if not os.path.isfile(path):
        raise SceneError(f"bead list {path} not found (scene key \"beads_csv\")")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SceneError(f"{path}: no beads")
    for col in ("id", "x_um", "y_um", "z_um", "r_um"):
        if col not in rows[0]:
            raise SceneError(f"{path}: missing column {col}")
    beads, ids = [], set()
    for n, r in enumerate(rows, start=2):
        try:
            b = {"id": int(r["id"]), "x": [float(r["x_um"]), float(r["y_um"]), float(r["z_um"])], "r": float(r["r_um"]),
                 "v": [float(r.get(k) or 0.0) for k in ("vx_um_s", "vy_um_s", "vz_um_s")],
                 "w": [float(r.get(k) or 0.0) for k in ("wx_rad_s", "wy_rad_s", "wz_rad_s")]}
        except (TypeError, ValueError) as e:
            raise SceneError(f"{path} line {n}: {e}")
        if not all(math.isfinite(x) for x in b["x"] + b["v"] + b["w"]):
            raise SceneError(f"{path} line {n}: bead id {b['id']}: non-finite position or velocity")
        if not (b["r"] > 0 and math.isfinite(b["r"])):
            raise SceneError(f"{path} line {n}: bead id {b['id']}: radius must be positive")
        if b["id"] <= 0:
            raise SceneError(f"{path} line {n}: bead id {b['id']}: id must be positive")
        if b["id"] in ids:
            raise SceneError(f"{path} line {n}: bead id {b['id']}: duplicate id")
        ids.add(b["id"])
        beads.append(b)
    return beads


def read_scene(path, dt_override=None):
    if not os.path.isfile(path):
        raise SceneError(f"scene {path} not found")
    try:
        with open(path) as f:
            s = json.load(f)
    except json.JSONDecodeError as e:
        raise SceneError(f"{path}: not JSON: {e}")
    if not isinstance(s, dict):
        raise SceneError(f"{path}: a scene must be a JSON object")
    here = os.path.dirname(os.path.abspath(path))
    bead_rel = need(s, "beads_csv", path)
    if "container" in s:
        c = s["container"]
        cw = f'{path} key "container"'
    elif "container_json" in s:
        cpath = os.path.join(here, s["container_json"])
        if not os.path.isfile(cpath):
            raise SceneError(f"container {cpath} not found (scene key \"container_json\")")
        with open(cpath) as f:
            c = json.load(f)
        cw = cpath
    else:
        raise SceneError(f'{path}: missing key "container" (or "container_json")')
    con = {"axis_point": vec3(c, "axis_point_um", cw), "axis": vec3(c, "axis_dir", cw, unit=True),
           "radius": number(c, "radius_um", cw), "bottom_point": vec3(c, "bottom_point_um", cw),
           "normal": vec3(c, "bottom_normal", cw, unit=True),
           "hole_radius": number(c, "hole_radius_um", cw, 0.0), "hole_depth": number(c, "hole_depth_um", cw, 0.0)}
    if not con["radius"] > 0:
        raise SceneError(f'{cw}: key "radius_um" must be positive')
    if not 0 <= con["hole_radius"] < con["radius"]:
        raise SceneError(f'{cw}: key "hole_radius_um" must lie in [0, radius_um)')
    if con["hole_radius"] > 0 and not con["hole_depth"] > 0:
        raise SceneError(f'{cw}: key "hole_depth_um" must be positive when there is a hole')
    if dot(con["axis"], con["normal"]) < 0.5:
        raise SceneError(f"{cw}: axis_dir and bottom_normal differ by more than 60 degrees")
    # the hole centre projected onto the bottom plane (default: where the axis meets it)
    t = dot(con["normal"], sub(con["bottom_point"], con["axis_point"])) / dot(con["normal"], con["axis"])
    foot = add(con["axis_point"], mul(con["axis"], t))
    h = vec3(c, "hole_center_um", cw) if c.get("hole_center_um") is not None else foot
    con["hole_centre"] = sub(h, mul(con["normal"], dot(sub(h, con["bottom_point"]), con["normal"])))
    con["axis_foot"] = foot

    # material and its keys are optional, with the engine's defaults (native/include/tomodem/scene.hpp)
    m = s.get("material", {})
    mw = f'{path} key "material"'
    if not isinstance(m, dict):
        raise SceneError(f"{mw} must be an object")
    mat = {"density": number(m, "density_kg_m3", mw, 2500.0), "e_n": number(m, "restitution", mw, 0.0011),
           "t_n": number(m, "contact_time_s", mw, 0.0007), "mu": number(m, "friction", mw, 0.95)}
    mat["e_t"] = number(m, "tangential_restitution", mw, mat["e_n"])
    mat["t_t"] = number(m, "tangential_contact_time_s", mw, mat["t_n"])
    for key, ok in (("density_kg_m3", mat["density"] > 0), ("restitution", 0 < mat["e_n"] <= 1),
                    ("contact_time_s", mat["t_n"] > 0), ("friction", mat["mu"] >= 0),
                    ("tangential_restitution", 0 < mat["e_t"] <= 1), ("tangential_contact_time_s", mat["t_t"] > 0)):
        if not ok:
            raise SceneError(f'{mw}: key "{key}" is out of range')
    gravity = vec3(s, "gravity_m_s2", path) if "gravity_m_s2" in s else [0.0, 0.0, -9.81]
    dt = dt_override if dt_override is not None else number(s, "time_step_s", path)
    if not dt > 0:
        raise SceneError(f'{path}: key "time_step_s" must be positive')
    phases = need(s, "phases", path)
    if not isinstance(phases, list) or not phases:
        raise SceneError(f'{path}: key "phases" must be a non-empty array of {{name, duration_s, hole}}')
    ph = []
    for k, p in enumerate(phases):
        w = f"{path} phases[{k}]"
        name = need(p, "name", w)
        dur = number(p, "duration_s", w)
        hole = need(p, "hole", w)
        if hole not in ("open", "closed"):
            raise SceneError(f'{w}: key "hole" must be "closed" or "open", got {json.dumps(hole)}')
        n = round(dur / dt)
        if n < 1:
            raise SceneError(f"{w}: phase '{name}' is shorter than one step")
        ph.append({"name": str(name), "duration": dur, "hole": hole, "steps": n})
    beads = read_beads(os.path.join(here, bead_rel))
    # every centre inside the cylinder above the bottom plane, or inside the hole tube (as the engine checks)
    for b in beads:
        z = dot(sub(b["x"], con["bottom_point"]), con["normal"])
        d = sub(b["x"], con["axis_point"])
        rho = norm(sub(d, mul(con["axis"], dot(d, con["axis"]))))
        dh = sub(b["x"], con["hole_centre"])
        rho_h = norm(sub(dh, mul(con["normal"], dot(dh, con["normal"]))))
        in_tube = con["hole_radius"] > 0 and -con["hole_depth"] <= z < 0 and rho_h <= con["hole_radius"]
        if not ((z >= 0 and rho <= con["radius"]) or in_tube):
            raise SceneError(f"scene bead id {b['id']}: centre lies outside the container")
    snap = number(s, "snapshot_every_s", path, 0.01)
    return {"path": path, "beads": beads, "container": con, "material": mat, "gravity": gravity, "dt": dt,
            "phases": ph, "snapshot_every_s": snap}


# ---- the deck ----
def median(xs):
    ys = sorted(xs)
    n = len(ys)
    return ys[n // 2] if n % 2 else 0.5 * (ys[n // 2 - 1] + ys[n // 2])


def spread_lines(k_pair, k_wall, gamma, mat, r_min, r_med, r_max):
    """The (t_n, e_n) each kind of contact gets from the one k of its fix (header and doc)."""
    rho = mat["density"]
    m = {r: sphere_mass(r, rho) for r in (r_min, r_med, r_max)}
    cases = [("pair, two median beads (the reference)", k_pair, m[r_med] / 2),
             ("pair, two smallest beads", k_pair, m[r_min] / 2),
             ("pair, smallest + largest", k_pair, m[r_min] * m[r_max] / (m[r_min] + m[r_max])),
             ("pair, two largest beads", k_pair, m[r_max] / 2),
             ("bead on an immobilised bead or the hole's rim, median bead", k_pair, m[r_med]),
             ("wall, median bead (the reference)", k_wall, m[r_med]),
             ("wall, smallest bead", k_wall, m[r_min]),
             ("wall, largest bead", k_wall, m[r_max])]
    out = []
    for name, k, meff in cases:
        law = law_for_mass(k, gamma, meff)
        if law is None:
            out.append((name, meff, None, None))
        else:
            out.append((name, meff, law[0], law[1]))
    # above this m_eff / m_ref the contact is over-damped (no rebound): k / m < a^2
    L = math.log(mat["e_n"])
    return out, (math.pi ** 2 + L * L) / (L * L)


def write_deck(scene, out_dir, ref_radii=None, with_rim=True):
    con, mat, beads, dt = scene["container"], scene["material"], scene["beads"], scene["dt"]
    if sum(p["hole"] == "closed" for p in scene["phases"]) > 7:
        raise SceneError("more than 7 closed phases: LAMMPS' 32 groups run out (4 per closed phase)")
    os.makedirs(os.path.join(out_dir, "post"), exist_ok=True)
    R = rotation_to_z(con["axis"])
    O = con["axis_foot"]  # origin: where the axis meets the bottom plane

    def to_frame(x_um):  # scene frame (um) -> deck frame (m)
        return mul(matvec(R, sub(x_um, O)), UM)

    n = matvec(R, con["normal"])  # bottom normal in the deck frame (the cylinder axis is +z)
    hc = to_frame(con["hole_centre"])  # on the bottom plane
    radius, hr, hd = con["radius"] * UM, con["hole_radius"] * UM, con["hole_depth"] * UM
    has_hole = hr > 0
    radii = [b["r"] for b in beads]
    r_min, r_max, r_mean, r_med = min(radii), max(radii), sum(radii) / len(radii), median(radii)
    rho = mat["density"]
    if ref_radii:
        ma, mb = sphere_mass(ref_radii[0], rho), sphere_mass(ref_radii[1], rho)
        m_pair = ma * mb / (ma + mb)
        m_wall = sphere_mass(median(ref_radii), rho)
        ref_text = f"the pair of {g(ref_radii[0])} and {g(ref_radii[1])} um beads"
    else:
        m_pair = sphere_mass(r_med, rho) / 2
        m_wall = sphere_mass(r_med, rho)
        ref_text = f"two beads of the scene's median radius {r_med:.4g} um"
    kn, gn = hooke_law(mat["e_n"], mat["t_n"], m_pair)
    kt_unit, gt_n = hooke_law(mat["e_t"], mat["t_t"], m_pair)
    kt, gt = 2.0 / 7.0 * kt_unit, 2.0 / 7.0 * gt_n  # tangential effective mass 2/7 m_eff (docs/dem.md)
    knw, _ = hooke_law(mat["e_n"], mat["t_n"], m_wall)
    ktw = 2.0 / 7.0 * hooke_law(mat["e_t"], mat["t_t"], m_wall)[0]
    mu = mat["mu"]
    gvec = matvec(R, scene["gravity"])
    gmag = norm(gvec)

    xs = [to_frame(b["x"]) for b in beads]
    # initially immobilised: centre below the bottom plane while the first phase is closed (docs/dem.md)
    below = [dot(sub(b["x"], con["bottom_point"]), con["normal"]) < 0 for b in beads]
    frozen0 = [bl and scene["phases"][0]["hole"] == "closed" for bl in below]

    # Shutter level: hole_depth below the bottom plane along the normal. The box floor lies at its lowest
    # point over the hole, so a bead whose centre crosses it leaves the box (lost atoms are dropped at the
    # next neighbour-list rebuild; thermo_modify lost ignore). Box: every bead and wall, a margin.
    top = max(x[2] for x in xs) + 10 * r_max * UM
    tilt_xy = math.hypot(n[0], n[1]) / n[2]  # slope of the tilted bottom plane in the deck frame
    if has_hole:
        shutter_point = sub(hc, mul(n, hd))
        floor = shutter_point[2] - hr * tilt_xy
    else:
        floor = min(x[2] for x in xs) - 4 * r_max * UM - radius * tilt_xy
    half = radius + 4 * r_max * UM
    lo = [-half, -half, floor]
    hi = [half, half, top]

    # The hole's rim: a ring of immobilised atoms of radius eps on the edge circle (LAMMPS regions
    # have no edges: without it a bead whose centre is inside the hole circle, above the plate,
    # touches nothing until its centre drops below the plate, then meets the tube wall deep inside it).
    # Spacing s keeps the dip between two rim atoms, s^2 / (8 r), within 0.5 % of the smallest radius.
    eps = 0.005 * r_min * UM
    rim = []
    if has_hole and with_rim:
        s = 0.2 * r_min * UM
        nrim = max(16, math.ceil(2 * math.pi * hr / s))
        u = [1.0, 0.0, 0.0]
        u = sub(u, mul(n, dot(u, n)))
        u = mul(u, 1.0 / norm(u))
        v = cross(n, u)
        for k in range(nrim):
            p = 2 * math.pi * k / nrim
            rim.append(add(hc, add(mul(u, hr * math.cos(p)), mul(v, hr * math.sin(p)))))
    id_max = max(b["id"] for b in beads)
    rim_ids = list(range(id_max + 1, id_max + 1 + len(rim)))

    # beads.data
    lines = [f"LAMMPS data file written by {PROG} from {os.path.basename(scene['path'])} (atom_style sphere, SI units)",
             "", f"{len(beads) + len(rim)} atoms", "1 atom types", "",
             f"{g(lo[0])} {g(hi[0])} xlo xhi", f"{g(lo[1])} {g(hi[1])} ylo yhi", f"{g(lo[2])} {g(hi[2])} zlo zhi",
             "", "Atoms # sphere", ""]
    for b, x in zip(beads, xs):
        lines.append(f"{b['id']} 1 {g(2 * b['r'] * UM)} {g(rho)} {g(x[0])} {g(x[1])} {g(x[2])}")
    for i, x in zip(rim_ids, rim):
        lines.append(f"{i} 1 {g(2 * eps)} {g(rho)} {g(x[0])} {g(x[1])} {g(x[2])}")
    lines += ["", "Velocities", ""]
    for b, f0 in zip(beads, frozen0):
        f = 0.0 if f0 else 1.0  # immobilised beads start at rest
        v = mul(matvec(R, b["v"]), UM * f)
        w = mul(matvec(R, b["w"]), f)
        lines.append(f"{b['id']} {g(v[0])} {g(v[1])} {g(v[2])} {g(w[0])} {g(w[1])} {g(w[2])}")
    for i in rim_ids:
        lines.append(f"{i} 0 0 0 0 0 0")
    with open(os.path.join(out_dir, "beads.data"), "w") as f:
        f.write("\n".join(lines) + "\n")

    with open(os.path.join(out_dir, "frame.json"), "w") as f:
        json.dump({"about": "deck frame (m) = R (scene frame (um) - origin_um) * 1e-6; scene = R^T deck / 1e-6 + origin",
                   "rotation": R, "origin_um": O, "n_beads": len(beads), "rim_ids": [rim_ids[0], rim_ids[-1]] if rim else [],
                   "time_step_s": dt, "steps": sum(p["steps"] for p in scene["phases"])}, f, indent=1)

    # ---- in.lammps ----
    spread, od_ratio = spread_lines(kn, knw, gn, mat, r_min, r_med, r_max)
    if ref_radii:
        spread = [x for x in spread if "reference" in x[0]]
    nfz = sum(frozen0)
    d = []
    H = d.append
    H(f"# LAMMPS deck written by {PROG} from {os.path.basename(scene['path'])}: the TomoDEM scene, for LAMMPS")
    H("# (29 Sep 2021 / Debian 20220106, GRANULAR package). Run here: lmp -in in.lammps -log none")
    H("#   or: mpirun --allow-run-as-root --oversubscribe -np 2 lmp -in in.lammps -log none")
    H("# Final state: post/final.dump (deck frame, SI); back to the scene's bead CSV (um, scene frame):")
    H("#   python3 bench/peers/lammps_deck.py --to-csv post/final.dump final.csv")
    H("#")
    H("# Frame: rotated (a rigid motion, so the same physics) so that the cylinder axis is +z, origin where")
    H(f"# the axis meets the bottom plane (frame.json). The bottom normal is then ({n[0]:.6g}, {n[1]:.6g}, {n[2]:.6g}),")
    H(f"# {math.degrees(math.acos(max(-1.0, min(1.0, n[2])))):.3g} degrees off the axis; gravity ({gvec[0]:.6g}, {gvec[1]:.6g}, {gvec[2]:.6g}) m/s^2.")
    H(f"# Contact law: one atom type, so one k for every pair. gamma_n = -2 ln(e_n)/t_n = {gn:.6g} /s holds for")
    H(f"# every pair (LAMMPS multiplies it by the pair's m_eff); k_n = m_ref (pi^2 + ln^2 e_n)/t_n^2 = {kn:.6g} N/m")
    H(f"# with m_ref = {m_pair:.6g} kg, the m_eff of {ref_text}. Walls: k_n = {knw:.6g} N/m")
    H(f"# (a bead of {'the median' if not ref_radii else 'that'} radius on a wall, m_eff = m). Requested e_n {mat['e_n']:g}, t_n {mat['t_n'] * 1e3:g} ms; what each")
    H("# contact gets instead (closed form of the damped oscillator, before any integration error):")
    for name, meff, t, e in spread:
        H(f"#   {name}: m_eff {meff:.4g} kg: " + ("over-damped, no rebound" if t is None else
                                                   f"t_n {t * 1e3:.4g} ms, e_n {e:.3g}"))
    r_od = r_med * od_ratio ** (1.0 / 3.0)  # two equal beads above this radius are over-damped
    n_od = sum(r > r_od for r in radii)
    H(f"#   (over-damped wherever m_eff > {od_ratio:.4g} m_ref: two equal beads above {r_od:.4g} um, {n_od} of the")
    H(f"#   {len(beads)} beads; radii {r_min:.4g}..{r_max:.4g} um)")
    H(f"# Tangential: k_t = 2/7 m_ref (pi^2 + ln^2 e_t)/t_t^2 = {kt:.6g} N/m, gamma_t = 2/7 (-2 ln e_t / t_t) = {gt:.6g} /s")
    H(f"# (tangential effective mass 2/7 m_eff, e_t {mat['e_t']:g}, t_t {mat['t_t'] * 1e3:g} ms: docs/dem.md), dampflag 1; the spring")
    H(f"# and dashpot together capped at mu |F_n|, mu = {mu:g} (LAMMPS' Cundall-Strack history; TomoDEM caps at mu max(F_n, 0)).")
    if has_hole:
        H("# Walls (fix wall/gran/region; regions are exact surfaces but have no edges):")
        H("#   container: the union of [the cylinder cut by the bottom plane] and the hole tube; LAMMPS drops")
        H("#   the parts of a union's surface that lie inside another member, which opens the plate over the")
        H("#   hole. The tube is a z-aligned cylinder through the hole centre on the plate (TomoDEM's runs")
        H(f"#   along the bottom normal: at the shutter the two differ by {hd * tilt_xy * 1e6:.2g} um).")
        if rim:
            H(f"#   rim: {len(rim)} immobilised atoms (ids {rim_ids[0]}..{rim_ids[-1]}, radius {eps * 1e6:.3g} um, spacing {2 * math.pi * hr / len(rim) * 1e6:.3g} um) on the")
            H("#   edge circle: the edge that TomoDEM models exactly (contact law: the pair's k with m_eff = m of the bead).")
        else:
            H("#   rim: left out (--no-rim): a bead whose centre is inside the hole circle touches no edge.")
        H("#   shutter: a plane at hole_depth below the plate, present while the hole is closed.")
        H(f"# Beads whose centre lies below the bottom plane at the start of a closed phase are immobilised")
        H(f"# (fix freeze: LAMMPS then gives their partners m_eff = m_partner, as TomoDEM does; {nfz} now), freed when")
        H("# the hole opens. A bead whose centre falls below the box floor (the shutter level, within")
        H(f"# {hr * tilt_xy * 1e6:.2g} um across the hole) leaves: LAMMPS drops it at the next neighbour-list rebuild")
        H("# (boundary f f f, thermo_modify lost ignore); TomoDEM removes it the same step.")
    else:
        H("# Walls: the cylinder cut by the bottom plane (fix wall/gran/region); no hole.")
    H("# Integration: velocity Verlet (fix nve/sphere), the dashpot at the half-kicked velocity; TomoDEM")
    H("# integrates each contact's spring-dashpot exactly over a step (docs/dem.md, docs/validation-lammps.md).")
    H("")
    H("units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncomm_modify vel yes")
    # never split along the axis: the packing fills the bottom of the tall box, so a split along z
    # would give one rank most of the beads
    H("processors * * 1\n\nread_data beads.data\n")
    H(f"group beads id 1:{id_max}")
    if rim:
        H(f"group rim id {rim_ids[0]}:{rim_ids[-1]}")
    H(f"variable nbeads equal count(beads)")
    H("variable speed atom sqrt(vx*vx+vy*vy+vz*vz)")
    H("compute vmax beads reduce max v_speed\n")
    H(f"neighbor {g(0.2 * r_mean * UM)} bin\nneigh_modify delay 0 every 1 check yes\n")
    H("# pair_style gran/hooke/history Kn Kt gamma_n gamma_t mu dampflag")
    H(f"pair_style gran/hooke/history {g(kn)} {g(kt)} {g(gn)} {g(gt)} {g(mu)} 1\npair_coeff * *\n")
    H(f"timestep {g(dt)}")
    if gmag > 0:
        H(f"fix gravity beads gravity {g(gmag)} vector {g(gvec[0] / gmag)} {g(gvec[1] / gmag)} {g(gvec[2] / gmag)}")
    H("")
    # regions (m). The cylinder runs from below the lowest point of the plate to above the box.
    zc_lo = -radius * tilt_xy - 2 * r_max * UM
    H("# Container")
    H(f"region cyl cylinder z 0 0 {g(radius)} {g(zc_lo)} {g(top + radius)}")
    H(f"region plate plane 0 0 0 {g(n[0])} {g(n[1])} {g(n[2])}")
    H("region vessel intersect 2 cyl plate")
    wall_args = f"hooke/history {g(knw)} {g(ktw)} {g(gn)} {g(gt)} {g(mu)} 1"
    if has_hole:
        # the tube from well above the plate (its top cap lies inside the vessel, so the union drops it)
        # to well below the box floor (closed, so that it counts as a member that hides the plate)
        H(f"region tube cylinder z {g(hc[0])} {g(hc[1])} {g(hr)} {g(floor - 10 * r_max * UM)} {g(hc[2] + hr * tilt_xy + 2 * r_max * UM)}")
        H("region container union 2 vessel tube")
        H(f"region shutter plane {g(shutter_point[0])} {g(shutter_point[1])} {g(shutter_point[2])} {g(n[0])} {g(n[1])} {g(n[2])}")
        H(f"region below_plate plane 0 0 0 {g(-n[0])} {g(-n[1])} {g(-n[2])}")
        H(f"region gone plane {g(shutter_point[0])} {g(shutter_point[1])} {g(shutter_point[2])} {g(-n[0])} {g(-n[1])} {g(-n[2])}")
        H(f"fix walls beads wall/gran/region {wall_args} region container")
    else:
        H(f"fix walls beads wall/gran/region {wall_args} region vessel")
    H("")
    thermo_every = max(1, round(0.01 / dt))
    H("thermo_style custom step time v_nbeads c_vmax")
    H(f"thermo {thermo_every}\nthermo_modify lost ignore norm no flush yes\n")
    cols = "id x y z radius vx vy vz omegax omegay omegaz"
    fmt = 'modify sort id format float %.17g'
    snap = round(scene["snapshot_every_s"] / dt) if scene["snapshot_every_s"] > 0 else 0
    if snap > 0:
        H(f"dump snapshots beads custom {snap} post/snapshots.dump {cols}\ndump_modify snapshots sort id format float %.17g\n")
    # the jam window: the last 20 ms, if the hole is open throughout (docs/dem.md, "jammed")
    total = sum(p["steps"] for p in scene["phases"])
    w = round(JAM_WINDOW_S / dt)
    trailing_open = 0
    for p in reversed(scene["phases"]):
        if p["hole"] != "open":
            break
        trailing_open += p["steps"]
    jam_from = total - w if trailing_open >= w else None
    # a bead has left once its centre is below the shutter plane (CONTRACT.md); LAMMPS drops it when it
    # leaves the box at a rebuild, and these deletions settle the count at the end of open phases
    gone = "delete_atoms region gone compress no" if has_hole else None
    step, ng = 0, 0
    freeze_on = shutter_on = False
    for k, p in enumerate(scene["phases"]):
        H(f"\n# Phase '{p['name']}': {g(p['duration'])} s, hole {p['hole']}, {p['steps']} steps")
        if k > 0:
            H("unfix integrate")
        if freeze_on:
            H("unfix freeze")
            freeze_on = False
        if p["hole"] == "closed" and has_hole:
            ng += 1
            H(f"group below{ng} region below_plate\ngroup fixed{ng} intersect below{ng} beads")
            H(f"group mobile{ng} subtract beads fixed{ng}")
            H(f"velocity fixed{ng} set 0 0 0\nset group fixed{ng} omega 0 0 0")
            H(f"group frozen{ng} union fixed{ng} rim" if rim else f"group frozen{ng} union fixed{ng}")
            H(f"fix freeze frozen{ng} freeze\nfix integrate mobile{ng} nve/sphere")
            freeze_on = True
            if not shutter_on:
                H(f"fix shutter beads wall/gran/region {wall_args} region shutter")
                shutter_on = True
        else:
            if rim:
                H("fix freeze rim freeze")
                freeze_on = True
            H("fix integrate beads nve/sphere")
            if shutter_on:
                H("unfix shutter")
                shutter_on = False
        runs = [p["steps"]]
        if jam_from is not None and step <= jam_from < step + p["steps"]:
            runs = [jam_from - step, step + p["steps"] - jam_from]
        for j, nrun in enumerate(runs):
            if len(runs) == 2 and j == 1:
                H(f"# the jam window: the last {g(JAM_WINDOW_S)} s, every step's largest speed kept")
                if gone:
                    H(gone)
                H('print "JAM_WINDOW start beads ${nbeads}"')
                H("fix vwin beads vector 1 c_vmax")
            if nrun > 0:
                H(f"run {nrun}")
        step += p["steps"]
        if gone and p["hole"] == "open":
            H(gone)
        H(f"write_dump beads custom post/{phase_file(p['name'])}.dump {cols} {fmt}")
    if jam_from is not None:
        H('print "JAM_WINDOW end beads ${nbeads} vmax_m_s $(max(f_vwin):%.6g)"')
    H(f"write_dump beads custom post/final.dump {cols} {fmt}")
    H(f'print "BEADS_LEFT ${{nbeads}} of {len(beads)}"')
    text = "\n".join(x for x in d if x is not None)
    text = text.replace("\n\n\n", "\n\n")
    with open(os.path.join(out_dir, "in.lammps"), "w") as f:
        f.write(text + "\n")
    pair_t = [t for name, _, t, _ in spread if name.startswith("pair") and t is not None]
    summary = (f"one k_n for every pair (m_ref of {ref_text}): pair t_n {min(pair_t) * 1e3:.3g}..{max(pair_t) * 1e3:.3g} ms "
               f"where not over-damped; pairs of two beads above {r_od:.4g} um ({n_od} of {len(beads)} beads) over-damped")
    return {"summary": summary, "n_beads": len(beads), "n_rim": len(rim), "n_frozen": nfz, "kn": kn, "kn_wall": knw, "gamma_n": gn,
            "kt": kt, "gamma_t": gt, "m_ref": m_pair, "spread": spread, "overdamped_ratio": od_ratio,
            "steps": total}


def phase_file(name):
    f = "".join(c if (c.isalnum() or c in "-_") else "_" for c in name)
    return "phase_" + f if f in ("", "final", "snapshots") else f


# ---- dump -> bead CSV ----
def dump_to_csv(dump, out, frame_path=None):
    frame_path = frame_path or os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(dump))), "frame.json")
    if not os.path.isfile(frame_path):
        raise SceneError(f"{frame_path} not found (written beside post/ by the deck; or give --frame)")
    if not os.path.isfile(dump):
        raise SceneError(f"dump {dump} not found")
    with open(frame_path) as f:
        fr = json.load(f)
    Rt = transpose(fr["rotation"])
    O = fr["origin_um"]
    frame, cols = None, None
    with open(dump) as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):  # keep the last frame
        if lines[i].startswith("ITEM: NUMBER OF ATOMS"):
            nat = int(lines[i + 1])
        elif lines[i].startswith("ITEM: ATOMS"):
            cols = lines[i].split()[2:]
            frame = lines[i + 1:i + 1 + nat]
            i += nat
        i += 1
    if frame is None:
        raise SceneError(f"{dump}: no ITEM: ATOMS frame")
    for c in ("id", "x", "y", "z", "radius"):
        if c not in cols:
            raise SceneError(f"{dump}: missing column {c}")
    ix = {c: k for k, c in enumerate(cols)}
    rows = []
    for ln in frame:
        w = ln.split()
        x = [float(w[ix[c]]) / UM for c in ("x", "y", "z")]
        x = add(matvec(Rt, x), O)
        row = [int(w[ix["id"]])] + x + [float(w[ix["radius"]]) / UM]
        v = [float(w[ix[c]]) / UM for c in ("vx", "vy", "vz")] if "vx" in ix else [0.0] * 3
        om = [float(w[ix[c]]) for c in ("omegax", "omegay", "omegaz")] if "omegax" in ix else [0.0] * 3
        rows.append(row + matvec(Rt, v) + matvec(Rt, om))
    rows.sort(key=lambda r: r[0])
    with open(out, "w") as f:
        f.write("id,x_um,y_um,z_um,r_um,status,vx_um_s,vy_um_s,vz_um_s,wx_rad_s,wy_rad_s,wz_rad_s\n")
        for r in rows:
            f.write(f"{r[0]}," + ",".join(g(x) for x in r[1:5]) + ",auto," + ",".join(g(x) for x in r[5:]) + "\n")
    return len(rows)


# ---- one-bead checks of the walls (docs/validation-lammps.md, "Walls") ----
def read_snapshots_lammps(path):
    """[(step, {id: [x, y, z] in m})] of a custom dump."""
    out, lines, i = [], open(path).read().split("\n"), 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
        elif lines[i].startswith("ITEM: NUMBER OF ATOMS"):
            nat = int(lines[i + 1])
        elif lines[i].startswith("ITEM: ATOMS"):
            cols = lines[i].split()[2:]
            fr = {}
            for ln in lines[i + 1:i + 1 + nat]:
                w = ln.split()
                fr[int(w[cols.index("id")])] = [float(w[cols.index(c)]) for c in ("x", "y", "z")]
            out.append((step, fr))
            i += nat
        i += 1
    return out


def read_snapshots_tomodem(folder):
    """[(t, {id: [x, y, z] in um})] of `tomodem simulate`'s VTK snapshots."""
    out = []
    for f in sorted(os.listdir(os.path.join(folder, "snapshots"))):
        lines = open(os.path.join(folder, "snapshots", f)).read().split("\n")
        t = float(lines[1].split("t = ")[1].split()[0])
        npts = int(lines[4].split()[1])
        pts = [[float(v) for v in lines[5 + k].split()] for k in range(npts)]
        k = lines.index("SCALARS id long 1")
        ids = [int(lines[k + 2 + j]) for j in range(npts)]
        out.append((t, dict(zip(ids, pts))))
    return out


def check_walls(scene_path, work, tomodem=None, lmp="lmp"):
    """One bead of the scene's median radius at five places of its container, in LAMMPS (with and
    without the rim atoms) and, given --tomodem, in TomoDEM: does the plate open over the hole, does the
    shutter hold, does the rim hold a bead whose centre is outside the hole circle and let one roll in
    over its edge whose centre is inside?"""
    import subprocess
    scene = read_scene(scene_path)
    con = scene["container"]
    if not con["hole_radius"] > 0:
        raise SceneError("--check-walls needs a container with a hole")
    with open(scene_path) as f:
        raw = json.load(f)
    r = median([b["r"] for b in scene["beads"]])
    n = con["normal"]
    u = sub([1.0, 0.0, 0.0], mul(n, n[0]))
    u = mul(u, 1.0 / norm(u))
    rh = con["hole_radius"]
    cases = [("hole centre, 1.5 mm up, hole open", 0.0, 1500.0, "open", "leaves"),
             ("plate, 1.5 r beside the rim, open", rh + 1.5 * r, r + 10.0, "open", "rests on the plate"),
             ("hole centre, 1.5 mm up, hole closed", 0.0, 1500.0, "closed", "rests on the shutter"),
             ("rim, centre 0.3 r inside the circle, open", rh - 0.3 * r, 0.96 * r, "open", "rolls over the edge, leaves"),
             ("rim, centre 0.3 r outside the circle, open", rh + 0.3 * r, 0.96 * r, "open", "rests on the plate")]
    os.makedirs(work, exist_ok=True)
    rows = []
    for k, (name, rho, z, hole, expect) in enumerate(cases):
        x = add(con["hole_centre"], add(mul(u, rho), mul(n, z)))
        d = os.path.join(work, f"case{k + 1}")
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, "bead.csv"), "w") as f:
            f.write(f"id,x_um,y_um,z_um,r_um\n1,{g(x[0])},{g(x[1])},{g(x[2])},{g(r)}\n")
        sc = dict(raw)
        sc.pop("container_json", None)
        sc["container"] = {"axis_point_um": con["axis_point"], "axis_dir": con["axis"], "radius_um": con["radius"],
                           "bottom_point_um": con["bottom_point"], "bottom_normal": con["normal"],
                           "hole_radius_um": rh, "hole_depth_um": con["hole_depth"], "hole_center_um": con["hole_centre"]}
        sc.update({"beads_csv": "bead.csv", "phases": [{"name": "check", "duration_s": 0.03, "hole": hole}],
                   "snapshot_every_s": 0.001})
        with open(os.path.join(d, "scene.json"), "w") as f:
            json.dump(sc, f, indent=1)
        res = {}
        for tag, rim in (("lammps", True), ("lammps_no_rim", False)):
            dd = os.path.join(d, tag)
            write_deck(read_scene(os.path.join(d, "scene.json")), dd, None, rim)
            p = subprocess.run([lmp, "-in", "in.lammps", "-log", "none"], cwd=dd, capture_output=True, text=True, timeout=600)
            if p.returncode != 0:
                raise SceneError(f"lmp failed in {dd}: {(p.stdout + p.stderr).strip().splitlines()[-1]}")
            fr = json.load(open(os.path.join(dd, "frame.json")))
            Rt, O = transpose(fr["rotation"]), fr["origin_um"]
            res[tag] = [(st * scene["dt"], {i: add(matvec(Rt, mul(p3, 1 / UM)), O) for i, p3 in snap.items()})
                        for st, snap in read_snapshots_lammps(os.path.join(dd, "post", "snapshots.dump"))]
        if tomodem:
            dd = os.path.join(d, "tomodem")
            p = subprocess.run([tomodem, "simulate", os.path.join(d, "scene.json"), "--out", dd, "--threads", "1",
                                "--energy-every-s", "1"], capture_output=True, text=True, timeout=600)
            if p.returncode != 0:
                raise SceneError(f"tomodem simulate failed in {dd}: {(p.stdout + p.stderr).strip().splitlines()[-1]}")
            res["tomodem"] = read_snapshots_tomodem(dd)

        def final(tag):
            snap = res[tag][-1][1]
            if 1 not in snap:
                return "left"
            h = dot(sub(snap[1], con["bottom_point"]), n)
            return f"stays, {h - r:+.4f} um off the plate" if h > 0 else f"stays, {h + con['hole_depth'] - r:+.4f} um off the shutter"

        def gap(a, b):  # largest distance between two engines' tracks while both hold the bead
            m = 0.0
            for (_, sa), (_, sb) in zip(res[a], res[b]):
                if 1 in sa and 1 in sb:
                    m = max(m, norm(sub(sa[1], sb[1])))
            return m
        row = {"case": name, "expected": expect, "lammps": final("lammps"), "lammps_no_rim": final("lammps_no_rim")}
        if tomodem:
            row["tomodem"] = final("tomodem")
            row["track_gap_um"] = gap("tomodem", "lammps")
            row["track_gap_no_rim_um"] = gap("tomodem", "lammps_no_rim")
        rows.append(row)
    print(f"One bead of r = {r:.4g} um (the scene's median), 30 ms, snapshots every 1 ms; track gap: the largest distance "
          "between the engines' bead centres over the snapshots while both still hold it.\n")
    print("| bead | expected | TomoDEM | LAMMPS deck | LAMMPS, no rim atoms | track gap to TomoDEM (um): deck / no rim |")
    print("|---|---|---|---|---|---|")
    for w in rows:
        print(f"| {w['case']} | {w['expected']} | {w.get('tomodem', '-')} | {w['lammps']} | {w['lammps_no_rim']} | "
              + (f"{w['track_gap_um']:.3g} / {w['track_gap_no_rim_um']:.3g} |" if tomodem else "- |"))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="usage examples:\n" + __doc__.split("\n\n")[2])
    ap.add_argument("scene", nargs="?", help="scene JSON (CONTRACT.md)")
    ap.add_argument("out_dir", nargs="?", help="folder for in.lammps, beads.data, frame.json, post/")
    ap.add_argument("--time-step-s", type=float, help="step instead of the scene's time_step_s")
    ap.add_argument("--reference-radii-um", type=float, nargs=2, metavar=("R1", "R2"),
                    help="k_n for the m_eff of this pair (default: two beads of the median radius)")
    ap.add_argument("--no-rim", action="store_true",
                    help="leave out the ring of rim atoms (to see what the hole's edge does)")
    ap.add_argument("--to-csv", nargs=2, metavar=("DUMP", "OUT_CSV"),
                    help="convert a dump of the deck to the bead CSV in the scene frame, then stop")
    ap.add_argument("--frame", help="frame.json for --to-csv (default: beside the dump's post/ folder)")
    ap.add_argument("--check-walls", action="store_true",
                    help="instead of a deck: one-bead checks of the walls in OUT_DIR (runs lmp; see --tomodem)")
    ap.add_argument("--tomodem", help="with --check-walls: this tomodem binary runs the same beads")
    a = ap.parse_args(argv)
    try:
        if a.to_csv:
            n = dump_to_csv(a.to_csv[0], a.to_csv[1], a.frame)
            print(f"{PROG}: {n} beads -> {a.to_csv[1]}")
            return 0
        if not a.scene or not a.out_dir:
            ap.error("give SCENE.json OUT_DIR (or --to-csv DUMP OUT.csv)")
        if a.check_walls:
            check_walls(a.scene, a.out_dir, a.tomodem)
            return 0
        if a.time_step_s is not None and not (a.time_step_s > 0 and math.isfinite(a.time_step_s)):
            raise SceneError("--time-step-s must be positive")
        scene = read_scene(a.scene, a.time_step_s)
        info = write_deck(scene, a.out_dir, a.reference_radii_um, not a.no_rim)
        print(f"{PROG}: {info['n_beads']} beads ({info['n_frozen']} immobilised at the start), {info['n_rim']} rim atoms, "
              f"{info['steps']} steps -> {os.path.join(a.out_dir, 'in.lammps')}")
        print(f"{PROG}: contact law: {info['summary']}")
        return 0
    except (SceneError, OSError, ValueError) as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
