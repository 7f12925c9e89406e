# rheodem — the reading half of yade_scripts/export.py: YADE's O -> a rheodem scene.
# SPDX-License-Identifier: GPL-2.0-or-later
#
# export(O, ...) checks what the scene holds against what rheodem can run, then writes
# scene.toml, particles.csv, pyrunners.txt and notes.txt, or refuses (stderr, one line per item,
# returns 2). Imported by export.py inside YADE (it needs yade.wrapper).
import math
import os

import scene_keys as K
import yade.wrapper as W

# The engines a rheodem scene is made of, in this order (docs/scene-format.md).
CORE = ["ForceResetter", "InsertionSortCollider", "InteractionLoop", "NewtonIntegrator"]
IG2 = ("Ig2_Sphere_Sphere_ScGeom", "Ig2_Sphere_Sphere_ScGeom6D")
# Engines that only write files: not carried, named in the notes.
OUTPUT_ONLY = {
    "VTKRecorder": "rheodem writes VTK files with [run] vtk_every = N (every N steps; spheres,"
    " interactions, cell); set it by hand",
    "PDFEngine": "no rheodem equivalent (it writes interaction-direction histograms); compute them from"
    " trajectory.csv",
}
# Engines rheodem has an equivalent for, though not one the export can write.
EQUIVALENT = {
    "PeriTriaxController": "rheodem's protocol (rheodem prepare) compresses with its own rule",
    "TriaxialStressController": "none for walls; a periodic compression is [cell] vel_grad or rheodem prepare",
    "Law2_ScGeom_FrictPhys_CundallStrack": "none: rheodem runs only the lubrication law",
}


def _cls(x):
    return type(x).__name__


def _f(x):
    return repr(float(x))


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        r = repr(v)
        return r if ("e" in r or "." in r or "inf" in r or "nan" in r) else r + ".0"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(v)


def _rows(m):
    return [[float(m[i, j]) for j in range(3)] for i in range(3)]


def _matmul_vec(m, v):
    return [m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2] for i in range(3)]


def _spin(m):
    # NewtonIntegrator's dSpin of a velocity gradient: the axial vector of its skew part.
    r = [[0.5 * (m[i][j] - m[j][i]) for j in range(3)] for i in range(3)]
    return [-r[1][2], r[0][2], -r[0][1]]


def _ids(ids):
    ids = sorted(ids)
    shown = ", ".join(str(i) for i in ids[:8])
    return f"body {shown}" if len(ids) == 1 else f"bodies {shown}{', …' if len(ids) > 8 else ''} ({len(ids)})"


class Export:
    def __init__(self):
        self.refused = []  # one line each: what cannot be ported
        self.notes = []  # read and not carried: harmless, or for the user to redo
        self.pyrunners = []
        self.verlet_dist = None  # (value, YADE's default) of InsertionSortCollider.verletDist

    def refuse(self, msg):
        self.refused.append(msg)

    def note(self, msg):
        self.notes.append(msg)


def _functors(dispatcher):
    return list(dispatcher.functors) if dispatcher is not None else []


def _default(cls_name, attr):
    return getattr(getattr(W, cls_name)(), attr)


