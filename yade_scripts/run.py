# rheodem — YADE side of the many-body runs.
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Usage (Debian's yade 2023.02a):  yade -n -x yade_scripts/run.py SCENE.toml DIR
#
# Reads a scene file (docs/scene-format.md, the spec this script implements) and writes
# DIR/timeseries.csv, DIR/trajectory.csv (when run.trajectory_every > 0) and DIR/run.json with the
# same columns as `rheodem run SCENE.toml --out DIR`.  Always run it through ci/yade_guard.py: a
# pair that starts with a negative gap makes YADE recurse forever and flood stderr.
#
# Engines, in order (docs/scene-format.md):
#   ForceResetter, InsertionSortCollider([Bo1_Sphere_Aabb]), InteractionLoop(Ig2_Sphere_Sphere_ScGeom,
#   Ip2_FrictMat_FrictMat_LubricationPhys, Law2_ScGeom_ImplicitLubricationPhys),
#   NewtonIntegrator(damping=0, gravity=run.gravity), [GlobalStiffnessTimeStepper], recorder, [trajectory].
# A `blocked` column of the particle file sets each body's state.blockedDOFs ("xyzXYZ": fixed).
# Only when [run.timestepper] is given, a one-line PyRunner sits between the NewtonIntegrator and
# the timestepper: the timestepper overwrites O.dt at the end of the step with the NEXT step's dt,
# so the dt column ("the step's dt") has to be read before it runs.  It changes no state.
#
# Everything is written with repr() of doubles, so values round-trip exactly; every row is
# flushed, so a YADE that dies or is killed by the guard leaves every completed row on disk.
# stderr is passed through a pipe read by a thread that counts YADE's warnings (for run.json)
# and forwards every line unchanged, so the guard still sees (and caps) a flood.
import csv
import hashlib
import json
import math
import os
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(sys.argv[0] if sys.argv and sys.argv[0] else __file__))
sys.path.insert(0, os.path.join(HERE, "..", "ci"))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no ci/__pycache__ left in the work tree by every run


stderr_counter = None


def die(msg, code=2):
    """Print one clear message and exit with `code` (2: bad input, 1: YADE failed)."""
    sys.stderr.write(f"run.py: ERROR: {msg}\n")
    sys.stderr.flush()
    if stderr_counter is not None:
        stderr_counter.drain()
    sys.stdout.flush()
    os._exit(code)


# --------------------------------------------------------------------------- stderr counting
class StderrCounter:
    """Redirect fd 2 through a pipe into yade_scripts/stderr_pump.py, which counts warning-like
    lines and forwards everything unchanged to the stderr YADE had.

    The pump is a separate process, not a thread of YADE's: YADE logs while the Python thread
    that called it holds the interpreter lock (the stress calls in `record`, which log an error
    in aperiodic scenes), so a pump thread could not empty a full pipe and both waited for
    ever. That hung a CI run; ci/stderr_pump_check.py reproduces it.
    """

    SENTINEL = b"\x00run.py-stderr-drained\x00"  # then the drain's number and a newline

    def __init__(self):
        import subprocess

        self.counts = {}
        self.lines = 0
        self.drains = 0
        # yade_scripts/, as HERE (YADE sets __file__ to its own launcher)
        here = os.path.dirname(os.path.abspath(sys.argv[0] if sys.argv and sys.argv[0] else __file__))
        pump = os.path.join(here, "stderr_pump.py")
        python = sys.executable if sys.executable and "python" in os.path.basename(sys.executable) else "python3"
        r, w = os.pipe()
        self.proc = subprocess.Popen([python, pump], stdin=r, stdout=subprocess.PIPE, close_fds=True)
        os.close(r)
        os.dup2(w, 2)
        os.close(w)

    def drain(self, timeout=10.0):
        """Wait until everything written to fd 2 so far has been counted and forwarded."""
        import select

        sys.stderr.flush()
        self.drains += 1
        os.write(2, self.SENTINEL + str(self.drains).encode() + b"\n")
        # Each sentinel is answered in turn: an answer to an earlier drain that timed out is
        # read and passed over, so the counts kept are those of this drain's sentinel.
        deadline = time.time() + timeout
        while True:
            ready, _, _ = select.select([self.proc.stdout], [], [], max(0.0, deadline - time.time()))
            reply = self.proc.stdout.readline() if ready else b""
            if not reply:
                return
            got = json.loads(reply)
            if got["drain"] == self.drains:
                self.lines = got["stderr_lines"]
                self.counts = got["by_message"]
                return

    def summary(self):
        return {"stderr_lines": self.lines, "total": sum(self.counts.values()), "by_message": dict(self.counts)}


