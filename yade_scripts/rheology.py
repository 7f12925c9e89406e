# rheodem — YADE side of the compress-then-shear protocol (suspension scenes).
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Usage (Debian's yade 2023.02a):  yade -n -x yade_scripts/rheology.py DERIVED.toml DIR
#
# Reads a derived.toml written by `rheodem prepare SUSPENSION.toml --out D` (docs/protocol.md: a
# scene file of docs/scene-format.md plus a [protocol] table) and runs the protocol of
# docs/protocol.md on the same initial cloud.  Writes DIR/timeseries.csv (the columns of
# docs/scene-format.md followed by `phase` and `strain`) and DIR/run.json.  Always run it through
# ci/yade_guard.py: a pair that starts with a negative gap makes YADE recurse forever and flood
# stderr.
#
# The scene is read and validated by yade_scripts/run.py's own functions (loaded from its source,
# see load_run_py), so a derived.toml means exactly what the same file means to run.py; the only
# difference is the extra top-level table [protocol].  The engines are run.py's, in the same order,
# with one PyRunner more between the NewtonIntegrator and the recorder:
#   ForceResetter, InsertionSortCollider([Bo1_Sphere_Aabb]), InteractionLoop(Ig2_Sphere_Sphere_ScGeom,
#   Ip2_FrictMat_FrictMat_LubricationPhys, Law2_ScGeom_ImplicitLubricationPhys),
#   NewtonIntegrator(damping=0, gravity=0), protocol (PyRunner, every step), recorder (PyRunner,
#   iterPeriod = run.record_every, initRun), [trajectory].
#
# The protocol PyRunner, at the end of every step k (O.iter = k, O.time = t = sum of the previous
# dt, the cell already updated by step k's prologue), with phi' = 4 pi / (3 V) sum (r (1 + eps))^3
# from the current O.cell.volume (the recorder's `phi`, summed in body-id order):
#   * not yet switched and |phi - phi'| < switch_tolerance: the switch.  switch_step = k,
#     switch_time = t + dt (the end of that step, computed as O.time + O.dt); from this step on
#     O.cell.velGrad is set to gdot e_x e_y^T;
#   * not yet switched otherwise: O.cell.velGrad = edot I + L_xy e_x e_y^T with
#     edot = (cbrt(phi' / (phi' + g (phi - phi'))) - 1) / dt  (g = compression_gain, dt = O.dt)
#     and L_xy = gdot |phi' - phi_init| / (phi - phi_init);
#   * switched: if gdot * (t + dt - switch_time) >= strain, this step is the last: O.pause() stops
#     YADE's loop once the step (and its recorder) has finished.
# YADE defers the assignment (Cell.nextVelGrad) to the next step's NewtonIntegrator, which applies
# the homoDeform terms of the change, and the cell moves with it from the step after (prologue).
# The recorder then writes `phase` (0 before the switch, 1 from the switch step on, the switch
# step included) and `strain` = gdot * (t + dt - switch_time), the post-compression strain at the
# end of the step (0 in phase 0, exactly 0 at the switch step), the same expression that ends the
# run.
# The run fails (exit 1, run.json "completed": false, the rows so far kept) if the protocol has
# not ended after run.steps steps, the cap of derived.toml.
#
# Like run.py: every double is written with repr() and every row flushed; stderr goes through a
# counting pipe (run.py's StderrCounter) so run.json counts YADE's warnings as run.py does while
# the guard still sees every line.
import ast
import math
import os
import sys
import time
import json

HERE = os.path.dirname(os.path.abspath(sys.argv[0] if sys.argv and sys.argv[0] else __file__))
sys.path.insert(0, os.path.join(HERE, "..", "ci"))
# run.py's scene keys (yade_scripts/scene_keys.py): load_run_py keeps run.py's imports but not
# its own sys.path line.
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no ci/__pycache__ left in the work tree by every run

PROTOCOL_KEYS = ["phi", "phi_init", "gdot", "compression_gain", "switch_tolerance", "strain", "average_strain"]


def load_run_py():
    """The definitions of yade_scripts/run.py (imports, functions, classes, constants), not its run.

    run.py has no `if __name__` guard: importing it would run a scene.  Its top-level imports,
    function and class definitions and upper-case constants are executed here in a namespace of
    their own; everything else (its main part) is skipped.
    """
    path = os.path.join(HERE, "run.py")
    with open(path) as fh:
        tree = ast.parse(fh.read(), path)
    keep = []
    for node in tree.body:
        if isinstance(node, (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.ClassDef)):
            keep.append(node)
        elif isinstance(node, ast.Assign) and all(isinstance(t, ast.Name) and t.id.isupper() for t in node.targets):
            keep.append(node)
    ns = {"__name__": "yade_run_py", "__file__": path, "stderr_counter": None}
    exec(compile(ast.Module(body=keep, type_ignores=[]), path, "exec"), ns)
    for name in ["read_scene", "read_particles", "sha256", "StderrCounter", "number", "check_keys", "TOP_KEYS"]:
        if name not in ns:
            sys.stderr.write(f"rheology.py: ERROR: yade_scripts/run.py no longer defines {name}\n")
            os._exit(2)
    return ns


RUN = load_run_py()
stderr_counter = None


def die(msg, code=2):
    """Print one clear message and exit with `code` (2: bad input, 1: YADE failed)."""
    sys.stderr.write(f"rheology.py: ERROR: {msg}\n")
    sys.stderr.flush()
    if stderr_counter is not None:
        stderr_counter.drain()
    sys.stdout.flush()
    os._exit(code)


# run.py's readers report through its die(); make them report through this one (same exit codes).
RUN["die"] = die
# A derived.toml is a scene file plus [protocol].
RUN["TOP_KEYS"] = list(RUN["TOP_KEYS"]) + ["protocol"]


def read_protocol(raw):
    if "protocol" not in raw:
        die("missing required table [protocol] (docs/protocol.md: derived.toml)")
    t = raw["protocol"]
    RUN["check_keys"](t, PROTOCOL_KEYS, "protocol")
    p = {k: RUN["number"](t, k, "protocol", required=True) for k in PROTOCOL_KEYS}
    if not 0 < p["phi_init"] < p["phi"]:
        die(f"need 0 < protocol.phi_init < protocol.phi, got phi_init = {p['phi_init']!r}, phi = {p['phi']!r}")
    if not p["gdot"] > 0:
        die(f"'protocol.gdot' must be > 0, got {p['gdot']!r}")
    if not 0 < p["compression_gain"] <= 1:
        die(f"'protocol.compression_gain' must be in (0, 1], got {p['compression_gain']!r}")
    if not p["switch_tolerance"] > 0:
        die(f"'protocol.switch_tolerance' must be > 0, got {p['switch_tolerance']!r}")
    if not p["strain"] > 0:
        die(f"'protocol.strain' must be > 0, got {p['strain']!r}")
    if not 0 < p["average_strain"] <= p["strain"]:
        die(f"'protocol.average_strain' must be in (0, strain], got {p['average_strain']!r}")
    return p


# --------------------------------------------------------------------------- main
if len(sys.argv) != 3:
    die("usage: yade -n -x yade_scripts/rheology.py DERIVED.toml DIR")
scene_path, out_dir = sys.argv[1], sys.argv[2]
stderr_counter = RUN["StderrCounter"]()
raw, S = RUN["read_scene"](scene_path)
P = read_protocol(raw)
C, M, L, R = S["cell"], S["material"], S["law"], S["run"]
if "dt" not in R:
    die("the protocol needs a fixed time step 'run.dt' (derived.toml has no [run.timestepper])")
if any(x != 0.0 for row in C["vel_grad"] for x in row):
    die(f"'cell.vel_grad' must be zero in a derived.toml (the protocol starts with no velocity gradient), got {C['vel_grad']!r}")
particle_path = os.path.join(os.path.dirname(scene_path), S["particles"]["file"])
particles = RUN["read_particles"](particle_path)
os.makedirs(out_dir, exist_ok=True)


def mat3(rows):
    return Matrix3(*[rows[i][j] for i in range(3) for j in range(3)])


O.reset()
mat = FrictMat(young=M["young"], poisson=M["poisson"], density=M["density"], frictionAngle=M["friction_angle"])
O.materials.append(mat)
for k, p in enumerate(particles):
    b = sphere(tuple(p["pos"]), p["radius"], material=mat)
    bid = O.bodies.append(b)
    assert bid == k
    if "vel" in p:
        b.state.vel = Vector3(*p["vel"])
        b.state.angVel = Vector3(*p["ang_vel"])

O.periodic = True
O.cell.hSize = mat3(C["h"])
O.cell.homoDeform = C["homo_deform"]
O.cell.flipFlippable = C["flip"]
O.cell.velGrad = mat3(C["vel_grad"])  # zero (checked above), as run.py sets it

f = L["detection_factor"]
law = Law2_ScGeom_ImplicitLubricationPhys(
    resolution=L["resolution"],
    theta=L["theta"],
    maxSubSteps=L["max_sub_steps"],
    SolutionTol=L["solution_tol"],
    MaxIter=L["max_iter"],
    MaxDist=L["max_dist"],
    activateTangencialLubrication=L["tangential"],
    activateTwistLubrication=L["twist"],
    activateRollLubrication=L["roll"],
)

eps = L["eps"]
# Solid volume counting the roughness layer, summed in body-id order with the cube taken as
# (q * q) * q, the same floating-point operations as rheodem's phi(), so that both controllers
# see the same phi' bit for bit from the same cell (math.cbrt below is C's cbrt, as Rust's).
solid = 0.0
for p in particles:
    q = p["radius"] * (1.0 + eps)
    solid += q * q * q

AXES = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"]
header = ["step", "time", "dt"]
header += [f"trsf_{a}" for a in AXES] + [f"h_{a}" for a in AXES]
header += ["volume", "phi", "porosity", "interactions", "contacts"]
for comp in ["nc", "sc", "nl", "sl", "kin"]:
    header += [f"{comp}_{a}" for a in AXES]
header += ["phase", "strain"]

ts_file = open(os.path.join(out_dir, "timeseries.csv"), "w")
ts_file.write(",".join(header) + "\n")
ts_file.flush()
traj_file = None
if R["trajectory_every"] > 0:
    traj_file = open(os.path.join(out_dir, "trajectory.csv"), "w")
    traj_file.write("step,id,x,y,z,vx,vy,vz,wx,wy,wz\n")
    traj_file.flush()


def m9(m):
    return [repr(float(m[i, j])) for i in range(3) for j in range(3)]


phi_t, phi_0, gdot = P["phi"], P["phi_init"], P["gdot"]
gain, tol, strain_end = P["compression_gain"], P["switch_tolerance"], P["strain"]
state = {"switched": False, "switch_step": None, "switch_time": None, "switch_phi": None, "done": False, "last_step": None}


def current_phi():
    return 4.0 * math.pi / (3.0 * O.cell.volume) * solid


def protocol():
    dt = O.dt
    t = O.time
    if not state["switched"]:
        phi_now = current_phi()
        if abs(phi_t - phi_now) < tol:
            state.update(switched=True, switch_step=O.iter, switch_time=t + dt, switch_phi=phi_now)
        else:
            edot = (math.cbrt(phi_now / (phi_now + gain * (phi_t - phi_now))) - 1.0) / dt
            lxy = gdot * abs(phi_now - phi_0) / (phi_t - phi_0)
            O.cell.velGrad = Matrix3(edot, lxy, 0.0, 0.0, edot, 0.0, 0.0, 0.0, edot)
            return
    O.cell.velGrad = Matrix3(0.0, gdot, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if gdot * (t + dt - state["switch_time"]) >= strain_end:
        state["done"] = True
        state["last_step"] = O.iter
        O.pause()  # YADE's loop stops once this step (its recorder included) has finished


def record():
    volume = O.cell.volume
    phi = 4.0 * math.pi / (3.0 * volume) * solid
    n_real = 0
    n_contact = 0
    for i in O.interactions:
        if i.isReal:
            n_real += 1
            if i.phys.contact:
                n_contact += 1
    nc, sc, nl, sl, _np = Law2_ScGeom_ImplicitLubricationPhys.getTotalStresses()
    kin = utils.getTotalDynamicStress()
    row = [str(O.iter), repr(float(O.time)), repr(float(O.dt))]
    row += m9(O.cell.trsf) + m9(O.cell.hSize)
    row += [repr(float(volume)), repr(float(phi)), repr(float(utils.porosity())), str(n_real), str(n_contact)]
    for m in (nc, sc, nl, sl, kin):
        row += m9(m)
    if state["switched"]:
        row += ["1", repr(float(gdot * (O.time + O.dt - state["switch_time"])))]
    else:
        row += ["0", repr(0.0)]
    ts_file.write(",".join(row) + "\n")
    ts_file.flush()


def record_trajectory():
    k = str(O.iter)
    lines = []
    for b in O.bodies:
        st = b.state
        v = [st.pos[0], st.pos[1], st.pos[2], st.vel[0], st.vel[1], st.vel[2], st.angVel[0], st.angVel[1], st.angVel[2]]
        lines.append(",".join([k, str(b.id)] + [repr(float(x)) for x in v]))
    traj_file.write("\n".join(lines) + "\n")
    traj_file.flush()


O.dt = R["dt"]
engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=f)]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=f)],
        [Ip2_FrictMat_FrictMat_LubricationPhys(eta=L["eta"], eps=L["eps"], keps=L["keps"])],
        [law],
    ),
    NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
    PyRunner(command="protocol()", iterPeriod=1, initRun=True),
    PyRunner(command="record()", iterPeriod=R["record_every"], initRun=True),
]
if traj_file is not None:
    engines.append(PyRunner(command="record_trajectory()", iterPeriod=R["trajectory_every"], initRun=True))