def _read_engines(O, ex):
    """The core engines (dict by class name), GSTS or None; PyRunners and notes recorded."""
    found = {}
    order = []
    stepper = None
    for pos, e in enumerate(O.engines):
        name = _cls(e)
        label = f" (label {e.label!r})" if getattr(e, "label", "") else ""
        if getattr(e, "dead", False):
            ex.note(f"engine {pos} {name}{label} is dead (never runs): left out")
            continue
        if name in CORE:
            if name in found:
                ex.refuse(f"engine {pos} {name}{label}: a second {name}; a rheodem scene has one")
                continue
            found[name] = e
            order.append(name)
        elif name == "GlobalStiffnessTimeStepper":
            if stepper is not None:
                ex.refuse(f"engine {pos} {name}{label}: a second time stepper")
                continue
            stepper = e
            order.append(name)
        elif name == "PyRunner":
            periods = []
            for attr in ["iterPeriod", "virtPeriod", "realPeriod"]:
                v = getattr(e, attr)
                if v:
                    periods.append(f"{attr}={v!r}")
            extra = []
            if e.initRun:
                extra.append("initRun=True")
            if e.nDo >= 0:
                extra.append(f"nDo={e.nDo}")
            ex.pyrunners.append(
                f"engine {pos} PyRunner{label}: command={e.command!r} {' '.join(periods) or '(no period: never runs)'}"
                + (" " + " ".join(extra) if extra else "")
                + " -> re-express as a callback"
            )
        elif name in OUTPUT_ONLY:
            ex.note(f"engine {pos} {name}{label}: output only, not carried; {OUTPUT_ONLY[name]}")
        else:
            hint = EQUIVALENT.get(name, "no rheodem equivalent")
            ex.refuse(f"engine {pos} {name}{label}: unknown to the export; {hint}")
    for name in CORE:
        if name not in found:
            ex.refuse(f"no {name} in O.engines: a rheodem scene runs {', '.join(CORE)} in that order")
    core_order = [n for n in order if n in CORE]
    if core_order == [n for n in CORE if n in found] and stepper is not None and "NewtonIntegrator" in found:
        if order.index("GlobalStiffnessTimeStepper") < order.index("NewtonIntegrator"):
            ex.refuse("GlobalStiffnessTimeStepper runs before the NewtonIntegrator: rheodem's runs after it")
    elif core_order != [n for n in CORE if n in found]:
        ex.refuse(f"engines in the order {', '.join(core_order)}: a rheodem scene runs {', '.join(CORE)} in that order")
    return found, stepper


def _read_collider(col, ex):
    bo1 = [f for f in _functors(col.boundDispatcher)]
    enlarge = None
    for f in bo1:
        if _cls(f) == "Bo1_Sphere_Aabb":
            if enlarge is not None:
                ex.refuse("InsertionSortCollider: two Bo1_Sphere_Aabb")
            enlarge = f.aabbEnlargeFactor if f.aabbEnlargeFactor > 0 else 1.0
        else:
            ex.refuse(f"InsertionSortCollider: bound functor {_cls(f)}: rheodem has spheres only (Bo1_Sphere_Aabb)")
    if enlarge is None and not bo1:
        ex.refuse("InsertionSortCollider without a Bo1_Sphere_Aabb")
    default = W.InsertionSortCollider()
    # rheodem's sum_order = "yade" sums in the order of YADE's interaction container by
    # emulating this collider with its default settings but verletDist (carried).
    for attr in ("targetInterv", "minSweepDistFactor", "updatingDispFactor", "overlapTolerance", "sortAxis", "sortThenCollide", "smartInsertErase"):
        v, d = getattr(col, attr), getattr(default, attr)
        if v != d:
            ex.note(
                f"InsertionSortCollider.{attr} = {v!r} (YADE's default {d!r}) not carried: rheodem emulates the collider"
                " with the default, so its force sums may come in another order than YADE's (round-off only)"
            )
    if col.allowBiggerThanPeriod:
        ex.note("InsertionSortCollider.allowBiggerThanPeriod = True not carried: rheodem checks the cell size itself")
    ex.verlet_dist = (float(col.verletDist), float(default.verletDist))
    return enlarge


def _read_masks(O, col, ex):
    """YADE pairs two bodies only when their groupMasks share a bit and not both have a bit of
    the collider's avoidSelfInteractionMask; rheodem pairs every two spheres."""
    avoid = col.avoidSelfInteractionMask if col is not None else 0
    count = {}
    for b in O.bodies:
        if b is not None:
            count[b.groupMask] = count.get(b.groupMask, 0) + 1
    masks = sorted(count)
    for i, m1 in enumerate(masks):
        for m2 in masks[i:]:
            if m1 == m2 and count[m1] < 2:
                continue
            if (m1 & m2) == 0 or ((m1 & avoid) and (m2 & avoid)):
                who = f"two bodies with groupMask {m1} ({count[m1]} bodies)" if m1 == m2 else f"bodies with groupMask {m1} and {m2}"
                ex.refuse(
                    f"{who} never interact in YADE"
                    f" (InsertionSortCollider.avoidSelfInteractionMask = {avoid}): rheodem pairs every two spheres"
                )