# --------------------------------------------------------------------------- scene reading
def check_keys(table, allowed, where):
    if not isinstance(table, dict):
        die(f"{where} must be a table")
    for k in table:
        if k not in allowed:
            name = f"{where}.{k}" if where else k
            die(f"unknown key '{name}' in the scene file (allowed in [{where or 'top level'}]: {', '.join(allowed)})")


def number(t, key, where, default=None, required=False):
    if key not in t:
        if required:
            die(f"missing required key '{where}.{key}'")
        return default
    v = t[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        die(f"'{where}.{key}' must be a finite number, got {v!r}")
    return float(v)


def integer(t, key, where, default=None, required=False, minimum=None):
    if key not in t:
        if required:
            die(f"missing required key '{where}.{key}'")
        return default
    v = t[key]
    if isinstance(v, bool) or not isinstance(v, int):
        die(f"'{where}.{key}' must be an integer, got {v!r}")
    if minimum is not None and v < minimum:
        die(f"'{where}.{key}' must be >= {minimum}, got {v}")
    return v


def boolean(t, key, where, default):
    if key not in t:
        return default
    v = t[key]
    if not isinstance(v, bool):
        die(f"'{where}.{key}' must be true or false, got {v!r}")
    return v


def matrix(t, key, where, default=None, required=False):
    if key not in t:
        if required:
            die(f"missing required key '{where}.{key}'")
        return default
    m = t[key]
    ok = isinstance(m, list) and len(m) == 3 and all(isinstance(r, list) and len(r) == 3 for r in m)
    ok = ok and all((not isinstance(x, bool)) and isinstance(x, (int, float)) and math.isfinite(float(x)) for r in m for x in r)
    if not ok:
        die(f"'{where}.{key}' must be a 3x3 array of finite numbers (rows), got {m!r}")
    return [[float(x) for x in r] for r in m]


# The scene's keys, shared with export.py (its inverse).
from scene_keys import (  # noqa: E402
    BASE_COLUMNS,
    BLOCKED_COLUMN,
    CELL_KEYS,
    DOF_LETTERS,
    LAW_KEYS,
    MATERIAL_COLUMN,
    MATERIAL_KEYS,
    MATERIALS_KEYS,
    PARTICLE_KEYS,
    PERIODIC_CELL_KEYS,
    RUN_KEYS,
    TIMESTEPPER_KEYS,
    TOP_KEYS,
    VEL_COLUMNS,
)


def read_scene(path):
    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except OSError as e:
        die(f"cannot read scene file {path}: {e}")
    except tomllib.TOMLDecodeError as e:
        die(f"{path} is not valid TOML: {e}")
    check_keys(raw, TOP_KEYS, "")
    for sect in ["cell", "particles", "run"]:
        if sect not in raw:
            die(f"missing required table [{sect}]")
    cell_t, mat_t, law_t = raw["cell"], raw.get("material", {}), raw.get("law", {})
    part_t, run_t = raw["particles"], raw["run"]
    check_keys(cell_t, CELL_KEYS, "cell")
    check_keys(mat_t, MATERIAL_KEYS, "material")
    check_keys(law_t, LAW_KEYS, "law")
    check_keys(part_t, PARTICLE_KEYS, "particles")
    check_keys(run_t, RUN_KEYS, "run")
    if run_t.get("integrator", "leapfrog") != "leapfrog":
        # YADE has only its explicit NewtonIntegrator; rheodem's implicit one has no reference.
        die(f"run.integrator = {run_t['integrator']!r}: YADE runs only \"leapfrog\"")
    s = {}
    # Defaults are YADE's own (Cell, FrictMat, Ip2/Law2 attributes) unless docs/scene-format.md says otherwise.
    periodic = boolean(cell_t, "periodic", "cell", True)
    if periodic:
        s["cell"] = {
            "periodic": True,
            "h": matrix(cell_t, "h", "cell", required=True),
            "vel_grad": matrix(cell_t, "vel_grad", "cell", default=[[0.0] * 3 for _ in range(3)]),
            "homo_deform": integer(cell_t, "homo_deform", "cell", default=2),
            "flip": boolean(cell_t, "flip", "cell", False),
        }
        if s["cell"]["homo_deform"] not in (0, 1, 2, 3):
            die(f"'cell.homo_deform' must be 0, 1, 2 or 3, got {s['cell']['homo_deform']}")
        h = s["cell"]["h"]
        det = (
            h[0][0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1])
            - h[0][1] * (h[1][0] * h[2][2] - h[1][2] * h[2][0])
            + h[0][2] * (h[1][0] * h[2][1] - h[1][1] * h[2][0])
        )
        if not det > 0:
            die(f"'cell.h' must have a positive determinant (volume), got {det!r}")
    else:
        # O.periodic = False: no cell, so none of its keys may be given (as rheodem says).
        for k in PERIODIC_CELL_KEYS:
            if k in cell_t:
                die(f"'cell.{k}' = {cell_t[k]!r} is a property of the periodic cell: an aperiodic scene (cell.periodic = false) has none; remove it")
        s["cell"] = {"periodic": False}
    def frict_mat(t, where):
        m = {
            "young": number(t, "young", where, 1e9),
            "poisson": number(t, "poisson", where, 0.25),
            "density": number(t, "density", where, 1000.0),
            "friction_angle": number(t, "friction_angle", where, 0.5),
        }
        for k in ["young", "density"]:
            if not m[k] > 0:
                die(f"'{where}.{k}' must be > 0, got {m[k]!r}")
        return m

    # [material] (one FrictMat for every sphere, YADE id 0) or [[materials]] (several, each with
    # its Material.id, which the particle file's material column names).
    if "materials" in raw:
        if "material" in raw:
            die("'materials' given with [material]: give one of them")
        mats_t = raw["materials"]
        if not isinstance(mats_t, list) or not mats_t or not all(isinstance(t, dict) for t in mats_t):
            die("'materials' must be a non-empty array of tables [[materials]]")
        s["materials"] = []
        for k, t in enumerate(mats_t):
            where = f"materials[{k}]"
            check_keys(t, MATERIALS_KEYS, where)
            mid = integer(t, "id", where, required=True, minimum=0)
            if any(m["id"] == mid for m in s["materials"]):
                die(f"'{where}.id' = {mid} repeats an earlier id")
            s["materials"].append(dict(frict_mat(t, where), id=mid))
    else:
        s["material"] = frict_mat(mat_t, "material")
    s["law"] = {
        "detection_factor": number(law_t, "detection_factor", "law", 1.0),
        "eta": number(law_t, "eta", "law", 1.0),
        "eps": number(law_t, "eps", "law", 0.001),
        "keps": number(law_t, "keps", "law", 1.0),
        "resolution": integer(law_t, "resolution", "law", 0),
        "theta": number(law_t, "theta", "law", 0.55),
        "max_sub_steps": integer(law_t, "max_sub_steps", "law", 4, minimum=0),
        "solution_tol": number(law_t, "solution_tol", "law", 1e-8),
        "max_iter": integer(law_t, "max_iter", "law", 30, minimum=1),
        "max_dist": number(law_t, "max_dist", "law", 2.0),
        "tangential": boolean(law_t, "tangential", "law", True),
        "twist": boolean(law_t, "twist", "law", True),
        "roll": boolean(law_t, "roll", "law", True),
    }
    L = s["law"]
    if L["detection_factor"] < 1.0:
        die(f"'law.detection_factor' must be >= 1, got {L['detection_factor']!r}")
    if L["resolution"] not in (0, 1, 2, 3):
        die(f"'law.resolution' must be 0, 1, 2 or 3, got {L['resolution']}")
    for k in ["keps", "solution_tol", "max_dist"]:
        if not L[k] > 0:
            die(f"'law.{k}' must be > 0, got {L[k]!r}")
    if not L["eps"] >= 0:
        # eps = 0: smooth spheres, no asperity contact (YADE's checkLubrication.py)
        die(f"'law.eps' must be >= 0, got {L['eps']!r}")
    if not L["eta"] >= 0:
        die(f"'law.eta' must be >= 0, got {L['eta']!r}")
    if not 0 < L["theta"] <= 1:
        die(f"'law.theta' must be in (0, 1], got {L['theta']!r}")
    if "file" not in part_t or not isinstance(part_t["file"], str):
        die("missing required key 'particles.file' (a path relative to the scene file)")
    s["particles"] = {"file": part_t["file"]}
    r = {
        "steps": integer(run_t, "steps", "run", required=True, minimum=1),
        "record_every": integer(run_t, "record_every", "run", 1, minimum=1),
        "trajectory_every": integer(run_t, "trajectory_every", "run", 0, minimum=0),
        "interactions_until": integer(run_t, "interactions_until", "run", 0, minimum=0),
    }
    if ("dt" in run_t) == ("timestepper" in run_t):
        die("give exactly one of 'run.dt' (fixed time step) and the table [run.timestepper]")
    if "dt" in run_t:
        r["dt"] = number(run_t, "dt", "run")
        if not r["dt"] > 0:
            die(f"'run.dt' must be > 0, got {r['dt']!r}")
    else:
        ts = run_t["timestepper"]
        check_keys(ts, TIMESTEPPER_KEYS, "run.timestepper")
        # GlobalStiffnessTimeStepper's defaults.
        r["timestepper"] = {
            "safety": number(ts, "safety", "run.timestepper", 0.8),
            "visc_el": boolean(ts, "visc_el", "run.timestepper", False),
            "every": integer(ts, "every", "run.timestepper", 1, minimum=1),
            # None: YADE's defaults (defaultDt = safety * PWaveTimeStep, no maxDt, Scene.dt = 1e-8).
            "default_dt": number(ts, "default_dt", "run.timestepper"),
            "max_dt": number(ts, "max_dt", "run.timestepper"),
            "first_dt": number(ts, "first_dt", "run.timestepper"),
        }
        if not r["timestepper"]["safety"] > 0:
            die(f"'run.timestepper.safety' must be > 0, got {r['timestepper']['safety']!r}")
        for k in ["default_dt", "max_dt", "first_dt"]:
            if r["timestepper"][k] is not None and not r["timestepper"][k] > 0:
                die(f"'run.timestepper.{k}' must be > 0, got {r['timestepper'][k]!r}")
    g = run_t.get("gravity", [0.0, 0.0, 0.0])
    ok = isinstance(g, list) and len(g) == 3
    ok = ok and all((not isinstance(x, bool)) and isinstance(x, (int, float)) and math.isfinite(float(x)) for x in g)
    if not ok:
        die(f"'run.gravity' must be an array of 3 finite numbers, got {g!r}")
    r["gravity"] = [float(x) for x in g]
    # YADE always sums in its own container's order; rheodem's sum_order = "yade" emulates it
    # with this verletDist (YADE's InsertionSortCollider default, -0.5, when absent).
    order = run_t.get("sum_order", "sorted")
    if order not in ("sorted", "yade"):
        die(f"'run.sum_order' must be \"sorted\" or \"yade\", got {order!r}")
    r["verlet_dist"] = -0.5
    if "verlet_dist" in run_t:
        if order != "yade":
            die("'run.verlet_dist' is read only with run.sum_order = \"yade\"")
        r["verlet_dist"] = number(run_t, "verlet_dist", "run")
        if not (math.isfinite(r["verlet_dist"]) and r["verlet_dist"] != 0):
            die(f"'run.verlet_dist' must be finite and non-zero, got {r['verlet_dist']!r}")
    s["run"] = r
    return raw, s


