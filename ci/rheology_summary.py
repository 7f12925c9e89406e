#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Steady-state means of a compress-then-shear run, from its timeseries.csv (YADE's or rheodem's).

usage: ci/rheology_summary.py TIMESERIES.csv --derived DERIVED.toml [--json | --brief]
       ci/rheology_summary.py TIMESERIES.csv --gdot G --n N --strain S --average-strain A [--eta0 E]

A sanity check of the numbers, not the real statistics (rheodem's src/stats.rs does those).
With the definitions of docs/protocol.md, per recorded row:
  sigma = nc + sc + nl + sl (the total interparticle stress), tau = (sigma_xy + sigma_yx) / 2,
  p = -tr(sigma) / 3, eta_tau = tau / (eta0 gdot), eta_p = p / (eta0 gdot), mu = tau / p,
  Z = 2 contacts / N,
and the contact (nc + sc) and lubrication (nl + sl) parts of eta_tau and eta_p.  The steady state
is the rows of phase 1 whose `strain` column is >= strain - average_strain (the last
average_strain of the post-compression strain).  For each quantity it prints the plain mean over
those rows, their standard deviation, and a crude error of the mean from 10 consecutive blocks
(std of the block means / sqrt(10)); mu is the mean of the per-row ratio, and mean(tau)/mean(p)
is printed beside it.  --derived reads gdot, strain, average_strain from [protocol], eta0 from
[law] eta (default 1) and N from the particle file; explicit options override it.
"""
import argparse
import csv
import json
import math
import os
import sys
import tomllib

AXES = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"]
BLOCKS = 10


def fail(msg):
    sys.stderr.write(f"rheology_summary.py: {msg}\n")
    sys.exit(2)


def from_derived(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    p = d.get("protocol")
    if p is None:
        fail(f"{path} has no [protocol] table")
    part = os.path.join(os.path.dirname(path), d["particles"]["file"])
    with open(part) as f:
        n = sum(1 for line in f if line.strip()) - 1
    return {
        "gdot": float(p["gdot"]),
        "strain": float(p["strain"]),
        "average_strain": float(p["average_strain"]),
        "eta0": float(d.get("law", {}).get("eta", 1.0)),
        "n": n,
    }


def stats(x):
    n = len(x)
    m = sum(x) / n
    sd = math.sqrt(sum((v - m) ** 2 for v in x) / (n - 1)) if n > 1 else float("nan")
    sem = float("nan")
    if n >= BLOCKS:
        size = n // BLOCKS
        means = [sum(x[b * size : (b + 1) * size]) / size for b in range(BLOCKS)]
        bm = sum(means) / BLOCKS
        sem = math.sqrt(sum((v - bm) ** 2 for v in means) / (BLOCKS - 1) / BLOCKS)
    return {"mean": m, "std": sd, "block_sem": sem}


def summarise(ts_path, gdot, n, strain, average_strain, eta0):
    with open(ts_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(f"{ts_path}: no rows")
    for col in ["phase", "strain", "contacts"] + [f"{c}_{a}" for c in ["nc", "sc", "nl", "sl"] for a in AXES]:
        if col not in rows[0]:
            fail(f"{ts_path}: no column '{col}'")
    start = strain - average_strain
    steady = [r for r in rows if r["phase"] == "1" and float(r["strain"]) >= start]
    if len(steady) < 2:
        fail(f"{ts_path}: {len(steady)} rows with phase 1 and strain >= {start!r} (the run is too short?)")
    scale = eta0 * gdot
    series = {k: [] for k in ["eta_tau", "eta_p", "mu", "z", "eta_tau_contact", "eta_p_contact", "eta_tau_lub", "eta_p_lub"]}
    taus, ps = [], []

    def tau_p(r, comps):
        s = [sum(float(r[f"{c}_{a}"]) for c in comps) for a in AXES]
        return 0.5 * (s[1] + s[3]), -(s[0] + s[4] + s[8]) / 3.0

    for r in steady:
        tau, p = tau_p(r, ["nc", "sc", "nl", "sl"])
        tc, pc = tau_p(r, ["nc", "sc"])
        tl, pl = tau_p(r, ["nl", "sl"])
        taus.append(tau)
        ps.append(p)
        series["eta_tau"].append(tau / scale)
        series["eta_p"].append(p / scale)
        series["mu"].append(tau / p)
        series["z"].append(2.0 * int(r["contacts"]) / n)
        series["eta_tau_contact"].append(tc / scale)
        series["eta_p_contact"].append(pc / scale)
        series["eta_tau_lub"].append(tl / scale)
        series["eta_p_lub"].append(pl / scale)
    out = {
        "timeseries": ts_path,
        "rows": len(steady),
        "first_step": int(steady[0]["step"]),
        "last_step": int(steady[-1]["step"]),
        "strain_from": float(steady[0]["strain"]),
        "strain_to": float(steady[-1]["strain"]),
        "phi": float(steady[-1]["phi"]),
        "gdot": gdot,
        "n": n,
        "eta0": eta0,
    }
    for k, v in series.items():
        out[k] = stats(v)
    out["mu_ratio_of_means"] = (sum(taus) / len(taus)) / (sum(ps) / len(ps))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("timeseries")
    ap.add_argument("--derived")
    ap.add_argument("--gdot", type=float)
    ap.add_argument("--n", type=int)
    ap.add_argument("--strain", type=float)
    ap.add_argument("--average-strain", type=float)
    ap.add_argument("--eta0", type=float)
    ap.add_argument("--json", action="store_true", help="print every number as one JSON object")
    ap.add_argument("--brief", action="store_true", help="print one line: eta_tau, eta_p, mu, z")
    a = ap.parse_args()
    cfg = from_derived(a.derived) if a.derived else {"eta0": 1.0}
    for k in ["gdot", "n", "strain", "average_strain", "eta0"]:
        v = getattr(a, k)
        if v is not None:
            cfg[k] = v
        if k not in cfg:
            fail(f"--{k.replace('_', '-')} is needed (or --derived)")
    out = summarise(a.timeseries, cfg["gdot"], cfg["n"], cfg["strain"], cfg["average_strain"], cfg["eta0"])
    if a.brief:
        print(" ".join(f"{k}={out[k]['mean']:.5g}" for k in ["eta_tau", "eta_p", "mu", "z"]))
        return
    if a.json:
        json.dump(out, sys.stdout, indent=1, sort_keys=True)
        sys.stdout.write("\n")
        return
    print(
        f"{out['timeseries']}: {out['rows']} rows, steps {out['first_step']}..{out['last_step']}, "
        f"strain {out['strain_from']:.4f}..{out['strain_to']:.4f}, phi {out['phi']:.6f}, N {out['n']}, gdot {out['gdot']:g}"
    )
    for k in ["eta_tau", "eta_p", "mu", "z", "eta_tau_contact", "eta_tau_lub", "eta_p_contact", "eta_p_lub"]:
        s = out[k]
        print(f"  {k:16s} {s['mean']:12.6g}  std {s['std']:10.4g}  block sem {s['block_sem']:10.4g}")
    print(f"  {'mean(tau)/mean(p)':16s} {out['mu_ratio_of_means']:12.6g}")


if __name__ == "__main__":
    main()