def _read_loop(il, ex):
    ig2, ip2, law = None, None, None
    for f in _functors(il.geomDispatcher):
        n = _cls(f)
        if n in IG2 and ig2 is None:
            ig2 = f
        else:
            ex.refuse(f"InteractionLoop: geometry functor {n}: rheodem has sphere-sphere ScGeom only (Ig2_Sphere_Sphere_ScGeom)")
    for f in _functors(il.physDispatcher):
        n = _cls(f)
        if n == "Ip2_FrictMat_FrictMat_LubricationPhys" and ip2 is None:
            ip2 = f
        else:
            hint = " (rheodem's Ip2 is Ip2_FrictMat_FrictMat_LubricationPhys)"
            ex.refuse(f"InteractionLoop: physics functor {n}: not supported{hint}")
    for f in _functors(il.lawDispatcher):
        n = _cls(f)
        if n == "Law2_ScGeom_ImplicitLubricationPhys" and law is None:
            law = f
        else:
            hint = " (rheodem's law is Law2_ScGeom_ImplicitLubricationPhys)"
            ex.refuse(f"InteractionLoop: law functor {n}: not supported{hint}")
    # "without" only for an empty slot: a refused functor in its place is already one line.
    for what, x, disp in [
        ("geometry functor Ig2_Sphere_Sphere_ScGeom", ig2, il.geomDispatcher),
        ("physics functor Ip2_FrictMat_FrictMat_LubricationPhys", ip2, il.physDispatcher),
        ("law functor Law2_ScGeom_ImplicitLubricationPhys", law, il.lawDispatcher),
    ]:
        if x is None and not _functors(disp):
            ex.refuse(f"InteractionLoop without a {what}")
    if getattr(il, "loopOnSortedInteractions", False):
        ex.refuse("InteractionLoop.loopOnSortedInteractions = True: rheodem loops in YADE's default order")
    if ig2 is not None:
        if not ig2.avoidGranularRatcheting:
            ex.refuse(f"{_cls(ig2)}.avoidGranularRatcheting = False: rheodem computes the shear increment as YADE's default (True)")
        if _cls(ig2) == "Ig2_Sphere_Sphere_ScGeom6D":
            ex.note(
                "Ig2_Sphere_Sphere_ScGeom6D exported as Ig2_Sphere_Sphere_ScGeom: the extra twist and bending it"
                " computes are not read by Law2_ScGeom_ImplicitLubricationPhys (measured identical on YADE, bit for bit)"
            )
    return ig2, ip2, law


def _read_materials(O, ex):
    used = {}
    for b in O.bodies:
        if b is None or b.material is None:
            continue
        used.setdefault(b.material.id if b.material.id >= 0 else id(b.material), (b.material, []))[1].append(b.id)
    if not used:
        ex.refuse("no body has a material")
        return None
    params = {}
    refused = len(ex.refused)
    for key, (m, ids) in used.items():
        if not isinstance(m, W.FrictMat):
            ex.refuse(f"material {_cls(m)} (id {m.id}) of {_ids(ids)}: Ip2_FrictMat_FrictMat_LubricationPhys needs a FrictMat")
            continue
        if _cls(m) != "FrictMat":
            ex.note(
                f"material {m.id} is a {_cls(m)}: exported as the FrictMat it derives from (the Ip2 reads young,"
                " poisson and frictionAngle; density makes the masses); its other attributes are unused by this law"
            )
        params[key] = tuple(float(getattr(m, a)) for _, a in K.MATERIAL_ATTRS)
    if len(ex.refused) > refused:
        return None
    distinct = sorted(set(params.values()))
    names = [k for k, _ in K.MATERIAL_ATTRS]
    if len(distinct) == 1:
        # One FrictMat for every sphere (however many Material objects carry it): [material].
        return {"single": dict(zip(names, distinct[0]))}
    # Several: [[materials]], each with its Material.id (a material not in O.materials, id -1,
    # gets the next free id), and the particle file's material column.
    shared = sorted(k for k in params if used[k][0].id >= 0)
    free = max(shared, default=-1) + 1
    ids = {}
    for key in shared + [k for k in params if used[k][0].id < 0]:
        if key in shared:
            ids[key] = key
        else:
            ids[key] = free
            ex.note(f"a material of {_ids(used[key][1])} is not in O.materials (id -1): exported as [[materials]] id {free}")
            free += 1
    materials = sorted((ids[k], dict(zip(names, params[k]))) for k in params)
    of_body = {bid: ids[k] for k, (_, bids) in used.items() for bid in bids}
    ex.note(f"{len(materials)} materials with different parameters: [[materials]] ids {[i for i, _ in materials]} and a material column")
    return {"several": materials, "of_body": of_body}