def blocked_dofs(text, where):
    """YADE's spelling of blocked degrees of freedom, checked: letters of xyzXYZ, each once."""
    for c in text:
        if c not in DOF_LETTERS:
            die(f"{where}: blocked = {text!r}: {c!r} is not one of x, y, z (translations) or X, Y, Z (rotations)")
        if text.count(c) > 1:
            die(f"{where}: blocked = {text!r}: {c!r} is given twice")
    return text


def read_particles(path):
    try:
        f = open(path, newline="")
    except OSError as e:
        die(f"cannot read particle file {path}: {e}")
    with f:
        rows = list(csv.reader(f))
    if not rows:
        die(f"{path}: empty particle file")
    header = [c.strip() for c in rows[0]]
    texts = [c for c in header if c in (BLOCKED_COLUMN, MATERIAL_COLUMN)]
    numeric = [c for c in header if c not in texts]
    if numeric not in (BASE_COLUMNS, BASE_COLUMNS + VEL_COLUMNS) or header[: len(numeric)] != numeric or len(set(texts)) != len(texts):
        die(
            f"{path}: header must be '{','.join(BASE_COLUMNS)}' optionally followed by '{','.join(VEL_COLUMNS)}'"
            f" and then by '{BLOCKED_COLUMN}' and/or '{MATERIAL_COLUMN}', got '{','.join(header)}'"
        )
    has_blocked = BLOCKED_COLUMN in texts
    out = []
    for n, row in enumerate(rows[1:]):
        line = n + 2
        if len(row) != len(header):
            die(f"{path}:{line}: expected {len(header)} columns, got {len(row)}")
        try:
            pid = int(row[0])
            vals = [float(x) for x in row[1 : len(numeric)]]
        except ValueError as e:
            die(f"{path}:{line}: {e}")
        if pid != n:
            die(f"{path}:{line}: id must be {n} (ids are 0, 1, 2, ... in order), got {pid}")
        if not all(math.isfinite(v) for v in vals):
            die(f"{path}:{line}: non-finite value")
        if not vals[3] > 0:
            die(f"{path}:{line}: radius must be > 0, got {vals[3]!r}")
        p = {"pos": vals[0:3], "radius": vals[3]}
        if len(vals) > 4:
            p["vel"] = vals[4:7]
            p["ang_vel"] = vals[7:10]
        if has_blocked:
            p["blocked"] = blocked_dofs(row[header.index(BLOCKED_COLUMN)].strip(), f"{path}:{line}")
        if MATERIAL_COLUMN in texts:
            text = row[header.index(MATERIAL_COLUMN)].strip()
            try:
                p["material"] = int(text)
            except ValueError:
                die(f"{path}:{line}: material = {text!r} is not an integer (a [[materials]] id)")
        out.append(p)
    if not out:
        die(f"{path}: no particles")
    return out


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


