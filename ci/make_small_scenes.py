#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Write the small many-body scenes of reference/small/NAME/{scene.toml,initial.csv}.

usage: /usr/bin/python3 ci/make_small_scenes.py [--out reference/small] [NAME ...]

Everything is seeded (one numpy Generator per scene, seeded from a fixed base and the scene
name), so running it again rewrites byte-identical files. Units: a = 1 (mean radius), E = 1,
eta = 1.

Two constraints of YADE shape every scene:
* No pair may start with a negative surface gap: Law2_ScGeom_ImplicitLubricationPhys then
  recurses forever (ci/yade_guard.py kills it). Random states are built by a quench of random
  positions with FIRE minimisation of the overlap energy (pack() below) and every pair, through all 27 periodic images, is checked
  to have a bare surface gap >= MIN_GAP before the scene is written.
* InsertionSortCollider refuses a body whose bound spans more than half the cell along an axis
  ("Body larger than half of the cell size"). A bound is 2*(f*r + verletDist) wide, verletDist =
  0.5*r_min by default, widened further in a sheared cell. That puts a floor under the cell size:
  L > 4*(f*r_max + 0.5*r_min)*(shear widening), which is why the 16-sphere scene is dilute and uses
  a short detection range (check_collider_limit() below refuses a scene that breaks it).

The two lattice scenes (build_lattice()) start most pairs inside the roughness layer on purpose
(bare gaps >= CONTACT_MIN_GAP, still positive) and also check the gap a new interaction starts
from, un - d(un)/dt * dt (check_back_gaps()), since initial velocities could make it negative.

Time step: dt = DT_FACTOR * t_rot with t_rot = I_min / (1.5*pi*eta*r_min^3*ln(1/(2*eps))), the
explicit-rotation limit measured on Debian's YADE 2023.02a (0.15 t_rot was stable everywhere
in the paper's scenes, 0.3 t_rot blew up at phi = 0.64).
"""
import argparse
import math
import os
import sys
import zlib

import numpy as np

BASE_SEED = 20240611
EPS = 1.0e-3
ETA = 1.0
YOUNG = 1.0
POISSON = 0.3
KEPS = 5.0e4
DT_FACTOR = 0.15
MIN_GAP = 2.0e-3  # bare surface gap every pair must have at step 0 (2*eps*a: outside the roughness layer)
# The contact scenes start some pairs inside the roughness layer (u < 2*eps*a: an asperity contact
# from step 0); a scene may lower its own floor ("min_gap") but never below this: a bare gap must
# stay positive (a negative one makes YADE recurse forever).
CONTACT_MIN_GAP = 1.1e-3
INTERACTIONS_UNTIL = 100  # interactions.csv covers steps 0..99 (the tests require >= 100)
RELAX_GAP = 3.0e-3  # the relaxation works with this margin so that MIN_GAP holds with room to spare
RADIUS_SD = 0.1
RADIUS_CUT = 3.0  # Gaussian radii redrawn beyond 3 sd (0.7..1.3)


# ------------------------------------------------------------------------------------- helpers
def rng_for(name):
    return np.random.default_rng([BASE_SEED, zlib.crc32(name.encode())])


def draw_radii(rng, n):
    r = rng.normal(1.0, RADIUS_SD, n)
    bad = np.abs(r - 1.0) > RADIUS_CUT * RADIUS_SD
    while bad.any():
        r[bad] = rng.normal(1.0, RADIUS_SD, bad.sum())
        bad = np.abs(r - 1.0) > RADIUS_CUT * RADIUS_SD
    return r


def phi_of(radii, h):
    """Volume fraction counting the roughness layer, as the timeseries' phi column."""
    return 4.0 * math.pi / (3.0 * abs(np.linalg.det(h))) * float(np.sum((radii * (1.0 + EPS)) ** 3))


def t_rot(r_min, density):
    inertia = 0.4 * (4.0 / 3.0 * math.pi * r_min**3 * density) * r_min**2
    return inertia / (1.5 * math.pi * ETA * r_min**3 * math.log(1.0 / (2.0 * EPS)))


def round_down(x, digits=3):
    """x rounded down to `digits` significant digits (a tidy dt that is never above the limit)."""
    e = math.floor(math.log10(x)) - digits + 1
    return float(f"{math.floor(x / 10.0**e)}e{e}")


def min_image(dx_frac):
    return dx_frac - np.round(dx_frac)


def all_gaps(pos, radii, h):
    """Smallest bare surface gap of every pair i<j over all 27 periodic images, and the smallest
    gap between a sphere and its own images."""
    hinv = np.linalg.inv(h)
    s = pos @ hinv.T
    ds = s[:, None, :] - s[None, :, :]
    ds -= np.round(ds)
    best = np.full(ds.shape[:2], np.inf)
    own = np.inf
    for a in (-1, 0, 1):
        for b in (-1, 0, 1):
            for c in (-1, 0, 1):
                d = (ds + np.array([a, b, c])) @ h.T
                dist = np.sqrt(np.sum(d * d, axis=-1))
                best = np.minimum(best, dist)
                if (a, b, c) != (0, 0, 0):
                    own = min(own, float(np.min(np.linalg.norm(np.array([a, b, c]) @ h.T) - 2 * radii)))
    gaps = best - (radii[:, None] + radii[None, :])
    iu = np.triu_indices(len(radii), 1)
    return gaps[iu], own


def overlaps(s, r, h):
    """Pair overlaps (counted with the margin RELAX_GAP) and unit vectors j->i, nearest image by
    rounding fractional coordinates (exact for pairs closer than ~L/3, all that overlap here)."""
    ds = min_image(s[:, None, :] - s[None, :, :])
    d = ds @ h.T
    dist = np.sqrt(np.sum(d * d, axis=-1))
    np.fill_diagonal(dist, np.inf)
    overlap = (r[:, None] + r[None, :] + RELAX_GAP) - dist
    overlap[overlap < 0.0] = 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = d / dist[:, :, None]
    unit[~np.isfinite(unit)] = 0.0
    return overlap, unit