def _read_bodies(O, ex, material, prev_vel_grad):
    rows = []
    bad_shape, clumps, bad_mass, holes = {}, [], [], []
    expect = 0
    for b in O.bodies:
        if b is None:
            continue
        if b.id != expect:
            holes.append(b.id)
        expect = b.id + 1
        if b.isClump or b.isClumpMember:
            clumps.append(b.id)
            continue
        if not isinstance(b.shape, W.Sphere):
            bad_shape.setdefault(_cls(b.shape), []).append(b.id)
            continue
        st = b.state
        r = float(b.shape.radius)
        if material is not None:
            # utils.sphere's mass and inertia, the rule rheodem applies to each sphere's material's density.
            if "single" in material:
                density = material["single"]["density"]
            else:
                density = dict(material["several"])[material["of_body"][b.id]]["density"]
            v = (4.0 / 3.0) * math.pi * r**3
            mass = v * density
            inertia = (2.0 / 5.0) * v * r**2 * density
            if st.mass != mass or any(st.inertia[k] != inertia for k in range(3)):
                bad_mass.append(b.id)
        pos = [float(st.pos[k]) for k in range(3)]
        vel = [float(st.vel[k]) for k in range(3)]
        ang = [float(st.angVel[k]) for k in range(3)]
        if prev_vel_grad is not None:
            # A scene's step 0 adds vel_grad . x (and its spin) to every body, YADE's step N only
            # (velGrad - prevVelGrad) . x: carry the velocity less the part step 0 adds again.
            lv = _matmul_vec(prev_vel_grad, pos)
            sp = _spin(prev_vel_grad)
            vel = [vel[k] - lv[k] for k in range(3)]
            ang = [ang[k] - sp[k] for k in range(3)]
        rows.append((b.id, pos, r, vel, ang, st.blockedDOFs))
    for shape, ids in sorted(bad_shape.items()):
        hint = " (walls: rheodem's cell is periodic, or aperiodic without walls)" if shape in ("Box", "Facet", "Wall") else ""
        ex.refuse(f"shape {shape} on {_ids(ids)}: rheodem has spheres only{hint}")
    if clumps:
        ex.refuse(f"clumps on {_ids(clumps)}: rheodem has single spheres only")
    if bad_mass:
        ex.refuse(
            f"state.mass or state.inertia of {_ids(bad_mass)} differ from utils.sphere's for the material's density:"
            " rheodem derives both from each sphere's material's density"
        )
    if holes:
        ex.refuse(f"body ids are not 0, 1, 2, … (erased bodies before {_ids(holes)}): rheodem's ids are the rows of its particle file")
    if not rows and not bad_shape and not clumps:
        ex.refuse("no bodies")
    return rows