# --------------------------------------------------------------------------- main
if len(sys.argv) != 3:
    die("usage: yade -n -x yade_scripts/run.py SCENE.toml DIR")
scene_path, out_dir = sys.argv[1], sys.argv[2]
stderr_counter = StderrCounter()
raw, S = read_scene(scene_path)
particle_path = os.path.join(os.path.dirname(scene_path), S["particles"]["file"])
particles = read_particles(particle_path)
os.makedirs(out_dir, exist_ok=True)

C, L, R = S["cell"], S["law"], S["run"]


def mat3(rows):
    return Matrix3(*[rows[i][j] for i in range(3) for j in range(3)])


O.reset()


def frict_mat(m):
    return FrictMat(young=m["young"], poisson=m["poisson"], density=m["density"], frictionAngle=m["friction_angle"])


if "materials" not in S:
    mat = frict_mat(S["material"])
    O.materials.append(mat)
    if any("material" in p for p in particles):
        die(f"{particle_path}: the material column names [[materials]] ids, and this scene has one [material]")
    body_mat = [mat] * len(particles)
else:
    # O.materials in the scene's order (O.materials.append numbers them 0, 1, ...: Material.id is
    # read-only, so a scene's ids other than those only name the materials here).
    by_id = {}
    for m in S["materials"]:
        fm = frict_mat(m)
        O.materials.append(fm)
        by_id[m["id"]] = fm
    body_mat = []
    for k, p in enumerate(particles):
        if "material" not in p:
            if len(by_id) != 1:
                die(f"{particle_path}: has no column 'material', which {len(by_id)} [[materials]] need")
            body_mat.append(next(iter(by_id.values())))
        elif p["material"] not in by_id:
            die(f"{particle_path}:{k + 2}: material = {p['material']} is not the id of any [[materials]] ({sorted(by_id)})")
        else:
            body_mat.append(by_id[p["material"]])