def relax(s, r, h, iu, max_steps):
    """FIRE minimisation (Bitzek et al. 2006) of the harmonic overlap energy 0.5*sum(overlap^2)
    at fixed radii r. Returns (fractional positions, converged?); converged when every overlap is
    below (RELAX_GAP - MIN_GAP)/2."""
    hinv = np.linalg.inv(h)
    x = s @ h.T
    v = np.zeros_like(x)
    dt, dt_max, alpha, n_pos = 0.1, 0.5, 0.1, 0
    tol = 0.5 * (RELAX_GAP - MIN_GAP)
    for _ in range(max_steps):
        s = x @ hinv.T
        overlap, unit = overlaps(s, r, h)
        if overlap[iu].max() < tol:
            return s - np.floor(s), True
        force = np.sum(overlap[:, :, None] * unit, axis=1)
        p = float(np.sum(force * v))
        fn = math.sqrt(float(np.sum(force * force)))
        vn = math.sqrt(float(np.sum(v * v)))
        if p > 0.0:
            v = (1.0 - alpha) * v + alpha * force * (vn / fn if fn > 0 else 0.0)
            n_pos += 1
            if n_pos > 5:
                dt = min(dt * 1.1, dt_max)
                alpha *= 0.99
        else:
            v[:] = 0.0
            dt *= 0.5
            alpha = 0.1
            n_pos = 0
        v += dt * force
        x += dt * v
    s = x @ hinv.T
    return s - np.floor(s), False


def pack(radii, h, rng, rounds=40, steps=5000):
    """Random non-overlapping positions in the cell h (columns = cell vectors).

    A quench: uniformly random positions at the full radii, then FIRE minimisation of the overlap
    energy (relax()) until every pair is clear by at least MIN_GAP (plus margin). Starting straight
    at the target density reaches phi = 0.62 in seconds, where a slow inflation (growing the radii
    step by step with relaxations in between) got stuck near 0.613 for 64 spheres."""
    n = len(radii)
    iu = np.triu_indices(n, 1)
    s = rng.random((n, 3))
    for _ in range(rounds):
        s, ok = relax(s, radii, h, iu, steps)
        if ok:
            return s @ h.T
    raise RuntimeError(f"pack: overlaps remain after {rounds * steps} FIRE steps (phi {phi_of(radii, h):.4f})")


def check_collider_limit(radii, h, f):
    """Refuse a scene whose largest bound would span over half the cell (see module docs).

    The bound of a sphere is f*r + verletDist (0.5*r_min by default) on each side; in a sheared
    cell each half-size grows by 0.5*(1/c - 1) times itself for each of the two other axes, c being
    the squared sine of the angle between the two other cell vectors. The collider compares the
    bound with half the length of each cell vector. Conservative: the verlet part is widened too."""
    r_min, r_max = float(np.min(radii)), float(np.max(radii))
    cols = [h[:, i] / np.linalg.norm(h[:, i]) for i in range(3)]
    widen = 1.0
    for i in range(3):
        c = float(np.sum(np.cross(cols[(i + 1) % 3], cols[(i + 2) % 3]) ** 2))
        widen += 0.5 * (1.0 / c - 1.0)
    bound = 2.0 * (f * r_max + 0.5 * r_min) * widen
    limit = 0.5 * min(float(np.linalg.norm(h[:, i])) for i in range(3))
    if not bound < limit:
        raise RuntimeError(f"collider: bound {bound:.3f} >= half cell {limit:.3f} (f={f}, r_max={r_max:.3f})")
    return bound, limit


# ------------------------------------------------------------------------------------- scenes
def fmt(x):
    return repr(float(x))


def fmt_matrix(m):
    return "[" + ", ".join("[" + ", ".join(fmt(x) for x in row) + "]" for row in m) + "]"


