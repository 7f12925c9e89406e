# rheodem — probe of YADE's NewtonIntegrator arithmetic (gravity, blockedDOFs, fixed bodies).
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Usage (Debian's yade 2023.02a):  yade -n -x yade_scripts/newton_probe.py OUT.csv
# (run it through ci/yade_guard.py, as every YADE run here).
#
# Spheres that never touch (one per 10 a of a 100 a periodic cell, no interaction) with every
# kind of blockedDOFs, each pushed by a constant force and torque of its own (a PyRunner before
# the NewtonIntegrator adds them), under gravity, in a cell whose velocity gradient L1 (set
# before step 0) is replaced by L2 before step 1. One row per body: its state after step 0 (the
# input of step 1), the force and torque of step 1, mass and inertia, and its state after
# step 1. Step 1 then has every term of the velocity update at once: force, gravity, the
# convective term L1 v, the homothetic velocity (L2 - L1) x and spin. The entries of L and dt
# are large (|L dt| ~ 0.3) so that a different order of the operations changes the bits.
# tests/newton_probe.rs replays each row through rheodem's integrator, bit for bit.
import random
import sys

out_path = sys.argv[1]
random.seed(20240611)
O.reset()
O.periodic = True
O.cell.hSize = Matrix3(100, 0, 0, 0, 100, 0, 0, 0, 100)
O.cell.homoDeform = 2


def rand_matrix():
    return [[random.uniform(-0.5, 0.5) for j in range(3)] for i in range(3)]


L1, L2 = rand_matrix(), rand_matrix()
gravity = (random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1))
O.cell.velGrad = Matrix3(*[L1[i][j] for i in range(3) for j in range(3)])
mat = FrictMat(young=1.0, poisson=0.3, density=3.7, frictionAngle=0.0)
O.materials.append(mat)
KINDS = ["", "x", "y", "z", "xz", "XYZ", "xyz", "yZ", "xyzXYZ"]
PER_KIND = 40
pushes = {}
for kind in KINDS:
    for _ in range(PER_KIND):
        k = len(O.bodies)
        pos = (10.0 * (k % 10) + 5.0, 10.0 * ((k // 10) % 10) + 5.0, 10.0 * (k // 100) + 5.0)
        b = sphere(pos, random.uniform(0.8, 1.2), material=mat)
        O.bodies.append(b)
        b.state.vel = Vector3(*[random.uniform(-1, 1) for _ in range(3)])
        b.state.angVel = Vector3(*[random.uniform(-1, 1) for _ in range(3)])
        b.state.blockedDOFs = kind
        pushes[b.id] = (
            Vector3(*[random.uniform(-2, 2) for _ in range(3)]),
            Vector3(*[random.uniform(-2, 2) for _ in range(3)]),
        )


def push():
    for i, (f, t) in pushes.items():
        O.forces.addF(i, f)
        O.forces.addT(i, t)


O.engines = [
    ForceResetter(),
    PyRunner(command="push()", iterPeriod=1),
    NewtonIntegrator(damping=0.0, gravity=gravity),
]
O.dt = 0.731


def state(b):
    s = b.state
    return [s.pos[i] for i in range(3)] + [s.vel[i] for i in range(3)] + [s.angVel[i] for i in range(3)]


O.step()
before = {b.id: state(b) for b in O.bodies}
O.cell.velGrad = Matrix3(*[L2[i][j] for i in range(3) for j in range(3)])
O.step()
AX = ["x", "y", "z"]
header = ["id", "blocked", "mass", "inertia", "dt"]
header += [f"g{a}" for a in AX] + [f"l1_{a}{c}" for a in AX for c in AX] + [f"l2_{a}{c}" for a in AX for c in AX]
header += [f"f{a}" for a in AX] + [f"t{a}" for a in AX]
q = ["x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]
header += [f"{c}0" for c in q] + [f"{c}1" for c in q]
with open(out_path, "w") as fh:
    fh.write(",".join(header) + "\n")
    for b in O.bodies:
        f, t = O.forces.f(b.id), O.forces.t(b.id)
        row = [str(b.id), b.state.blockedDOFs, b.state.mass, b.state.inertia[0], O.dt]
        row += list(gravity) + [x for r in L1 for x in r] + [x for r in L2 for x in r]
        row += [f[i] for i in range(3)] + [t[i] for i in range(3)]
        row += before[b.id] + state(b)
        fh.write(",".join(x if isinstance(x, str) else repr(float(x)) for x in row) + "\n")
print(f"newton_probe: {len(O.bodies)} bodies written to {out_path}")
