#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Tabulate ci/integrators_rheology.sh's runs: OUTDIR/runs.csv and OUTDIR/summary.md.

    ci/integrators_summary.py OUTDIR [--leapfrog RUNS_CSV] [--also RUNS_CSV]

For each point and integrator the replicas (seeds) give a mean and a replica standard error
(sample standard deviation / sqrt(n)); every integrator other than the leapfrog is compared with
the leapfrog in units of the combined replica standard error sqrt(se_a^2 + se_b^2). With
--leapfrog, the leapfrog rows come from that runs.csv (e.g. the committed
reference/rheology/integrators/runs.csv) instead of OUTDIR. With --also, every row of that
runs.csv whose point has no run in OUTDIR joins OUTDIR's (and OUTDIR/runs.csv): a committed
reference set grows by new points without its old ones being run again. Single-run autocorrelation SEMs are listed too:
they underestimate the scatter between replicas (docs/protocol.md, "Error bars"), which is why the
comparison uses replicas.
"""
import csv
import json
import math
import pathlib
import sys

QUANTITIES = ["eta_tau", "eta_p", "mu", "z"]


def read_runs(path):
    """The rows of a runs.csv written by this script, with its numbers as numbers."""
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            for k in ["phi", "dt", "wall_seconds"] + QUANTITIES + [q + "_sem" for q in QUANTITIES]:
                r[k] = float(r[k])
            r["seed"], r["steps"] = int(r["seed"]), int(r["steps"])
            rows.append(r)
    return rows


def main(out, leapfrog_csv=None, also_csv=None):
    out = pathlib.Path(out)
    rows = []
    for s in sorted(out.glob("*/*_s*/summary.json")):
        run = s.parent
        integ, seed = run.name.rsplit("_s", 1)
        j = json.loads(s.read_text())
        r = {
            "point": run.parent.name,
            "integrator": integ,
            "seed": int(seed),
            "phi": j["inputs"]["suspension"]["phi"],
            "dt": j["runs"][0]["derived"]["dt"],
            "dt_binding": j["runs"][0]["derived"]["dt_binding"],
            "steps": j["runs"][0]["derived"]["steps"],
            "wall_seconds": j["wall_seconds"],
        }
        for q in QUANTITIES:
            r[q] = j["results"][q]["mean"]
            r[q + "_sem"] = j["results"][q]["error"]
        rows.append(r)
    if not rows:
        sys.exit(f"no summary.json under {out}")
    if also_csv:
        here = {r["point"] for r in rows}
        rows += [r for r in read_runs(also_csv) if r["point"] not in here]
        rows.sort(key=lambda r: (r["point"], r["integrator"], r["seed"]))
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    if leapfrog_csv:
        rows += [r for r in read_runs(leapfrog_csv) if r["integrator"] == "leapfrog"]
    others = sorted({r["integrator"] for r in rows} - {"leapfrog"})
    if not others:
        sys.exit("no integrator other than the leapfrog to compare")
    for other in others:
        compare(out, rows, other, leapfrog_csv)


def compare(out, rows, other, leapfrog_csv):

    def stats(vals):
        n = len(vals)
        m = sum(vals) / n
        sd = math.sqrt(sum((v - m) ** 2 for v in vals) / (n - 1)) if n > 1 else float("nan")
        return m, sd / math.sqrt(n)

    source = f" (leapfrog rows from `{leapfrog_csv}`)" if leapfrog_csv else ""
    lines = [
        f"# The {other} integrator against YADE's leapfrog at the rheology reference points",
        "",
        f"Made by `ci/integrators_rheology.sh` (seeds 1..n per point and integrator, one thread per run){source}.",
        "Mean over replicas ± replica standard error; `gap` is |difference| in combined replica standard errors.",
        "",
        f"| point | quantity | leapfrog | {other} | gap |",
        "|---|---|---|---|---|",
    ]
    worst = 0.0
    cost = []
    for point in sorted({r["point"] for r in rows}):
        by = {i: [r for r in rows if r["point"] == point and r["integrator"] == i] for i in ["leapfrog", other]}
        if not by["leapfrog"] or not by[other]:
            continue
        for q in QUANTITIES:
            a = stats([r[q] for r in by["leapfrog"]])
            b = stats([r[q] for r in by[other]])
            comb = math.hypot(a[1], b[1])
            gap = abs(a[0] - b[0]) / comb if comb > 0 else float("inf")
            worst = max(worst, gap)
            lines.append(f"| {point} | {q} | {a[0]:.4g} ± {a[1]:.2g} (n={len(by['leapfrog'])}) "
                         f"| {b[0]:.4g} ± {b[1]:.2g} (n={len(by[other])}) | {gap:.2f} |")
        wl = sum(r["wall_seconds"] for r in by["leapfrog"]) / len(by["leapfrog"])
        wi = sum(r["wall_seconds"] for r in by[other]) / len(by[other])
        sl = sum(r["steps"] for r in by["leapfrog"]) / len(by["leapfrog"])
        si = sum(r["steps"] for r in by[other]) / len(by[other])
        cost.append((point, by["leapfrog"][0]["dt"], by[other][0]["dt"], sl, si, wl, wi))
    lines += ["", f"Largest gap: {worst:.2f} combined replica standard errors.", "",
              f"| point | dt leapfrog | dt {other} | steps leapfrog | steps {other} | wall s leapfrog | wall s {other} | time gain |",
              "|---|---|---|---|---|---|---|---|"]
    for point, dl, di, sl, si, wl, wi in cost:
        lines.append(f"| {point} | {dl:.3g} | {di:.3g} | {sl:.0f} | {si:.0f} | {wl:.0f} | {wi:.0f} | {wl / wi:.2f}x |")
    if not cost:
        sys.exit(f"no point with both leapfrog and {other} runs")
    tl = sum(c[5] for c in cost)
    ti = sum(c[6] for c in cost)
    lines += ["", f"Time per flow-curve point, all points together: leapfrog {tl:.0f} s, {other} {ti:.0f} s: {tl / ti:.2f}x less.", ""]
    name = "summary.md" if other == "implicit" else f"summary_{other}.md"
    (out / name).write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    args = sys.argv[1:]
    opts = {}
    for flag in ["--leapfrog", "--also"]:
        if flag in args:
            k = args.index(flag)
            opts[flag] = args[k + 1]
            del args[k:k + 2]
    main(args[0] if args else "reference/rheology/integrators", opts.get("--leapfrog"), opts.get("--also"))