def write_scene(out, sc, pos, radii, vel=None):
    d = os.path.join(out, sc["name"])
    os.makedirs(d, exist_ok=True)
    h = np.array(sc["h"], dtype=float)
    gaps, own = all_gaps(pos, radii, h)
    min_gap = sc.get("min_gap", MIN_GAP)
    if not min_gap >= CONTACT_MIN_GAP:
        raise RuntimeError(f"{sc['name']}: min_gap {min_gap} below the floor {CONTACT_MIN_GAP}")
    if len(gaps) and not gaps.min() >= min_gap:
        raise RuntimeError(f"{sc['name']}: smallest surface gap {gaps.min():.3e} < {min_gap}")
    if not own > 0:
        raise RuntimeError(f"{sc['name']}: a sphere overlaps its own periodic image")
    f = sc["law"]["detection_factor"]
    bound, limit = check_collider_limit(radii, h, f)
    dt_run = sc.get("dt") or round_down(DT_FACTOR * t_rot(float(np.min(radii)), sc["density"]))
    if vel is not None:
        check_back_gaps(sc["name"], pos, radii, h, vel, dt_run, min_gap)
    phi = phi_of(radii, h)
    r_min = float(np.min(radii))
    tr = t_rot(r_min, sc["density"])
    dt = sc.get("dt") or round_down(DT_FACTOR * tr)
    steps = sc["steps"]
    vg = np.array(sc["vel_grad"], dtype=float)
    strain = vg[0, 1] * dt * steps
    vol_rate = float(np.trace(vg))
    lines = ["# " + line if line else "#" for line in sc["about"].strip("\n").split("\n")]
    lines += [
        "#",
        f"# Generated by ci/make_small_scenes.py (seed {BASE_SEED} + crc32('{sc.get('seed_name', sc['name'])}')); do not edit by hand.",
        f"# N = {len(radii)}, phi = {phi:.4f} (counting the roughness layer), radii {r_min:.4f}..{float(np.max(radii)):.4f},",
        f"# smallest initial surface gap {gaps.min() if len(gaps) else float('nan'):.4g} (all 27 images).",
    ]
    if "timestepper" in sc:
        lines += [
            f"# dt: set by GlobalStiffnessTimeStepper (a fixed dt would be {DT_FACTOR} t_rot = {dt:.6g},",
            f"# t_rot = I_min/(1.5 pi eta r_min^3 ln(1/(2 eps))) = {tr:.5g}); shear rate {vg[0, 1]:.3g}.",
        ]
    else:
        lines += [
            f"# dt = {dt:.6g} = {dt / tr:.4f} t_rot (t_rot = I_min/(1.5 pi eta r_min^3 ln(1/(2 eps))) = {tr:.5g});",
            f"# shear strain over the run {strain:.4g}, volumetric strain rate {vol_rate:.3g}"
            f" (volume x{math.exp(vol_rate * dt * steps):.4f} over the run).",
        ]
    if sc.get("contact_note"):
        lines += contact_timescales(pos, radii, h, sc["density"], dt)
    lines += [
        f"# Collider bound {bound:.3f} < half cell {limit:.3f} (see ci/make_small_scenes.py).",
    ]
    if sc["vel_grad"][0][1] != 0.0:
        lines.append(f"# Stokes number St = rho*gamma_dot*a^2/eta = {sc['density'] * sc['vel_grad'][0][1]:.3g}.")
    blocked = sc.get("blocked", {})
    if sc.get("gravity"):
        g = np.array(sc["gravity"], dtype=float)
        fall = 0.5 * float(np.linalg.norm(g)) * (dt * steps) ** 2
        lines.append(f"# Gravity {sc['gravity']}: free fall over the run 0.5 |g| t^2 = {fall:.3g} a.")
    if blocked:
        kinds = {}
        for i, dofs in sorted(blocked.items()):
            kinds.setdefault(dofs, []).append(i)
        lines.append("# Blocked DOFs (state.blockedDOFs): " + "; ".join(f"{k!r}: bodies {v}" for k, v in kinds.items()) + ".")
    text = "\n".join(lines) + "\n\n"
    text += "[cell]\n"
    text += f"h = {fmt_matrix(sc['h'])}\n"
    text += f"vel_grad = {fmt_matrix(sc['vel_grad'])}\n"
    text += "homo_deform = 2\n"
    text += f"flip = {'true' if sc.get('flip') else 'false'}\n\n"
    text += "[material]\n"
    text += f"young = {fmt(YOUNG)}\npoisson = {fmt(POISSON)}\ndensity = {fmt(sc['density'])}\n"
    text += f"friction_angle = {fmt(sc.get('friction_angle', 0.0))}\n\n"
    text += "[law]\n"
    for k, v in sc["law"].items():
        text += f"{k} = {('true' if v else 'false') if isinstance(v, bool) else (str(v) if isinstance(v, int) else fmt(v))}\n"
    text += "\n[particles]\nfile = \"initial.csv\"\n\n[run]\n"
    if "timestepper" not in sc:
        text += f"dt = {fmt(dt)}\n"
    text += f"steps = {steps}\ninteractions_until = {sc.get('interactions_until', INTERACTIONS_UNTIL)}\nrecord_every = 1\ntrajectory_every = {sc['trajectory_every']}\n"
    if sc.get("gravity"):
        text += f"gravity = [{', '.join(fmt(x) for x in sc['gravity'])}]\n"
    if "sum_order" in sc:
        text += f'sum_order = "{sc["sum_order"]}"\n'
    if "timestepper" in sc:
        text += "\n[run.timestepper]\n"
        for k, v in sc["timestepper"].items():
            text += f"{k} = {('true' if v else 'false') if isinstance(v, bool) else (str(v) if isinstance(v, int) else fmt(v))}\n"
    with open(os.path.join(d, "scene.toml"), "w") as fh:
        fh.write(text)
    with open(os.path.join(d, "initial.csv"), "w") as fh:
        cols = "id,x,y,z,radius" + (",vx,vy,vz,wx,wy,wz" if vel is not None else "") + (",blocked" if blocked else "")
        fh.write(cols + "\n")
        for i in range(len(radii)):
            row = [str(i)] + [fmt(x) for x in pos[i]] + [fmt(radii[i])]
            if vel is not None:
                row += [fmt(x) for x in vel[i]]
            if blocked:
                row.append(blocked.get(i, ""))
            fh.write(",".join(row) + "\n")
    return {"name": sc["name"], "n": len(radii), "phi": phi, "dt": dt, "steps": steps, "min_gap": float(gaps.min()) if len(gaps) else None}


def open_gaps(pos, radii):
    """Bare surface gaps of every pair of an aperiodic scene (no images)."""
    n = len(radii)
    return np.array([np.linalg.norm(pos[j] - pos[i]) - radii[i] - radii[j] for i in range(n) for j in range(i + 1, n)])


def write_open_scene(out, sc, pos, radii, vel=None):
    """An aperiodic scene ([cell] periodic = false, YADE's O.periodic = False): no cell, so no
    images, no collider bound limit and no volume fraction; every pair's bare gap, and the gap a
    new interaction starts its history from (un - d(un)/dt * dt), must be >= min_gap."""
    d = os.path.join(out, sc["name"])
    os.makedirs(d, exist_ok=True)
    gaps = open_gaps(pos, radii)
    min_gap = sc.get("min_gap", MIN_GAP)
    if len(gaps) and not gaps.min() >= min_gap:
        raise RuntimeError(f"{sc['name']}: smallest surface gap {gaps.min():.3e} < {min_gap}")
    dt, steps = sc["dt"], sc["steps"]
    if vel is not None:
        worst = math.inf
        for i in range(len(radii)):
            for j in range(i + 1, len(radii)):
                b = pos[j] - pos[i]
                dist = float(np.linalg.norm(b))
                undot = float(np.dot(vel[j][:3] - vel[i][:3], b / dist))
                worst = min(worst, dist - radii[i] - radii[j] - undot * dt)
        if worst < min_gap:
            raise RuntimeError(f"{sc['name']}: a pair starts its gap history at {worst:.3e} < {min_gap}")
    lines = ["# " + line if line else "#" for line in sc["about"].strip("\n").split("\n")]
    lines += [
        "#",
        f"# Generated by ci/make_small_scenes.py (seed {BASE_SEED} + crc32('{sc['name']}')); do not edit by hand.",
        f"# N = {len(radii)}, aperiodic (no cell), radii {float(np.min(radii)):.4f}..{float(np.max(radii)):.4f},",
        f"# smallest initial surface gap {gaps.min() if len(gaps) else float('nan'):.4g}; dt = {dt:.6g}, {steps} steps.",
    ]
    blocked = sc.get("blocked", {})
    if sc.get("gravity"):
        g = np.array(sc["gravity"], dtype=float)
        fall = 0.5 * float(np.linalg.norm(g)) * (dt * steps) ** 2
        lines.append(f"# Gravity {sc['gravity']}: free fall over the run 0.5 |g| t^2 = {fall:.3g} a.")
    if blocked:
        kinds = {}
        for i, dofs in sorted(blocked.items()):
            kinds.setdefault(dofs, []).append(i)
        lines.append("# Blocked DOFs (state.blockedDOFs): " + "; ".join(f"{k!r}: bodies {v}" for k, v in kinds.items()) + ".")
    text = "\n".join(lines) + "\n\n"
    text += "[cell]\nperiodic = false\n\n"
    text += "[material]\n"
    text += f"young = {fmt(sc.get('young', YOUNG))}\npoisson = {fmt(POISSON)}\ndensity = {fmt(sc['density'])}\n"
    text += f"friction_angle = {fmt(sc.get('friction_angle', 0.0))}\n\n"
    text += "[law]\n"
    for k, v in sc["law"].items():
        text += f"{k} = {('true' if v else 'false') if isinstance(v, bool) else (str(v) if isinstance(v, int) else fmt(v))}\n"
    text += "\n[particles]\nfile = \"initial.csv\"\n\n[run]\n"
    text += f"dt = {fmt(dt)}\n"
    text += f"steps = {steps}\ninteractions_until = {sc.get('interactions_until', INTERACTIONS_UNTIL)}\nrecord_every = 1\ntrajectory_every = {sc['trajectory_every']}\n"
    if sc.get("gravity"):
        text += f"gravity = [{', '.join(fmt(x) for x in sc['gravity'])}]\n"
    with open(os.path.join(d, "scene.toml"), "w") as fh:
        fh.write(text)
    with open(os.path.join(d, "initial.csv"), "w") as fh:
        cols = "id,x,y,z,radius" + (",vx,vy,vz,wx,wy,wz" if vel is not None else "") + (",blocked" if blocked else "")
        fh.write(cols + "\n")
        for i in range(len(radii)):
            row = [str(i)] + [fmt(x) for x in pos[i]] + [fmt(radii[i])]
            if vel is not None:
                row += [fmt(x) for x in vel[i]]
            if blocked:
                row.append(blocked.get(i, ""))
            fh.write(",".join(row) + "\n")
    return {"name": sc["name"], "n": len(radii), "phi": float("nan"), "dt": dt, "steps": steps, "min_gap": float(gaps.min()) if len(gaps) else None}