for k, p in enumerate(particles):
    b = sphere(tuple(p["pos"]), p["radius"], material=body_mat[k])
    bid = O.bodies.append(b)
    assert bid == k
    if "vel" in p:
        b.state.vel = Vector3(*p["vel"])
        b.state.angVel = Vector3(*p["ang_vel"])
    if p.get("blocked"):
        # After the velocities, which it keeps (Body.dynamic = False would zero them).
        b.state.blockedDOFs = p["blocked"]
        assert b.state.blockedDOFs == "".join(c for c in DOF_LETTERS if c in p["blocked"])

if C["periodic"]:
    O.periodic = True
    O.cell.hSize = mat3(C["h"])
    O.cell.homoDeform = C["homo_deform"]
    O.cell.flipFlippable = C["flip"]
    # Set before the run: YADE defers it to the NewtonIntegrator of step 0 (after step 0's forces),
    # which also adds velGrad*pos to every body's velocity.
    O.cell.velGrad = mat3(C["vel_grad"])
else:
    # YADE's default; O.cell is then None.
    O.periodic = False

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
# Solid volume counting the roughness layer, summed in body-id order (rheodem sums the same way).
solid = 0.0
for p in particles:
    solid += (p["radius"] * (1.0 + eps)) ** 3

AXES = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"]
header = ["step", "time", "dt"]
header += [f"trsf_{a}" for a in AXES] + [f"h_{a}" for a in AXES]
header += ["volume", "phi", "porosity", "interactions", "contacts"]
for comp in ["nc", "sc", "nl", "sl", "kin"]:
    header += [f"{comp}_{a}" for a in AXES]

