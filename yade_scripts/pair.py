# rheodem — YADE side of the pair harness.
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Usage (Debian's yade 2023.02a):  yade -n -x yade_scripts/pair.py CASE.toml OUT.csv
#
# Reads the same pair case file as `rheodem pair CASE.toml --out OUT.csv` and writes the same
# columns: one row per step, recorded after that step's force computation.
#
# The motion is prescribed: at the start of every step (a PyRunner placed before ForceResetter)
# both spheres are given the position and the (angular) velocity of the motion segment that holds
# the step; positions advance as pos[k+1] = pos[k] + dt * vel[k], computed here in double
# precision exactly as rheodem computes them.  Both bodies have blockedDOFs = 'xyzXYZ', so the
# NewtonIntegrator moves nothing that is not overwritten at the next step; it is kept in the
# engine list because it is where YADE applies a new Cell.velGrad (after step 0's forces).
import math
import sys
import tomllib

if len(sys.argv) != 3:
    sys.stderr.write("usage: yade -n -x pair.py CASE.toml OUT.csv\n")
    sys.exit(2)
case_path, out_path = sys.argv[1], sys.argv[2]
with open(case_path, "rb") as f:
    case = tomllib.load(f)

# Defaults are YADE's own (see rheodem's src/config/pair_case.rs, which validates the file).
c = case["case"]
dt = float(c["dt"])
steps = int(c["steps"])
detection = float(c.get("detection_factor", 1.0))
law = case.get("law", {})
spheres = case["sphere"]
motion = case["motion"]
cell = case.get("cell")

O.reset()
bodies = []
for s in spheres:
    mat = FrictMat(
        young=float(s.get("young", 1e9)),
        poisson=float(s.get("poisson", 0.25)),
        density=float(s.get("density", 1000.0)),
        frictionAngle=float(s.get("friction_angle", 0.5)),
    )
    O.materials.append(mat)
    b = sphere(tuple(float(x) for x in s["position"]), float(s["radius"]), material=mat, fixed=False)
    b.state.blockedDOFs = "xyzXYZ"
    bodies.append(O.bodies.append(b))

if cell is not None:
    O.periodic = True
    h = cell["h"]
    O.cell.hSize = Matrix3(*[float(h[i][j]) for i in range(3) for j in range(3)])
    vg = cell.get("vel_grad", [[0.0] * 3] * 3)
    O.cell.velGrad = Matrix3(*[float(vg[i][j]) for i in range(3) for j in range(3)])

lubrication_law = Law2_ScGeom_ImplicitLubricationPhys(
    resolution=int(law.get("resolution", 0)),
    theta=float(law.get("theta", 0.55)),
    maxSubSteps=int(law.get("max_sub_steps", 4)),
    SolutionTol=float(law.get("solution_tol", 1e-8)),
    MaxIter=int(law.get("max_iter", 30)),
    MaxDist=float(law.get("max_dist", 2.0)),
    activateTangencialLubrication=bool(law.get("tangential", True)),
    activateTwistLubrication=bool(law.get("twist", True)),
    activateRollLubrication=bool(law.get("roll", True)),
)

# Segment table: the velocity of step k is the one of the segment that contains k.
segment_of_step = []
for seg in motion:
    for _ in range(int(seg["steps"])):
        segment_of_step.append(seg)
zero = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
positions = [[float(x) for x in s["position"]] for s in spheres]


def impose():
    k = O.iter
    seg = segment_of_step[min(k, steps - 1)]
    vel = seg.get("velocity", zero)
    ang = seg.get("angular_velocity", zero)
    if k > 0:
        prev = segment_of_step[k - 1].get("velocity", zero)
        for i in range(2):
            for d in range(3):
                positions[i][d] = positions[i][d] + dt * float(prev[i][d])
    for i, bid in enumerate(bodies):
        st = O.bodies[bid].state
        st.pos = Vector3(*positions[i])
        st.vel = Vector3(*[float(x) for x in vel[i]])
        st.angVel = Vector3(*[float(x) for x in ang[i]])


VECTORS = [
    "normal_force",
    "normal_contact_force",
    "normal_lubrication_force",
    "shear_force",
    "shear_contact_force",
    "shear_lubrication_force",
    "torque1",
    "torque2",
]
header = ["step", "time", "u", "ue", "contact", "slip"] + [f"{v}_{a}" for v in VECTORS for a in "xyz"]
out = open(out_path, "w")
out.write(",".join(header) + "\n")


def vec(v):
    return [repr(float(v[0])), repr(float(v[1])), repr(float(v[2]))]


def record():
    k = O.iter
    i = O.interactions[bodies[0], bodies[1]] if O.interactions.has(bodies[0], bodies[1]) else None
    row = [str(k), repr(float(O.time))]
    if i is not None and i.isReal:
        p = i.phys
        row += [repr(float(p.u)), repr(float(p.ue)), str(int(p.contact)), str(int(p.slip))]
        row += vec(p.normalForce) + vec(p.normalContactForce) + vec(p.normalLubricationForce)
        row += vec(p.shearForce) + vec(p.shearContactForce) + vec(p.shearLubricationForce)
    else:
        row += ["nan", "nan", "0", "0"] + ["0.0"] * 18
    row += vec(O.forces.t(bodies[0])) + vec(O.forces.t(bodies[1]))
    out.write(",".join(row) + "\n")


O.engines = [
    PyRunner(command="impose()", iterPeriod=1, initRun=True),
    ForceResetter(),
    # verletDist=0: the collider runs every step, so detection depends on the current distance only.
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=detection)], verletDist=0),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=detection)],
        [
            Ip2_FrictMat_FrictMat_LubricationPhys(
                eta=float(law.get("eta", 1.0)), eps=float(law.get("eps", 0.001)), keps=float(law.get("keps", 1.0))
            )
        ],
        [lubrication_law],
    ),
    NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
    PyRunner(command="record()", iterPeriod=1, initRun=True),
]
O.dt = dt
O.run(steps, True)
out.close()
sys.stdout.write(f"yade pair: {steps} steps written to {out_path} (Yade {version})\n")