def check_back_gaps(name, pos, radii, h, vel, dt, min_gap):
    """Refuse initial velocities that give a pair a negative starting gap in the law.

    A new interaction starts its gap history one step back, u = un - d(un)/dt * dt (the law's
    prevUn), so a pair that is pulled apart at step 0 starts below its bare gap: it must stay
    >= min_gap too (with gap 1.3e-3 a and a separation velocity of 0.05 it was -4.4e-4 and YADE
    looped forever)."""
    hinv = np.linalg.inv(h)
    worst = math.inf
    for i in range(len(radii)):
        for j in range(i + 1, len(radii)):
            ds = (pos[j] - pos[i]) @ hinv.T
            ds -= np.round(ds)
            d = ds @ h.T
            dist = float(np.linalg.norm(d))
            gap = dist - radii[i] - radii[j]
            if gap > 0.1:
                continue
            undot = float(np.dot(vel[j][:3] - vel[i][:3], d / dist))
            worst = min(worst, gap - undot * dt)
    if worst < min_gap:
        raise RuntimeError(f"{name}: a pair starts its gap history at {worst:.3e} < {min_gap} (gap - d(un)/dt * dt)")


def contact_timescales(pos, radii, h, density, dt):
    """Header lines comparing dt with the contact time scales of the close pairs (gap < 0.1 a).

    In the law the asperity stiffness keps*kn acts on the gap u only, in series with the surface
    stiffness kn: the force on the bodies is kn*(un - u), so the stiffness the bodies feel is
    kn*keps/(1 + keps) < kn, and sqrt(m_red/kn) is the elastic limit of the explicit integration.
    keps*kn makes the gap equation stiff, with rate keps*kn*u/(1.5 nu_n) (nu_n = pi eta a^2) at
    u = 2 eps a; resolution 0 integrates that equation implicitly (trapezoidal, sub-stepped)."""
    gaps_near = []
    hinv = np.linalg.inv(h)
    for i in range(len(radii)):
        for j in range(i + 1, len(radii)):
            ds = (pos[j] - pos[i]) @ hinv.T
            ds -= np.round(ds)
            g = float(np.linalg.norm(ds @ h.T)) - radii[i] - radii[j]
            if g < 0.1:
                gaps_near.append((i, j))
    if not gaps_near:
        return []
    mass = 4.0 / 3.0 * math.pi * radii**3 * density
    t_el, t_eps, rate = math.inf, math.inf, 0.0
    for i, j in gaps_near:
        m_red = mass[i] * mass[j] / (mass[i] + mass[j])
        kn = 2.0 * YOUNG * radii[i] * YOUNG * radii[j] / (YOUNG * radii[i] + YOUNG * radii[j])
        a = 0.5 * (radii[i] + radii[j])
        t_el = min(t_el, math.sqrt(m_red / kn))
        t_eps = min(t_eps, math.sqrt(m_red / (KEPS * kn)))
        rate = max(rate, KEPS * kn * 2.0 * EPS * a / (1.5 * math.pi * ETA * a * a))
    return [
        f"# Contact time scales of the {len(gaps_near)} close pairs: sqrt(m_red/kn) >= {t_el:.4g} ({t_el / dt:.3g} dt);",
        f"# sqrt(m_red/(keps kn)) >= {t_eps:.4g} ({t_eps / dt:.3g} dt), but the asperity stiffness keps kn acts on the",
        "# gap u only, in series with kn (force kn (un - u)), so the bodies feel less than kn and the",
        "# elastic limit is sqrt(m_red/kn); keps kn makes the gap equation stiff (rate keps kn u/(1.5 nu_n)",
        f"# <= {rate:.3g}, x dt = {rate * dt:.3g}), which resolution 0 integrates implicitly. dt is the",
        "# rotational limit of the other scenes.",
    ]


def build_lattice(name, n_side, gap_mean, gap_half, spin_sd, vel_grad, steps, frames, about, density=5.0, **extra):
    """A simple cubic lattice of n_side^3 spheres touching their 6 axial neighbours' roughness layer.

    Lattice spacing 2 + gap_mean; radii 1 + U(-gap_half/2, gap_half/2) (seeded), so every axial
    pair starts with a bare gap in gap_mean +- gap_half (diagonal neighbours are 0.83 a apart,
    beyond a detection factor 1.1). No initial translational velocity (a new interaction starts
    its gap history at un - d(un)/dt * dt, check_back_gaps()); Gaussian initial spins of sd
    spin_sd, which make the surfaces slide, roll and twist against each other at every contact."""
    rng = rng_for(name)
    n = n_side**3
    radii = 1.0 + rng.uniform(-0.5 * gap_half, 0.5 * gap_half, n)
    spacing = 2.0 + gap_mean
    L = n_side * spacing
    grid = np.array([(i, j, k) for i in range(n_side) for j in range(n_side) for k in range(n_side)], dtype=float)
    pos = (grid + 0.5) * spacing
    vel = np.zeros((n, 6))
    vel[:, 3:] = rng.normal(0.0, spin_sd, (n, 3))
    sc = {
        "name": name,
        "about": about,
        "h": cubic(L),
        "vel_grad": vel_grad,
        "density": density,
        "steps": steps,
        "trajectory_every": steps // frames,
        "contact_note": True,
    }
    sc.update(extra)
    return sc, pos, radii, vel


