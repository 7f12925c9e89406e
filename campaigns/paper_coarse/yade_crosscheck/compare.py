#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""The YADE cross-check's table (campaigns/paper_coarse/yade_crosscheck/run.sh): for each state
point, the replica means of eta_tau, eta_p, mu and Z from YADE's leapfrog and from rheodem's
coupled step (the same seeds, the same derived inputs, the same cut protocol), each with its
standard error (the larger of the replicas' scatter s / sqrt(R) and their own block errors over
sqrt(R): replica_mean), and their difference in combined
standard errors; beside them the campaign's own strain-10 point (its summary.json, mean and
error). Prints Markdown on stdout.
usage: compare.py [RESULTS_DIR]  (default: results/ beside this file)
 A side with fewer than two finished replicas shows what
there is, without an error bar."""
import glob
import json
import math
import os
import re
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
CAMP = os.path.dirname(HERE)
KEYS = [("eta_tau", "η_τ"), ("eta_p", "η_p"), ("mu", "μ"), ("z", "Z")]


def replica_mean(values, block_sems):
    """Mean of the replicas' means and its standard error: the larger of the scatter's
    s/sqrt(R) and the runs' own errors, sqrt(mean(block_sem^2)/R) (each run's block-averaged
    standard error of its window mean). With two or three seeds the scatter alone is a poor
    estimate: at phi = 0.60 two YADE runs whose own errors were 1.0 and 1.3 differed by 0.35
    in eta_p, an s/sqrt(R) of 0.18. No error below two replicas."""
    if not values:
        return None, None
    m = statistics.fmean(values)
    if len(values) < 2:
        return m, None
    r = len(values)
    scatter = statistics.stdev(values) / math.sqrt(r)
    own = math.sqrt(statistics.fmean([b * b for b in block_sems]) / r) if block_sems else 0.0
    return m, max(scatter, own)


def fmt(m, e):
    if m is None:
        return "—"
    return f"{m:.4g}" if e is None else f"{m:.4g} ± {e:.2g}"


def campaign_point(phi, gdot):
    """The campaign's committed summary of (phi, gdot*), or None."""
    name = f"phi_{phi:.5f}_gdot_{gdot:.4e}"
    name = re.sub(r"e([+-])0*(\d)", r"e\1\2", name).replace("e+", "e")
    path = os.path.join(CAMP, "high_rate_points", name, "summary.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)["results"]


def main():
    results = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "results")
    runs = {}
    for path in sorted(glob.glob(os.path.join(results, "*.json"))):
        name = os.path.basename(path)[:-5]
        m = re.fullmatch(r"phi_([0-9.]+)_gdot_([0-9.e-]+)_s(\d+)_(yade|coupled)", name)
        if not m:
            continue
        with open(path) as f:
            result = json.load(f)
        point = (float(m.group(1)), float(m.group(2)))
        runs.setdefault(point, {}).setdefault(m.group(4), {})[int(m.group(3))] = result
    print("# YADE cross-check: YADE's leapfrog against rheodem's coupled step\n")
    print("Written by `compare.py` from `results/` (`run.sh`). Each side: the mean over its seeds ±")
    print("its standard error, the larger of their scatter's s/√R and the runs' own block-averaged")
    print("errors over √R (two or three seeds alone underestimate it); Δ/σ: coupled minus YADE over")
    print("the combined standard error. Campaign: the committed strain-10 point (coupled, seeds 1–3).\n")
    if not runs:
        print("No run has finished yet.")
        return
    print("| point | | YADE (seeds) | rheodem coupled (seeds) | Δ/σ | campaign, strain 10 |")
    print("|---|---|---|---|---|---|")
    for (phi, gdot), sides in sorted(runs.items()):
        camp = campaign_point(phi, gdot)
        for key, label in KEYS:
            cols, stats = [], []
            for engine in ["yade", "coupled"]:
                seeds = sorted(sides.get(engine, {}))
                values = [sides[engine][s][key]["mean"] for s in seeds]
                sems = [sides[engine][s][key].get("block_sem") for s in seeds]
                m, e = replica_mean(values, [b for b in sems if b is not None])
                stats.append((m, e))
                cols.append(f"{fmt(m, e)} ({','.join(map(str, seeds)) or 'none'})")
            (m1, e1), (m2, e2) = stats
            z = "—"
            if None not in (m1, m2, e1, e2) and math.hypot(e1, e2) > 0:
                z = f"{(m2 - m1) / math.hypot(e1, e2):+.2f}"
            c = fmt(camp[key]["mean"], camp[key]["error"]) if camp else "—"
            print(f"| φ = {phi:.2f}, γ̇* = {gdot:g} | {label} | {cols[0]} | {cols[1]} | {z} | {c} |")


if __name__ == "__main__":
    main()