# As in run.py: RHEODEM_YADE_ORDER_UNTIL=N writes DIR/container_order.csv (step, id1, id2 and
# cellDist of each real interaction in the order of YADE's interaction container, at the end of
# every step below N, from RHEODEM_YADE_ORDER_FROM on), to hold rheodem's emulation of it (sum_order = "yade") to YADE's.
order_until = int(os.environ.get("RHEODEM_YADE_ORDER_UNTIL", "0"))
order_from = int(os.environ.get("RHEODEM_YADE_ORDER_FROM", "0"))
if order_until > 0:
    order_file = open(os.path.join(out_dir, "container_order.csv"), "w")
    order_file.write("step,id1,id2,cx,cy,cz\n")

    def record_order():
        if not order_from <= O.iter < order_until:
            return
        k = str(O.iter)
        order_file.write(
            "".join(
                f"{k},{i.id1},{i.id2},{i.cellDist[0]},{i.cellDist[1]},{i.cellDist[2]}\n" for i in O.interactions if i.isReal
            )
        )
        order_file.flush()

    engines.append(PyRunner(command="record_order()", iterPeriod=1, initRun=True))
O.engines = engines

info = {
    "engine": f"Yade {version}",
    "script": "yade_scripts/rheology.py",
    "arguments": sys.argv[1:],
    "scene_file": scene_path,
    "scene_sha256": RUN["sha256"](scene_path),
    "particle_file": particle_path,
    "particle_sha256": RUN["sha256"](particle_path),
    "particles": len(particles),
    "inputs": raw,
    "resolved": S,
    "protocol": P,
    "step_cap": R["steps"],
    "threads": O.numThreads,
    "completed": False,
}


