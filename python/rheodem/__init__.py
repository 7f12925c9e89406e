"""rheodem from Python: load a scene, step it, read and set its state as numpy arrays.

A YADE script's ``O.run(n, True)`` is ``sim.run(n)``, ``O.iter``, ``O.time`` and ``O.dt`` are
``sim.iter``, ``sim.time`` and ``sim.dt``, and a ``PyRunner(command=..., iterPeriod=...)``
placed after the ``NewtonIntegrator`` is ``sim.add_callback(fn, iter_period=...)``. See
python/README.md in the rheodem repository.
"""

from ._rheodem import RheodemError, Simulation, __version__

__all__ = ["Simulation", "RheodemError", "__version__"]
