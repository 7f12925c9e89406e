#!/usr/bin/env python3
"""Write the seeded series that ci/emcee_crosscheck.py and tests/stats_emcee.rs both read.

    python3 ci/make_crosscheck_series.py        # needs numpy; rewrites ci/data/*.csv

Run once; the CSV files are committed and are the inputs of the cross-check, so regenerating
them (numpy's streams may change between versions) also means rerunning the cross-check.
Values are written with 6 decimals so that every parser reads the same doubles from the text.
One column with header `x`.
"""
import pathlib

import numpy as np

DATA = pathlib.Path(__file__).resolve().parent / "data"


def ar1(rng, phi, n):
    """x_{t+1} = phi x_t + e_t, e standard normal, x_0 from the stationary law."""
    x = np.empty(n)
    x[0] = rng.standard_normal() / np.sqrt(1.0 - phi * phi)
    e = rng.standard_normal(n)
    for t in range(1, n):
        x[t] = phi * x[t - 1] + e[t]
    return x


def series():
    # name -> (seed, builder); chosen to exercise short and long windows, a reliable and an
    # unreliable (too short) series, and two time scales.
    yield "ar1_phi0.9_n4000", 1, lambda r: ar1(r, 0.9, 4000)
    yield "white_n1000", 2, lambda r: r.standard_normal(1000)
    yield "ar1_phi0.98_n2000", 3, lambda r: ar1(r, 0.98, 2000)
    yield "two_scales_n4000", 4, lambda r: 0.5 * ar1(r, 0.5, 4000) + 0.3 * ar1(r, 0.97, 4000) + 2.0


def main():
    DATA.mkdir(exist_ok=True)
    for name, seed, build in series():
        x = build(np.random.default_rng(seed))
        path = DATA / f"{name}.csv"
        with open(path, "w") as f:
            f.write("x\n")
            for v in x:
                f.write(f"{v:.6f}\n")
        print(f"wrote {path} ({len(x)} samples)")


if __name__ == "__main__":
    main()
