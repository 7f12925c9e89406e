#!/usr/bin/env python3
"""Reference values for rheodem::stats from emcee and pyblock, on the committed series.

    bash ci/emcee_crosscheck.sh            # makes a venv under /tmp and runs this
    python3 ci/emcee_crosscheck.py [OUT]   # with emcee, numpy and pyblock importable

Reads every ci/data/*.csv (one column `x`, see ci/make_crosscheck_series.py) and writes OUT
(default ci/data/emcee_crosscheck.json) with, per series:
- emcee: `emcee.autocorr.integrated_time(x, c=5, tol=50)`; `too_short` is whether it raised
  AutocorrError (tol·tau > n), and `window` is emcee's own `auto_window` on the same
  autocorrelation function (integrated_time does not return it);
- pyblock: every level of `pyblock.blocking.reblock(x)` and
  `pyblock.blocking.find_optimal_block(n, levels)` (null where pyblock gives NaN).

tests/stats_emcee.rs compares rheodem against this file. Nothing here is fitted or tuned: rerun
it after changing a series and commit both.
"""
import json
import math
import pathlib
import sys
import warnings
from importlib.metadata import version

import emcee
import numpy as np

warnings.filterwarnings("ignore", message="Plotting disabled")  # pyblock without matplotlib
import pyblock  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
C = 5.0
TOL = 50


def emcee_part(x):
    try:
        tau = emcee.autocorr.integrated_time(x, c=C, tol=TOL)
        too_short = False
    except emcee.autocorr.AutocorrError as e:
        tau = e.tau
        too_short = True
    tau = float(np.asarray(tau).ravel()[0])
    acf = emcee.autocorr.function_1d(x)
    taus = 2.0 * np.cumsum(acf) - 1.0
    window = int(emcee.autocorr.auto_window(taus, C))
    assert taus[window] == tau, "window and tau from the same emcee computation"
    return {"tau": tau, "window": window, "too_short": too_short}


def pyblock_part(x):
    levels = pyblock.blocking.reblock(x)
    opt = pyblock.blocking.find_optimal_block(len(x), levels)[0]
    return {
        "optimal_block": None if isinstance(opt, float) and math.isnan(opt) else int(opt),
        "levels": [
            {
                "block": int(l.block),
                "ndata": int(l.ndata),
                "mean": float(l.mean),
                "std_err": float(l.std_err),
                "std_err_err": float(l.std_err_err),
            }
            for l in levels
        ],
    }


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "data" / "emcee_crosscheck.json"
    series = []
    for path in sorted((HERE / "data").glob("*.csv")):
        x = np.loadtxt(path, skiprows=1, ndmin=1)
        series.append(
            {
                "file": str(path.relative_to(ROOT)),
                "n": int(len(x)),
                "emcee": emcee_part(x),
                "pyblock": pyblock_part(x),
            }
        )
    doc = {
        "generated_by": "ci/emcee_crosscheck.py",
        "versions": {p: version(p) for p in ("emcee", "numpy", "pyblock", "pandas")},
        "c": C,
        "tol": TOL,
        "series": series,
    }
    out.write_text(json.dumps(doc, indent=1) + "\n")
    for s in series:
        e = s["emcee"]
        print(f"{s['file']}: n={s['n']} tau={e['tau']:.6f} window={e['window']} "
              f"too_short={e['too_short']} pyblock optimal={s['pyblock']['optimal_block']}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