def law(f, max_dist):
    return {
        "detection_factor": float(f),
        "eta": ETA,
        "eps": EPS,
        "keps": KEPS,
        "resolution": 0,
        "max_dist": float(max_dist),
    }


def cubic(L, tilt=0.0):
    return [[L, tilt * L, 0.0], [0.0, L, 0.0], [0.0, 0.0, L]]


def shear(g, comp=0.0):
    """velGrad of simple shear vx = g*y plus isotropic compression at rate comp (both >= 0)."""
    c = -comp if comp else 0.0
    return [[c, float(g), 0.0], [0.0, c, 0.0], [0.0, 0.0, c]]


def random_scene(name, *args, **kw):
    """(name, builder) of a random polydisperse suspension; packing happens only when built."""
    return name, lambda: build_random(name, *args, **kw)


def build_random(name, n, phi, f, max_dist, gdot, comp, steps, frames, about, density=5.0, tilt=0.0, **extra):
    """A random polydisperse suspension at volume fraction phi (roughness layer counted)."""
    seed_name = extra.pop("seed_name", name)
    rng = rng_for(seed_name)
    radii = draw_radii(rng, n)
    vol = 4.0 * math.pi / 3.0 * float(np.sum((radii * (1.0 + EPS)) ** 3)) / phi
    L = vol ** (1.0 / 3.0)
    sc = {
        "name": name,
        "about": about,
        "h": cubic(L, tilt),
        "vel_grad": shear(gdot, comp),
        "density": density,
        "law": law(f, max_dist),
        "steps": steps,
        "trajectory_every": steps // frames,
        "seed_name": seed_name,
    }
    rule = extra.pop("blocked_rule", None)
    sc.update(extra)
    pos = pack(radii, np.array(sc["h"]), rng)
    if rule is not None:
        sc["blocked"] = rule(pos, radii, np.array(sc["h"]))
    return sc, pos, radii, None


def fix_lowest(count):
    """A blocked_rule: fix (blockedDOFs 'xyzXYZ') the `count` spheres nearest the bottom of the
    cell (smallest fractional y): a sparse fixed layer for the others to settle on."""

    def rule(pos, radii, h):
        s = pos @ np.linalg.inv(h).T
        y = s[:, 1] - np.floor(s[:, 1])
        return {int(i): "xyzXYZ" for i in np.argsort(y, kind="stable")[:count]}

    return rule