def export(O, source, out_dir, at_iter=None, steps=None, trajectory_every=None, run_calls=(), version="?"):
    ex = Export()
    engines, stepper = _read_engines(O, ex)
    enlarge = _read_collider(engines["InsertionSortCollider"], ex) if "InsertionSortCollider" in engines else None
    _read_masks(O, engines.get("InsertionSortCollider"), ex)
    ig2, ip2, law = _read_loop(engines["InteractionLoop"], ex) if "InteractionLoop" in engines else (None, None, None)
    if enlarge is not None and ig2 is not None and enlarge != ig2.interactionDetectionFactor:
        ex.refuse(
            f"Bo1_Sphere_Aabb.aabbEnlargeFactor = {enlarge!r} and {_cls(ig2)}.interactionDetectionFactor ="
            f" {ig2.interactionDetectionFactor!r} differ: rheodem's [law] detection_factor is both"
        )
    newton = engines.get("NewtonIntegrator")
    if newton is not None:
        if newton.damping != 0:
            default = " (YADE's default: write NewtonIntegrator(damping=0))" if newton.damping == _default("NewtonIntegrator", "damping") else ""
            ex.refuse(f"NewtonIntegrator.damping = {newton.damping!r}{default}: rheodem has no numerical damping (damping = 0 only)")
    material = _read_materials(O, ex)
    prev = None
    if O.periodic and newton is not None:
        pv = _rows(newton.prevVelGrad)
        if any(x != 0.0 for r in pv for x in r):
            prev = pv
            if O.cell.homoDeform != 2:
                ex.refuse(
                    f"Cell.homoDeform = {O.cell.homoDeform} after the run started with a velocity gradient: the export"
                    " carries velocities for homoDeform = 2 only"
                )
    rows = _read_bodies(O, ex, material, prev)
    if stepper is not None:
        if stepper.densityScaling:
            ex.refuse("GlobalStiffnessTimeStepper.densityScaling = True: rheodem has no density scaling")
        if not stepper.active:
            ex.note("GlobalStiffnessTimeStepper.active = False: the run has the fixed dt O.dt")
            stepper = None
    if ip2 is not None and not ip2.eps >= 0:
        ex.refuse(f"Ip2_FrictMat_FrictMat_LubricationPhys.eps = {ip2.eps!r}: a roughness must be >= 0")
    if ex.refused:
        import sys

        for line in ex.refused:
            sys.stderr.write(f"export.py: cannot port: {line}\n")
        sys.stderr.write(f"export.py: {len(ex.refused)} item(s) cannot be ported; nothing written to {out_dir}\n")
        return 2

    # ---- what is not carried (interaction history, time stepper state)
    n_real = sum(1 for i in O.interactions if i.isReal)
    if n_real:
        ex.note(
            f"{n_real} real interactions not carried (their u, ue, shear force and contact history): rheodem creates"
            " them afresh from the positions at step 0"
        )
    if at_iter:
        ex.note(
            f"exported at iteration {O.iter}, time {O.time!r}: the scene starts at step 0, time 0 (O.iter and O.time"
            " are not carried; Cell.trsf restarts at the identity)"
        )
        if prev is not None:
            ex.note(
                "velocities carried as v - prevVelGrad . x (spins less its spin), since the scene's step 0 adds"
                " vel_grad . x again; step 0's convective term prevVelGrad . v is then zero, where YADE's step"
                f" {O.iter} has it"
            )
        if stepper is not None:
            ex.note(
                "the time stepper restarts: its update phase (every timeStepUpdateInterval steps from step 0),"
                " its 5 % growth limit (previousDt) and its first dt (O.dt at the export, kept as first_dt)"
            )
    if run_calls:
        counts = {}
        for n in run_calls:
            counts[n] = counts.get(n, 0) + 1
        what = ", ".join(f"{c} x O.run({n if n >= 0 else ''})" for n, c in counts.items())
        ex.note(f"O.run calls neutralised ({what}): the export is the state where the script's run would start")
    positive = [n for n in run_calls if n > 0]
    if steps is None:
        if positive:
            steps = positive[0]
        else:
            steps = 1000
            ex.note("[run] steps = 1000: the script gave no O.run(n); set it (or export with --steps N)")

    os.makedirs(out_dir, exist_ok=True)
    lines = [
        f"# Exported by yade_scripts/export.py from {os.path.basename(source)} (Yade {version})"
        + (f" at iteration {at_iter}" if at_iter is not None else " where its run starts")
        + ".",
        "# Every key is written with the value read from the YADE objects; '# YADE default' marks those the",
        "# script left at YADE's default. docs/porting-from-yade.md says what was and was not carried.",
        "",
        "[cell]",
    ]

    def kv(key, value, default=None):
        tail = "  # YADE default" if default is not None and value == default else ""
        lines.append(f"{key} = {_toml_value(value)}{tail}")

    if O.periodic:
        c = O.cell
        kv("h", _rows(c.hSize))
        # An assigned velGrad waits in nextVelGrad for the next NewtonIntegrator (YADE defers it).
        kv("vel_grad", _rows(c.nextVelGrad if c.velGradChanged else c.velGrad), [[0.0] * 3 for _ in range(3)])
        kv("homo_deform", int(c.homoDeform), 2)
        kv("flip", bool(c.flipFlippable), False)
    else:
        lines.append("periodic = false  # O.periodic = False")
    mdefault = W.FrictMat()
    if "single" in material:
        lines += ["", "[material]"]
        for key, attr in K.MATERIAL_ATTRS:
            kv(key, float(material["single"][key]), float(getattr(mdefault, attr)))
    else:
        for mid, m in material["several"]:
            lines += ["", "[[materials]]", f"id = {mid}"]
            for key, attr in K.MATERIAL_ATTRS:
                kv(key, float(m[key]), float(getattr(mdefault, attr)))
    lines += ["", "[law]"]
    objs = {"Ig2": ig2, "Ip2": ip2, "Law2": law}
    defaults = {"Ig2": W.Ig2_Sphere_Sphere_ScGeom(), "Ip2": W.Ip2_FrictMat_FrictMat_LubricationPhys(), "Law2": W.Law2_ScGeom_ImplicitLubricationPhys()}
    for key, who, attr in K.LAW_ATTRS:
        v, d = getattr(objs[who], attr), getattr(defaults[who], attr)
        if isinstance(d, bool):
            v = bool(v)
        elif isinstance(d, int):
            v = int(v)
        else:
            v, d = float(v), float(d)
        kv(key, v, d)
    lines += ["", "[particles]", 'file = "particles.csv"', "", "[run]"]
    kv("steps", int(steps))
    if trajectory_every:
        kv("trajectory_every", int(trajectory_every))
    g = [float(newton.gravity[k]) for k in range(3)]
    kv("gravity", g, [0.0, 0.0, 0.0])
    # Sum forces, stiffnesses and stresses in the order of YADE's interaction container,
    # which rheodem tracks by emulating the collider (with its verletDist): YADE bit for bit.
    kv("sum_order", "yade")
    if ex.verlet_dist is not None:
        kv("verlet_dist", *ex.verlet_dist)
    if O.numThreads > 1:
        ex.note(
            f"YADE ran on {O.numThreads} threads, whose force sums come in another order (per-thread containers);"
            " rheodem's sum_order = \"yade\" follows YADE's one-thread order"
        )
    if stepper is None:
        kv("dt", float(O.dt))
    else:
        lines += ["", "[run.timestepper]"]
        dflt = W.GlobalStiffnessTimeStepper()
        for key, attr in K.TIMESTEPPER_ATTRS:
            v, d = getattr(stepper, attr), getattr(dflt, attr)
            if attr in ("defaultDt", "maxDt"):
                # YADE's "unset" values (defaultDt < 0: safety * PWaveTimeStep; maxDt = max double)
                # are rheodem's absent keys.
                if (attr == "defaultDt" and v < 0) or (attr == "maxDt" and v == d):
                    lines.append(f"# {key}: YADE default ({attr} = {d!r}), the key's absence in rheodem")
                    continue
                v = float(v)
            elif isinstance(d, bool):
                v = bool(v)
            elif attr == "timeStepUpdateInterval":
                v, d = int(v), int(d)
            else:
                v, d = float(v), float(d)
            kv(key, v, d)
        kv("first_dt", float(O.dt))
    with open(os.path.join(out_dir, "scene.toml"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    with open(os.path.join(out_dir, "particles.csv"), "w") as fh:
        several = "several" in material
        fh.write(",".join(K.BASE_COLUMNS + K.VEL_COLUMNS + [K.BLOCKED_COLUMN] + ([K.MATERIAL_COLUMN] if several else [])) + "\n")
        for k, (bid, pos, r, vel, ang, blocked) in enumerate(rows):
            mat = [str(material["of_body"][bid])] if several else []
            fh.write(",".join([str(k)] + [_f(x) for x in pos] + [_f(r)] + [_f(x) for x in vel + ang] + [blocked] + mat) + "\n")
    with open(os.path.join(out_dir, "pyrunners.txt"), "w") as fh:
        fh.write("".join(p + "\n" for p in ex.pyrunners))
    with open(os.path.join(out_dir, "notes.txt"), "w") as fh:
        fh.write("".join(n + "\n" for n in ex.notes))
    for p in ex.pyrunners:
        print(f"export.py: pyrunner: {p}")
    for n in ex.notes:
        print(f"export.py: note: {n}")
    print(f"export.py: {len(rows)} spheres written to {os.path.join(out_dir, 'scene.toml')} and particles.csv")
    return 0