ts_file = open(os.path.join(out_dir, "timeseries.csv"), "w")
ts_file.write(",".join(header) + "\n")
ts_file.flush()
traj_file = None
if R["trajectory_every"] > 0:
    traj_file = open(os.path.join(out_dir, "trajectory.csv"), "w")
    traj_file.write("step,id,x,y,z,vx,vy,vz,wx,wy,wz\n")
    traj_file.flush()


inter_file = None
if R["interactions_until"] > 0:
    inter_file = open(os.path.join(out_dir, "interactions.csv"), "w")
    inter_file.write("step,change,id1,id2,cell_x,cell_y,cell_z\n")
    inter_file.flush()


def m9(m):
    return [repr(float(m[i, j])) for i in range(3) for j in range(3)]


step_dt = {"value": None}


def probe_dt():
    step_dt["value"] = O.dt


def record():
    dt = step_dt["value"] if "timestepper" in R else O.dt
    if C["periodic"]:
        volume = O.cell.volume
        trsf, hsize = O.cell.trsf, O.cell.hSize
    else:
        # No cell: the volume is that of the spheres' bounding box, the one utils.porosity()
        # divides by there (Shop::getPorosity with aabbExtrema()); trsf is written as the
        # identity and hSize as zero (docs/scene-format.md).
        lo, hi = utils.aabbExtrema()
        volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
        trsf, hsize = Matrix3.Identity, Matrix3.Zero
    phi = 4.0 * math.pi / (3.0 * volume) * solid
    n_real = 0
    n_contact = 0
    for i in O.interactions:
        if i.isReal:
            n_real += 1
            if i.phys.contact:
                n_contact += 1
    # Aperiodic: both log an error (counted in run.json) and return zero matrices, which are
    # written as they are: YADE 2023.02a defines no stress without a cell.
    nc, sc, nl, sl, _np = Law2_ScGeom_ImplicitLubricationPhys.getTotalStresses()
    kin = utils.getTotalDynamicStress()
    row = [str(O.iter), repr(float(O.time)), repr(float(dt))]
    row += m9(trsf) + m9(hsize)
    row += [repr(float(volume)), repr(float(phi)), repr(float(utils.porosity())), str(n_real), str(n_contact)]
    for m in (nc, sc, nl, sl, kin):
        row += m9(m)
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


prev_interactions = {"set": set()}