def scenes():
    out = []

    # --- two spheres, interacting through the periodic y boundary under shear
    def pair():
        radii = np.array([1.0, 1.0])
        pos = np.array([[5.0, 1.0, 5.5], [6.8, 10.8, 5.5]])
        return (
            {
                "name": "pair_boundary_shear",
                "about": """\
Two equal spheres that interact only through the periodic y boundary of a sheared cell.
Sphere 1 sits near the top face (y = 10.8), sphere 0 near the bottom (y = 1.0): the image of
sphere 1 below the cell is 1.2 a below and 1.8 a ahead of sphere 0 (initial gap 0.17 a), and
the shear (vx = gamma_dot*y) drives it towards sphere 0. The pair's relative velocity is purely
the image velocity shift gamma_dot*h_yy, and its cellDist is nonzero in y. Lubrication stops
the approach near gap 0.1 a within ~120 steps; the pair then moves as a slowly turning doublet
(in this model no drag from the background flow acts, only the pair forces change a sphere's
velocity). Sphere 1 crosses the x boundary during the run (it moves ~18 a in x), so unwrapped
positions are exercised. High shear rate (0.02) and St = 0.1 so that the image travels ~2 a in
2000 steps; detection factor 2 so the pair is an interaction from step 0.""",
                "h": cubic(11.0),
                "vel_grad": shear(0.02),
                "density": 5.0,
                "law": law(2.0, 2.0),
                "steps": 2000,
                "trajectory_every": 50,
            },
            pos,
            radii,
            None,
        )

    out.append(("pair_boundary_shear", pair))

    # --- three-sphere chain along the compressional axis of simple shear
    def chain():
        radii = np.array([0.9, 1.0, 1.1])
        n_hat = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0)
        c = np.array([6.0, 6.0, 6.0])
        gap = 0.05
        p1 = c
        p0 = c - n_hat * (radii[0] + radii[1] + gap)
        p2 = c + n_hat * (radii[1] + radii[2] + gap)
        return (
            {
                "name": "chain3_shear",
                "about": """\
A chain of three spheres (radii 0.9, 1.0, 1.1; gaps 0.05 a) laid along the compressional axis
(1,-1,0) of simple shear: both pairs are squeezed by the flow and the middle sphere takes forces
and torques from two interactions at once (many-body summation a pair case cannot show). The
chain turns clockwise with the flow (-45 deg to about -62 deg over the run) and its gaps
oscillate (0.05 -> 0.012 -> 0.08 -> 0.018 a, period ~900 steps): with E = 1 and St = 0.04 the
surface deflection (kn ~ 1 in series with the lubrication dashpot) and the spheres' inertia make
a weakly damped oscillator, so the pairs bounce rather than creep. gamma_dot = 0.01 so that this
happens within 2000 steps.""",
                "h": cubic(12.0),
                "vel_grad": shear(0.01),
                "density": 4.0,
                "law": law(2.0, 2.0),
                "steps": 2000,
                "trajectory_every": 50,
            },
            np.array([p0, p1, p2]),
            radii,
            None,
        )

    out.append(("chain3_shear", chain))

    # --- gravity on spheres that never meet another, beside one interacting pair
    def gravity_isolated():
        radii = np.array([1.0, 1.0, 1.0, 0.9, 1.1])
        pos = np.array(
            [
                [4.0, 4.0, 4.0],
                [4.0 + 2.06 / math.sqrt(2.0), 4.0 - 2.06 / math.sqrt(2.0), 4.0],
                [14.0, 14.0, 4.0],
                [4.0, 14.0, 14.0],
                [14.0, 5.0, 14.0],
            ]
        )
        return (
            {
                "name": "gravity5_isolated",
                "about": """\
Five spheres under an oblique gravity (2e-3, -1e-3, 1e-3) in a sheared and compressed cell
(shear 1e-3, compression 5e-4): a pair (0, 1; gap 0.06 a along the compressional axis) that
interacts through the run, and three spheres 10 a from everything that never interact:
body 2 free, body 3 with blockedDOFs 'xz' (gravity moves it along y only, so it drifts ~1 a
from the others), body 4 with 'XYZ'. The isolated bodies move only by gravity and the cell,
and interactions.csv covers the whole run (interactions_until = steps), so their trajectories
are held to YADE's bit for bit: the order in which gravity, the convective term and dt enter
the velocity (tests/small_references.rs, check 5).""",
                "h": cubic(20.0),
                "vel_grad": shear(1e-3, 5e-4),
                "density": 5.0,
                "law": law(1.1, 1.0),
                "steps": 2000,
                "trajectory_every": 50,
                "interactions_until": 2000,
                "gravity": [2e-3, -1e-3, 1e-3],
                "blocked": {3: "xz", 4: "XYZ"},
            },
            pos,
            radii,
            None,
        )

    out.append(("gravity5_isolated", gravity_isolated))

    # --- random suspensions
    out.append(
        random_scene(
            "r16_phi020_shear_compress",
            16,
            0.20,
            1.1,
            1.0,
            1e-3,
            5e-4,
            2000,
            40,
            """\
Sixteen random polydisperse spheres (Gaussian radii, sd 0.1) under simple shear and isotropic
compression at once: the smallest random scene, cheap enough to run live in CI. It is dilute
(phi = 0.20) and uses a short detection range (factor 1.1, MaxDist 1) because YADE's periodic
collider refuses a bound wider than half the cell, and a 16-sphere cell is small (L ~ 7 a).
The compression (velGrad diagonal -5e-4) shrinks the volume by ~9% over the run.""",
        )
    )
    out.append(
        random_scene(
            "r16_phi020_timestepper",
            16,
            0.20,
            1.1,
            1.0,
            1e-3,
            0.0,
            1000,
            40,
            """\
The same 16 spheres as r16_phi020_shear_compress, sheared only, with YADE's
GlobalStiffnessTimeStepper (viscEl = true, safety 0.8, update every step) instead of a fixed dt.
It exercises the timestepper path of the scene format: step 0 runs with YADE's default
Scene.dt = 1e-8 (the timestepper sits after the NewtonIntegrator and sets the dt of step 1 on),
and the dt column varies from step to step.""",
            seed_name="r16_phi020_shear_compress",
            timestepper={"safety": 0.8, "visc_el": True, "every": 1},
        )
    )
    out.append(
        random_scene(
            "r64_phi030_compress",
            64,
            0.30,
            1.5,
            1.5,
            0.0,
            1e-3,
            1000,
            40,
            """\
Sixty-four random polydisperse spheres at phi = 0.30 under isotropic compression only
(velGrad = -1e-3 * identity): the volume shrinks by ~7% and phi rises to ~0.32; the only
relative motion is the affine squeeze, so lubrication stresses are isotropic on average.
Detection factor 1.5, MaxDist 1.5 (the cell, L ~ 9.8 a, is too small for factor 2).""",
        )
    )
    out.append(
        random_scene(
            "r64_phi055_shear",
            64,
            0.55,
            1.2,
            1.0,
            1e-3,
            0.0,
            1000,
            40,
            """\
Sixty-four random polydisperse spheres at phi = 0.55 under simple shear (gamma_dot = 1e-3,
St = 5e-3): a dense, lubrication-dominated state where many pairs have gaps of a few 1e-2 a.
Detection factor 1.2 (the largest the 8 a cell allows, see the collider note), MaxDist 1.""",
        )
    )
    out.append(
        random_scene(
            "r64_phi062_shear_compress",
            64,
            0.62,
            1.15,
            1.0,
            1e-3,
            2.5e-3,
            1000,
            40,
            """\
Sixty-four random polydisperse spheres at phi = 0.62, close to jamming, sheared
(gamma_dot = 1e-3) while being compressed hard (velGrad diagonal -2.5e-3, volume x0.83 over the
run, phi to ~0.75): the soft (E = 1) surfaces deflect, the lubrication pressure grows by orders
of magnitude and, late in the run, pairs reach asperity contact (u < eps*a); frictionless, so
every contact slips. Detection factor 1.15 (cell L ~ 7.6 a), MaxDist 1.""",
        )
    )
    out.append(
        random_scene(
            "r64_phi062_timestepper",
            64,
            0.62,
            1.15,
            1.0,
            1e-3,
            2.5e-3,
            300,
            30,
            """\
The spheres and deformation of r64_phi062_shear_compress, with YADE's GlobalStiffnessTimeStepper
(viscEl = true, safety 0.5, update every step) instead of a fixed dt: the dense counterpart of
r16_phi020_timestepper. Each body sums the stiffnesses and damping coefficients of ~9
interactions, and YADE adds them in the order of its interaction container, so the scene runs
with sum_order = "yade" (rheodem sums in that order, emulating YADE's collider): in (id1, id2)
order the dt is 1 ulp off from step 3 and the runs part (reference/small/README.md, note 13).""",
            seed_name="r64_phi062_shear_compress",
            timestepper={"safety": 0.5, "visc_el": True, "every": 1},
            sum_order="yade",
        )
    )
    out.append(
        random_scene(
            "r256_phi030_shear",
            256,
            0.30,
            2.0,
            2.0,
            1e-3,
            0.0,
            1000,
            20,
            """\
256 random polydisperse spheres at phi = 0.30 under simple shear (gamma_dot = 1e-3, St = 5e-3)
with the paper's long detection range (factor 2, MaxDist 2): many interactions at large gaps,
where the lubrication is weak and the interaction bookkeeping (creation at 2x the radii sum,
erasure beyond MaxDist) is what is tested.""",
        )
    )
    out.append(
        random_scene(
            "r256_phi055_compress",
            256,
            0.55,
            2.0,
            2.0,
            0.0,
            1e-3,
            1000,
            20,
            """\
256 random polydisperse spheres at phi = 0.55 under isotropic compression (velGrad =
-1e-3 * identity, volume -7% over the run, phi to ~0.59), detection factor 2, MaxDist 2.""",
        )
    )
    out.append(
        random_scene(
            "r256_phi062_shear",
            256,
            0.62,
            2.0,
            2.0,
            1e-3,
            0.0,
            1000,
            20,
            """\
256 random polydisperse spheres at phi = 0.62 under simple shear (gamma_dot = 1e-3, St = 5e-3),
the paper's parameters (resolution 0, eps 1e-3, keps 5e4, detection factor 2, MaxDist 2):
the densest frictionless scene, the closest to the production runs.""",
        )
    )
    out.append(
        random_scene(
            "r256_phi062_friction_shear_compress",
            256,
            0.62,
            2.0,
            2.0,
            1e-3,
            3e-3,
            1000,
            20,
            """\
The initial state of r256_phi062_shear (same seed) with friction, friction_angle = 0.5 rad
(mu = tan 0.5 = 0.546), sheared (gamma_dot = 1e-3) and compressed hard (velGrad diagonal -3e-3,
volume x0.82, phi 0.62 -> ~0.75) so that asperity contacts (u < eps*a) form: with shear and
compression alone no pair reaches contact in 1000 steps (r256_phi062_shear has none). The soft
surfaces (E = 1) deflect first; contacts appear from ~step 650 and then carry a Coulomb-limited
shear contact force (the sc_* stresses), which frictionless scenes never have.""",
            seed_name="r256_phi062_shear",
            friction_angle=0.5,
        )
    )
    out.append(
        random_scene(
            "r256_phi055_flip",
            256,
            0.55,
            1.5,
            1.5,
            2e-3,
            0.0,
            1000,
            20,
            """\
256 random polydisperse spheres at phi = 0.55 in a cell that starts already sheared
(h_xy/h_yy = 0.485) with flip = true and gamma_dot = 2e-3 (St = 0.01): h_xy/h_yy passes 0.5 in the
first third of the run and YADE flips the cell (h_xy -> h_xy - h_yy, interactions' cellDist
remapped, collider re-initialised) while the stress must stay continuous.
Detection factor 1.5, MaxDist 1.5.""",
            tilt=0.485,
            flip=True,
        )
    )

    # --- lattices in asperity contact from step 0, kept loaded by compression
    out.append(
        (
            "lattice64_contact_friction",
            lambda: build_lattice(
                "lattice64_contact_friction",
                4,
                1.75e-3,
                5.5e-4,
                0.2,
                shear(1e-3, 2e-3),
                1000,
                40,
                """\
Sixty-four equal-sized spheres (radii 1 +- 2.75e-4) on a simple cubic lattice whose axial
neighbours start with bare gaps of 1.2e-3 .. 2.3e-3 a, i.e. mostly inside the roughness layer
(asperity contact is u < 2 eps a), with friction (friction_angle 0.5 rad, mu = 0.546), Gaussian
initial spins (sd 0.2; the particle file's wx..wz columns) that make the surfaces slide at every
contact, simple shear (gamma_dot = 1e-3) and isotropic compression (velGrad diagonal -2e-3)
that keeps the contacts loaded. Contacts and a Coulomb-limited shear contact force (sc_*
stresses) exist from the first steps, where the random scenes reach contact only after ~600
steps of strong compression. Detection factor 1.1 (only the 6 axial neighbours interact),
MaxDist 1.""",
                law=law(1.1, 1.0),
                friction_angle=0.5,
                min_gap=1.2e-3,
            ),
        )
    )
    out.append(
        (
            "lattice64_contact_roll_twist",
            lambda: build_lattice(
                "lattice64_contact_roll_twist",
                4,
                1.75e-3,
                5.5e-4,
                1.0,
                shear(1e-3, 2e-3),
                1000,
                40,
                """\
The lattice of lattice64_contact_friction (other seed) without friction and with roll and twist
lubrication on (stated explicitly): Gaussian initial spins of sd 1 (the particle file's wx..wz
columns), so that neighbours roll and twist against each other in asperity contact from step 0.
The roll torque (nu_n (3a/2) ln(a/u), nu_n = pi eta a^2) damps the relative rolling within a
few tens of steps and passes the spins' angular momentum to the lattice; the twist torque
(nu_n u ln(a/u)) is ~1e3 times weaker. Frictionless: every contact slips, sc_* stays 0.
Simple shear (gamma_dot = 1e-3) and isotropic compression (velGrad diagonal -2e-3) keep the
contacts loaded. Detection factor 1.1, MaxDist 1.""",
                law=dict(law(1.1, 1.0), roll=True, twist=True),
                min_gap=1.2e-3,
            ),
        )
    )
    # --- gravity and blocked degrees of freedom (NewtonIntegrator.gravity, State.blockedDOFs)
    out.append(
        random_scene(
            "r64_phi030_sediment",
            64,
            0.30,
            1.5,
            1.5,
            0.0,
            0.0,
            1000,
            40,
            """\
Sixty-four random polydisperse spheres at phi = 0.30 settling under gravity (g = 5e-3 along
-y, NewtonIntegrator.gravity) onto a sparse layer of the 8 spheres nearest the bottom of the
cell, fixed (blockedDOFs 'xyzXYZ'); no deformation of the cell. Without fixed spheres the
whole suspension would fall as one body (only pair forces act, no drag from the fluid): here
the falling spheres approach the fixed ones and each other through the periodic y boundary,
and lubrication slows them. Detection factor 1.5, MaxDist 1.5.""",
            gravity=[0.0, -5e-3, 0.0],
            blocked_rule=fix_lowest(8),
        )
    )
    out.append(
        random_scene(
            "r64_phi055_shear_blocked",
            64,
            0.55,
            1.2,
            1.0,
            1e-3,
            5e-4,
            1000,
            40,
            """\
Sixty-four random polydisperse spheres at phi = 0.55 under shear 1e-3 and isotropic
compression 5e-4 with blocked degrees of freedom: bodies 0-3 fixed ('xyzXYZ': they move only
with the cell's homothetic and convective terms), 4-7 'xz' (free along y only), 8-11 'XYZ'
(no rotation from torques), 12-13 'y', 14-15 'xyz' (spin only). The compression makes the
convective term L_prev v nonzero on every component. Detection factor 1.2, MaxDist 1.""",
            blocked={
                **{i: "xyzXYZ" for i in range(0, 4)},
                **{i: "xz" for i in range(4, 8)},
                **{i: "XYZ" for i in range(8, 12)},
                **{i: "y" for i in range(12, 14)},
                **{i: "xyz" for i in range(14, 16)},
            },
        )
    )
    out.append(
        random_scene(
            "r16_phi020_gravity_shear",
            16,
            0.20,
            1.1,
            1.0,
            1e-3,
            5e-4,
            2000,
            40,
            """\
The 16 spheres of r16_phi020_shear_compress (shear 1e-3 + compression 5e-4) with an oblique
gravity (1e-3, -3e-3, 5e-4) and blocked degrees of freedom: body 0 fixed ('xyzXYZ'), bodies 1
and 2 'xz' (gravity acts only along y on them), body 3 'Y'. Gravity enters the velocity with
the force and the convective term: v += dt ((F/m + g) + L_prev v).""",
            seed_name="r16_phi020_shear_compress",
            gravity=[1e-3, -3e-3, 5e-4],
            blocked={0: "xyzXYZ", 1: "xz", 2: "xz", 3: "Y"},
        )
    )
    # --- aperiodic scenes (O.periodic = False): no cell, no images, never wrapped
    def sediment(name, eps, gap, offset, about):
        """A sphere settling under gravity onto a fixed one, as YADE's checkLubrication.py and
        checkLubricationWithRoughness.py (resolution 2, theta 1, MaxDist 50, detection factor 3,
        SolutionTol 1e-10, MaxIter 100), in this file's units and shortened to 2000 steps."""
        radii = np.array([1.0, 1.0])
        pos = np.array([[0.0, 0.0, 0.0], [offset, math.sqrt((2.0 + gap) ** 2 - offset**2), 0.0]])
        return (
            {
                "name": name,
                "periodic": False,
                "about": about,
                "density": 5.0,
                "young": 100.0,
                "law": {
                    "detection_factor": 3.0,
                    "eta": ETA,
                    "eps": eps,
                    "keps": 1.0,
                    "resolution": 2,
                    "theta": 1.0,
                    "solution_tol": 1e-10,
                    "max_iter": 100,
                    "max_dist": 50.0,
                },
                "dt": 0.05,
                "steps": 2000,
                "trajectory_every": 50,
                "interactions_until": 2000,
                "gravity": [0.0, -0.002, 0.0],
                "blocked": {0: "xyzXYZ"},
            },
            pos,
            radii,
            None,
        )

    out.append(
        (
            "open2_sediment_rough",
            lambda: sediment(
                "open2_sediment_rough",
                0.01,
                0.035,
                0.05,
                """\
Aperiodic (cell.periodic = false): YADE's checkLubricationWithRoughness.py in these units. Sphere 1
settles under gravity (0, -0.002, 0) onto sphere 0, which is fixed (blockedDOFs 'xyzXYZ'), from a
bare gap of 0.035 a, 0.05 a off the vertical through sphere 0 so that the tangential and roll
terms are exercised (it slowly rolls off). Roughness eps = 0.01: the gap closes as
~exp(-8/9 t/tau_c) (tau_c = eta/(a rho g) = 100) and the asperities touch (u < 2 eps a) within
the run; E = 100 so that the asperity spring holds the weight (m g/kn ~ 4e-4 a << 2 eps a). No periodic image, no volume:
YADE's stresses are zero there (docs/scene-format.md).""",
            ),
        )
    )
    out.append(
        (
            "open2_sediment_smooth",
            lambda: sediment(
                "open2_sediment_smooth",
                0.0,
                0.05,
                0.0,
                """\
Aperiodic (cell.periodic = false): YADE's checkLubrication.py in these units. Sphere 1 settles
under gravity (0, -0.002, 0) straight down onto sphere 0, which is fixed (blockedDOFs 'xyzXYZ'),
from a bare gap of 0.05 a. Smooth spheres (eps = 0): no asperity contact ever; lubrication alone
slows the approach, the gap closing as ~exp(-8/9 t/tau_c), tau_c = eta/(a rho g) = 100.""",
            ),
        )
    )

    def open_cluster():
        name = "open24_cluster"
        rng = rng_for(name)
        n = 24
        radii = draw_radii(rng, n)
        pos = []
        while len(pos) < n:
            x = rng.uniform(0.0, 9.0, 3)
            k = len(pos)
            if all(np.linalg.norm(x - p) - radii[k] - radii[i] >= 0.15 for i, p in enumerate(pos)):
                pos.append(x)
        pos = np.array(pos)
        centre = pos.mean(axis=0)
        vel = np.zeros((n, 6))
        # A slow expansion from the centre with random motion and spin on top: pairs both
        # close (lubrication, a few asperity contacts) and part beyond MaxDist a (ended).
        vel[:, :3] = 0.006 * (pos - centre) + rng.normal(0.0, 0.04, (n, 3))
        vel[:, 3:] = rng.normal(0.0, 0.02, (n, 3))
        r_min = float(np.min(radii))
        return (
            {
                "name": name,
                "periodic": False,
                "about": """\
Aperiodic (cell.periodic = false): a loose cluster of 24 polydisperse spheres in free space, no
gravity, with random initial velocities (sd 0.04) and spins (sd 0.02) on a slow expansion from its
centre. Pairs form (within detection factor 1.5) and end (gap > MaxDist a = 1 with u > 0.99 un)
through the run, a few close to asperity contact; the spheres drift apart, and the bounding box
that utils.porosity() divides by grows with them. No image and no wrapping: every cellDist is 0.""",
                "density": 5.0,
                "law": law(1.5, 1.0),
                "dt": round_down(DT_FACTOR * t_rot(r_min, 5.0)),
                "steps": 2000,
                "trajectory_every": 50,
                "interactions_until": 2000,
            },
            pos,
            radii,
            vel,
        )

    out.append(("open24_cluster", open_cluster))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "reference", "small"))
    ap.add_argument("names", nargs="*")
    a = ap.parse_args()
    known = [name for name, _ in scenes()]
    for name in a.names:
        if name not in known:
            ap.error(f"unknown scene {name!r}; known: {', '.join(known)}")
    for name, build in scenes():
        if a.names and name not in a.names:
            continue
        sc, pos, radii, vel = build()
        writer = write_scene if sc.get("periodic", True) else write_open_scene
        info = writer(a.out, sc, pos, radii, vel)
        print(f"{info['name']:28s} N={info['n']:4d} phi={info['phi']:.4f} dt={info['dt']:.4g} steps={info['steps']} min_gap={info['min_gap']:.3e}")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
