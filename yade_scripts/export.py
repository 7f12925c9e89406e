# rheodem — export a YADE scene to a rheodem scene file and particle file.
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Usage (Debian's yade 2023.02a):
#   yade -n -x yade_scripts/export.py USER_SCRIPT.py|SAVED.yade[.gz|.bz2|.xml] OUT_DIR
#        [--at-iter N] [--steps N] [--trajectory-every N]
#
# A script is run with O.run and O.wait neutralised, so it stops where its run would start; with
# --at-iter N the simulation is then run (its own engines, PyRunners included) up to iteration N.
# A file is loaded with O.load. Then O.bodies, O.materials, O.cell and O.engines are read and
#   OUT_DIR/scene.toml      the scene (docs/scene-format.md), every law key written explicitly,
#   OUT_DIR/particles.csv   id,x,y,z,radius,vx,vy,vz,wx,wy,wz,blocked
#   OUT_DIR/pyrunners.txt   the PyRunners to re-express as rheodem callbacks
#   OUT_DIR/notes.txt       what was read but not carried, and why that is harmless or not
# are written; the PyRunners and notes are also printed on stdout. What cannot be ported is
# refused: one line per item on stderr, exit status 2, nothing written. docs/porting-from-yade.md
# is the user's page for all of this. Run it through ci/yade_guard.py (a user script can make
# YADE recurse forever, see run.py). Exit status: 0 written, 2 refused or bad arguments, 1 the
# run to --at-iter N failed (e.g. a loaded file's PyRunner calls a function only its script had).
import os
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0] if sys.argv and sys.argv[0] else __file__)))

_USAGE = (
    "usage: yade -n -x yade_scripts/export.py USER_SCRIPT.py|SAVED.yade[.gz|.bz2|.xml] OUT_DIR"
    " [--at-iter N] [--steps N] [--trajectory-every N]"
)


def _usage_error(msg):
    sys.stderr.write(f"export.py: {msg}\n{_USAGE}\n")
    sys.stderr.flush()
    os._exit(2)


def _parse_args(argv):
    pos, opts = [], {"at_iter": None, "steps": None, "trajectory_every": None}
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in ("--at-iter", "--steps", "--trajectory-every"):
            if i + 1 >= len(argv):
                _usage_error(f"{a} needs a value")
            try:
                v = int(argv[i + 1])
            except ValueError:
                _usage_error(f"{a} must be an integer, got {argv[i + 1]!r}")
            if v < (1 if a == "--steps" else 0):
                _usage_error(f"{a} must be >= {1 if a == '--steps' else 0}, got {v}")
            opts[a[2:].replace("-", "_")] = v
            i += 2
        elif a.startswith("--"):
            _usage_error(f"unknown option {a}")
        else:
            pos.append(a)
            i += 1
    if len(pos) != 2:
        _usage_error("give the input (a script or an O.save file) and the output directory")
    return pos[0], pos[1], opts


_input, _out_dir, _opts = _parse_args(sys.argv[1:])
_SAVED = (".yade", ".yade.gz", ".yade.bz2", ".xml", ".xml.gz", ".xml.bz2", ".gz", ".bz2")
_run_calls = []

if _input.endswith(_SAVED):
    try:
        O.load(_input)  # noqa: F821  (YADE's globals)
    except Exception as e:
        _usage_error(f"cannot load {_input}: {e}")
else:
    # O.run/O.wait neutralised on the class (PyRunners and the script see the same O): the calls
    # are recorded so the run's length can become [run] steps.
    _Omega = type(O)  # noqa: F821
    _orig_run, _orig_wait = _Omega.run, _Omega.wait

    def _no_run(self, nSteps=-1, wait=False):
        _run_calls.append(int(nSteps))

    def _no_wait(self, *a, **k):
        return None

    _Omega.run, _Omega.wait = _no_run, _no_wait
    try:
        _src = open(_input).read()
    except OSError as e:
        _usage_error(f"cannot read {_input}: {e}")
    # In __main__'s globals, where YADE's PyRunners look their commands up.
    _saved_argv = sys.argv
    sys.argv = [_input]
    globals()["__file__"] = os.path.abspath(_input)
    exec(compile(_src, _input, "exec"), globals())
    sys.argv = _saved_argv
    _Omega.run, _Omega.wait = _orig_run, _orig_wait

if _opts["at_iter"] is not None:
    _n = _opts["at_iter"] - O.iter  # noqa: F821
    if _n < 0:
        _usage_error(f"--at-iter {_opts['at_iter']}: the scene is already at iteration {O.iter}")  # noqa: F821
    if _n > 0:
        O.stopAtIter = _opts["at_iter"]  # noqa: F821
        try:
            O.run(_n, True)  # noqa: F821
        except Exception as e:  # a PyRunner whose function a loaded file lacks, a blow-up, ...
            sys.stderr.write(f"export.py: the run to iteration {_opts['at_iter']} failed at iteration {O.iter}: {e}\n")  # noqa: F821
            sys.stderr.flush()
            os._exit(1)
    if O.iter != _opts["at_iter"]:  # noqa: F821
        _usage_error(f"--at-iter {_opts['at_iter']}: the script stopped the run at iteration {O.iter}")  # noqa: F821

import scene_export  # noqa: E402

_status = scene_export.export(
    O,  # noqa: F821
    _input,
    _out_dir,
    at_iter=_opts["at_iter"],
    steps=_opts["steps"],
    trajectory_every=_opts["trajectory_every"],
    run_calls=_run_calls,
    version=globals().get("version", "?"),
)
sys.stdout.flush()
sys.stderr.flush()
os._exit(_status)
