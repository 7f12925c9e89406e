# rheodem — does Ig2_Sphere_Sphere_ScGeom6D change Law2_ScGeom_ImplicitLubricationPhys's numbers?
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Usage (Debian's yade 2023.02a, through ci/yade_guard.py):
#   yade -n -x ci/scgeom6d_identity.py SCENE.toml STEPS
#
# Builds the scene (docs/scene-format.md: its cell, material, law and particles) twice, once with
# Ig2_Sphere_Sphere_ScGeom and once with Ig2_Sphere_Sphere_ScGeom6D, every other engine as
# yade_scripts/run.py sets them, runs STEPS steps of each and compares, after every step, every
# body's position, velocity and spin, the forces and torques, and the four stress tensors of
# getTotalStresses bit for bit. Prints one line; exit 0 when identical, 1 at the first difference.
import math
import os
import sys
import tomllib

scene_path, steps = sys.argv[1], int(sys.argv[2])
with open(scene_path, "rb") as f:
    S = tomllib.load(f)
C, M, L, R = S["cell"], S.get("material", {}), S.get("law", {}), S["run"]
rows = []
with open(os.path.join(os.path.dirname(scene_path), S["particles"]["file"])) as f:
    header = f.readline().strip().split(",")
    for line in f:
        rows.append(dict(zip(header, line.strip().split(","))))


def build(ig2_class):
    O.reset()
    mat = FrictMat(
        young=M.get("young", 1e9), poisson=M.get("poisson", 0.25), density=M.get("density", 1000.0), frictionAngle=M.get("friction_angle", 0.5)
    )
    O.materials.append(mat)
    for r in rows:
        b = sphere((float(r["x"]), float(r["y"]), float(r["z"])), float(r["radius"]), material=mat)
        O.bodies.append(b)
        if "vx" in r:
            b.state.vel = Vector3(float(r["vx"]), float(r["vy"]), float(r["vz"]))
            b.state.angVel = Vector3(float(r["wx"]), float(r["wy"]), float(r["wz"]))
        if r.get("blocked"):
            b.state.blockedDOFs = r["blocked"]
    O.periodic = True
    O.cell.hSize = Matrix3(*[x for row in C["h"] for x in row])
    O.cell.homoDeform = C.get("homo_deform", 2)
    O.cell.flipFlippable = C.get("flip", False)
    O.cell.velGrad = Matrix3(*[x for row in C.get("vel_grad", [[0] * 3] * 3) for x in row])
    f = L.get("detection_factor", 1.0)
    law = Law2_ScGeom_ImplicitLubricationPhys(
        resolution=L.get("resolution", 0),
        theta=L.get("theta", 0.55),
        maxSubSteps=L.get("max_sub_steps", 4),
        SolutionTol=L.get("solution_tol", 1e-8),
        MaxIter=L.get("max_iter", 30),
        MaxDist=L.get("max_dist", 2.0),
        activateTangencialLubrication=L.get("tangential", True),
        activateTwistLubrication=L.get("twist", True),
        activateRollLubrication=L.get("roll", True),
    )
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=f)]),
        InteractionLoop(
            [ig2_class(interactionDetectionFactor=f)],
            [Ip2_FrictMat_FrictMat_LubricationPhys(eta=L.get("eta", 1.0), eps=L.get("eps", 1e-3), keps=L.get("keps", 1.0))],
            [law],
        ),
        NewtonIntegrator(damping=0.0, gravity=tuple(R.get("gravity", [0.0, 0.0, 0.0]))),
    ]
    O.dt = R["dt"] if "dt" in R else R["timestepper"]["first_dt"]


def snapshot():
    out = []
    for b in O.bodies:
        st = b.state
        out += list(st.pos) + list(st.vel) + list(st.angVel) + list(O.forces.f(b.id)) + list(O.forces.t(b.id))
    for m in Law2_ScGeom_ImplicitLubricationPhys.getTotalStresses()[:4]:
        out += [m[i, j] for i in range(3) for j in range(3)]
    out.append(sum(1 for i in O.interactions if i.isReal))
    return out


if "timestepper" in R:
    print("scgeom6d_identity: run the comparison at a fixed dt (the scene's first_dt is used)")
history = {}
for cls in (Ig2_Sphere_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom6D):
    build(cls)
    h = []
    for k in range(steps):
        O.run(1, True)
        h.append(snapshot())
    history[cls.__name__] = h
a, b = history["Ig2_Sphere_Sphere_ScGeom"], history["Ig2_Sphere_Sphere_ScGeom6D"]
for k in range(steps):
    if a[k] != b[k]:
        i = next(j for j in range(len(a[k])) if a[k][j] != b[k][j] and not (math.isnan(a[k][j]) and math.isnan(b[k][j])))
        print(f"scgeom6d_identity: DIFFERENT at step {k}, value {i}: {a[k][i]!r} vs {b[k][i]!r}")
        sys.stdout.flush()
        os._exit(1)
print(f"scgeom6d_identity: identical bit for bit over {steps} steps of {len(rows)} spheres ({scene_path})")
sys.stdout.flush()
os._exit(0)
