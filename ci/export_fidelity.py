# rheodem — how faithful is an export? Runs a user's YADE script itself for N steps, optionally
# with the two things yade_scripts/export.py does not carry undone, and writes every body's
# position after the run.
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Usage (Debian's yade 2023.02a, through ci/yade_guard.py):
#   yade -n -x ci/export_fidelity.py SCRIPT.py N MODE OUT.csv
# MODE: "as-is" (the script's own engines), "scgeom" (its Ig2_Sphere_Sphere_ScGeom6D replaced by
# Ig2_Sphere_Sphere_ScGeom with the same interactionDetectionFactor), "verlet" (the collider's
# verletDist set to YADE's default -0.5) or "scgeom+verlet". O.run calls of the script are
# neutralised, as export.py does; then O.run(N). OUT.csv: x,y,z per body, repr() of doubles,
# comparable byte for byte with another mode or with the frame of yade_scripts/run.py's
# trajectory.csv after the same steps (reference/yade_examples/README.md).
import sys

_script, _n, _mode, _out = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
if _mode not in ("as-is", "scgeom", "verlet", "scgeom+verlet"):
    sys.stderr.write(f"export_fidelity.py: unknown MODE {_mode!r}\n")
    sys.exit(2)
_Omega = type(O)
_run = _Omega.run
_Omega.run = lambda self, *a, **k: None
exec(compile(open(_script).read(), _script, "exec"), globals())
_Omega.run = _run
for _e in O.engines:
    if "scgeom" in _mode and type(_e).__name__ == "InteractionLoop":
        _new = []
        for _f in _e.geomDispatcher.functors:
            if type(_f).__name__ == "Ig2_Sphere_Sphere_ScGeom6D":
                _f = Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=_f.interactionDetectionFactor)
            _new.append(_f)
        _e.geomDispatcher.functors = _new
    if "verlet" in _mode and type(_e).__name__ == "InsertionSortCollider":
        _e.verletDist = -0.5
O.run(_n, True)
with open(_out, "w") as _f:
    for _b in O.bodies:
        _f.write(",".join(repr(float(x)) for x in _b.state.pos) + "\n")
