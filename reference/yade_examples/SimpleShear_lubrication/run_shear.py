# rheodem — run YADE's SimpleShear_lubrication.py itself (its own engines and PyRunners) through
# the compression -> shear switch, and write what python/tests/test_simple_shear_switch.py
# compares with.
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Usage (Debian's yade 2023.02a), from a scratch working directory (the script writes vtk/,
# PDF.txt and data.txt into it), always through ci/yade_guard.py:
#   yade -n -x run_shear.py SCRIPT.py STEPS OUT.json [--positions OUT.csv]
#        [--perturb SIZE --a A [--seed K] [--against POSITIONS.csv]]
#
# The script is executed in __main__'s globals, where its PyRunners look their commands up (it
# calls no O.run itself), then O.run(100, True) is repeated up to STEPS. checkStartShear is
# wrapped, not changed: the wrapper records O.iter, O.time and 1 - porosity() of the call that
# switches the shear on. --perturb moves every initial position by SIZE*A in the direction
# ci/perturb_scene.py draws for the scene directory "SimpleShear_lubrication" (same seed; --seed K
# draws from the seed [1313, K] instead, for more twins), so a perturbed run is YADE's own
# divergence from round-off. OUT.json gets the switch, and at every 100th step the time, dt,
# 1 - porosity(), interaction count and getTotalStresses() (NC, SC, NL, SL as 3x3 row lists);
# --positions writes the final positions (id,x,y,z, repr); --against adds to OUT.json the largest
# and the rms distance of the final positions from those of POSITIONS.csv (an unperturbed run's).
import json
import os
import sys
import zlib

import numpy as np

_args = sys.argv[1:]
_opts = {"--perturb": None, "--a": "1.0", "--positions": None, "--seed": None, "--against": None}
_pos = []
while _args:
    _x = _args.pop(0)
    if _x in _opts:
        _opts[_x] = _args.pop(0)
    else:
        _pos.append(_x)
_script, _steps, _out = _pos[0], int(_pos[1]), _pos[2]

sys.argv = [_script]
globals()["__file__"] = os.path.abspath(_script)
exec(compile(open(_script).read(), _script, "exec"), globals())

if _opts["--perturb"] is not None:
    _seed = zlib.crc32(b"SimpleShear_lubrication") if _opts["--seed"] is None else int(_opts["--seed"])
    _rng = np.random.default_rng([1313, _seed])
    _d = _rng.normal(size=(len(O.bodies), 3))  # noqa: F821  (YADE's globals)
    _d /= np.linalg.norm(_d, axis=1)[:, None]
    _shift = float(_opts["--perturb"]) * float(_opts["--a"]) * _d
    for _b in O.bodies:  # noqa: F821
        _p = _b.state.pos
        _b.state.pos = Vector3(*(float(_p[k]) + float(_shift[_b.id][k]) for k in range(3)))  # noqa: F821

_switch = {}
_orig_check = checkStartShear  # noqa: F821  (defined by the script)


def checkStartShear():
    phi = 1.0 - porosity()  # noqa: F821
    it, t = O.iter, O.time  # noqa: F821
    _orig_check()
    if beginCheck.dead and not _switch:  # noqa: F821
        _switch.update(iter=it, time=t, phi=phi)


def _m(m):
    return [[float(m[i, j]) for j in range(3)] for i in range(3)]


_rows = []
while O.iter < _steps:  # noqa: F821
    O.run(min(100, _steps - O.iter), True)  # noqa: F821
    nc, sc, nl, sl, _p = Law2_ScGeom_ImplicitLubricationPhys.getTotalStresses()  # noqa: F821
    _rows.append(
        dict(
            iter=O.iter,  # noqa: F821
            time=O.time,  # noqa: F821
            dt=O.dt,  # noqa: F821
            phi=1.0 - porosity(),  # noqa: F821
            interactions=O.interactions.countReal(),  # noqa: F821
            nc=_m(nc),
            sc=_m(sc),
            nl=_m(nl),
            sl=_m(sl),
        )
    )

_final = np.array([[float(_b.state.pos[k]) for k in range(3)] for _b in O.bodies])  # noqa: F821
_result = dict(
    script=os.path.basename(_script),
    yade=version,  # noqa: F821
    perturb=_opts["--perturb"],
    seed=_opts["--seed"],
    switch=_switch,
    steps=_rows,
)
if _opts["--against"]:
    _base = np.loadtxt(_opts["--against"], delimiter=",", skiprows=1)[:, 1:]
    _dist = np.linalg.norm(_final - _base, axis=1)
    _result["dpos_final"] = dict(max=float(_dist.max()), rms=float(np.sqrt(np.mean(_dist**2))))
with open(_out, "w") as f:
    json.dump(_result, f, separators=(",", ":"))
    f.write("\n")
if _opts["--positions"]:
    with open(_opts["--positions"], "w") as f:
        f.write("id,x,y,z\n")
        for _b in O.bodies:  # noqa: F821
            f.write(f"{_b.id},{_b.state.pos[0]!r},{_b.state.pos[1]!r},{_b.state.pos[2]!r}\n")
sys.stdout.flush()
os._exit(0)