def record_interactions():
    """The changes of the set of real interactions since the last step (at step 0 the whole
    set), each interaction as (id1 < id2, cellDist of id2): change -1 (gone) rows, then +1 (new)
    rows, each sorted."""
    if O.iter >= R["interactions_until"]:
        return
    rows = []
    for i in O.interactions:
        if not i.isReal:
            continue
        a, b = i.id1, i.id2
        c = [int(i.cellDist[0]), int(i.cellDist[1]), int(i.cellDist[2])]
        if a > b:
            a, b, c = b, a, [-x for x in c]
        rows.append((a, b, c[0], c[1], c[2]))
    now = set(rows)
    prev = prev_interactions["set"]
    out = [(-1,) + r for r in sorted(prev - now)] + [(1,) + r for r in sorted(now - prev)]
    prev_interactions["set"] = now
    k = str(O.iter)
    if out:
        inter_file.write("\n".join(",".join([k] + [str(x) for x in r]) for r in out) + "\n")
    inter_file.flush()


engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=f)], verletDist=R["verlet_dist"]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=f)],
        [Ip2_FrictMat_FrictMat_LubricationPhys(eta=L["eta"], eps=L["eps"], keps=L["keps"])],
        [law],
    ),
    NewtonIntegrator(damping=0.0, gravity=tuple(R["gravity"])),
]
if "timestepper" in R:
    T = R["timestepper"]
    stepper = GlobalStiffnessTimeStepper(timestepSafetyCoefficient=T["safety"], viscEl=T["visc_el"], timeStepUpdateInterval=T["every"])
    if T["default_dt"] is not None:
        stepper.defaultDt = T["default_dt"]
    if T["max_dt"] is not None:
        stepper.maxDt = T["max_dt"]
    if T["first_dt"] is not None:
        O.dt = T["first_dt"]  # a positive O.dt leaves the stepper active: it sets dt from step 1
    engines += [PyRunner(command="probe_dt()", iterPeriod=1, initRun=True), stepper]
else:
    O.dt = R["dt"]
# With a timestepper O.dt is first_dt, or YADE's default (Scene.dt = 1e-8), for step 0: the
# timestepper runs after step 0's integration and sets the dt of step 1 onwards.
engines.append(PyRunner(command="record()", iterPeriod=R["record_every"], initRun=True))
if traj_file is not None:
    engines.append(PyRunner(command="record_trajectory()", iterPeriod=R["trajectory_every"], initRun=True))
if inter_file is not None:
    engines.append(PyRunner(command="record_interactions()", iterPeriod=1, initRun=True))
# The order of the interaction container, the order YADE sums each body's forces and the
# stresses in: RHEODEM_YADE_ORDER_UNTIL=N writes container_order.csv (step, id1, id2 of each
# real interaction in container order, at the end of every step below N), to hold rheodem's
# emulation of it (sum_order = "yade", docs/scene-format.md) to YADE's.
order_until = int(os.environ.get("RHEODEM_YADE_ORDER_UNTIL", "0"))
order_file = open(os.path.join(out_dir, "container_order.csv"), "w") if order_until > 0 else None
if order_file is not None:
    order_file.write("step,id1,id2\n")


def record_order():
    if O.iter >= order_until:
        return
    k = str(O.iter)
    order_file.write("".join(f"{k},{i.id1},{i.id2}\n" for i in O.interactions if i.isReal))
    order_file.flush()


if order_file is not None:
    engines.append(PyRunner(command="record_order()", iterPeriod=1, initRun=True))
O.engines = engines

info = {
    "engine": f"Yade {version}",
    "arguments": sys.argv[1:],
    "scene_file": scene_path,
    "scene_sha256": sha256(scene_path),
    "particle_file": particle_path,
    "particle_sha256": sha256(particle_path),
    "particles": len(particles),
    "inputs": raw,
    "resolved": S,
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
info.update(
    {
        "wall_seconds": wall,
        "steps_run": O.iter,
        "final_time": O.time,
        "final_dt": O.dt,
        "warnings": stderr_counter.summary(),
        "completed": error is None and O.iter == R["steps"],
        "error": error,
    }
)
write_info()
sys.stdout.write(f"yade run: {O.iter} steps of {len(particles)} spheres in {wall:.1f} s written to {out_dir} (Yade {version})\n")
sys.stdout.flush()
if error is not None:
    die(error, 1)
