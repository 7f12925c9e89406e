# SPDX-License-Identifier: GPL-2.0-or-later
"""Run by YADE: run.py's stderr counting must survive YADE logging while Python holds the lock.

usage: yade -n -x ci/stderr_pump_check.py   (under a time limit: the failure it guards is a hang)

In an aperiodic scene Law2_ScGeom_ImplicitLubricationPhys.getTotalStresses() logs one error
line per call, written from C++ while the calling Python thread holds the interpreter lock.
Called 3000 times in a row with a long thread switch interval, the lines (about 200 bytes each)
fill a pipe many times over before any other Python thread may run. With the counter pumping the
pipe from a thread of YADE's own process (as run.py did until a CI run hung for 20 minutes in
exactly this state, 363 steps into reference/small/open2_sediment_smooth), this script never
ends; with the pump in a process of its own it ends at once and must have counted every line.
Exit 0 when all 3000 were counted, 1 otherwise.
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(sys.argv[0] if sys.argv and sys.argv[0] else __file__))
YADE_SCRIPTS = os.path.join(HERE, "..", "yade_scripts")
sys.path.insert(0, YADE_SCRIPTS)
sys.dont_write_bytecode = True
# rheology.py's loader of run.py's definitions, without running rheology.py's main part.
sys.argv = [os.path.join(YADE_SCRIPTS, "rheology.py")]
source = open(os.path.join(YADE_SCRIPTS, "rheology.py")).read().split("\nRUN = load_run_py()")[0]
exec(compile(source, "rheology.py", "exec"))
counter = load_run_py()["StderrCounter"]()  # noqa: F821 (defined by the exec above)

CALLS = 3000
sys.setswitchinterval(5.0)
O.periodic = False  # noqa: F821 (YADE's globals)
for _ in range(CALLS):
    Law2_ScGeom_ImplicitLubricationPhys.getTotalStresses()  # noqa: F821
counter.drain()
counts = counter.summary()["by_message"]
got = sum(n for msg, n in counts.items() if "only be used in periodic" in msg)
ok = got == CALLS
sys.stdout.write(f"stderr_pump_check: {got} of {CALLS} logged errors counted: {'ok' if ok else 'FAILED'}\n")
sys.stdout.flush()
os._exit(0 if ok else 1)