def write_info():
    tmp = os.path.join(out_dir, "run.json.tmp")
    with open(tmp, "w") as fh:
        json.dump(info, fh, indent=1, sort_keys=True)
        fh.write("\n")
    os.replace(tmp, os.path.join(out_dir, "run.json"))


write_info()
t0 = time.time()
error = None
try:
    O.run(R["steps"], True)
except Exception as e:  # a YADE exception inside the loop: keep what was written, say so
    error = f"{type(e).__name__}: {e}"
wall = time.time() - t0
ts_file.close()
if traj_file is not None:
    traj_file.close()
stderr_counter.drain()
if error is None and not state["done"]:
    if state["switched"]:
        reached = gdot * (O.time - state["switch_time"])
        error = (
            f"step cap reached: run.steps = {R['steps']} steps ran and the post-compression strain is "
            f"{reached:.6g} of {strain_end!r} (switch at step {state['switch_step']}); raise [run] steps"
        )
    else:
        error = (
            f"step cap reached: run.steps = {R['steps']} steps ran and the compression has not switched "
            f"(phi = {current_phi()!r}, target {phi_t!r}, tolerance {tol!r}); raise [run] steps"
        )
info.update(
    {
        "wall_seconds": wall,
        "steps_run": O.iter,
        "final_time": O.time,
        "final_dt": O.dt,
        "switch_step": state["switch_step"],
        "switch_time": state["switch_time"],
        "switch_phi": state["switch_phi"],
        "last_step": state["last_step"],
        "final_strain": None if state["switch_time"] is None else gdot * (O.time - state["switch_time"]),
        "warnings": stderr_counter.summary(),
        "completed": error is None and state["done"] and O.iter == state["last_step"] + 1,
        "error": error,
    }
)
write_info()
sys.stdout.write(
    f"yade rheology: {O.iter} steps of {len(particles)} spheres in {wall:.1f} s, switch at step "
    f"{state['switch_step']}, written to {out_dir} (Yade {version})\n"
)
sys.stdout.flush()
if error is not None:
    die(error, 1)
if not info["completed"]:
    die(f"YADE stopped at O.iter = {O.iter}, not right after the last step {state['last_step']}", 1)
