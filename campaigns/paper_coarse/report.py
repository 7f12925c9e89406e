#!/usr/bin/env python3
"""Write docs/reproducing-the-paper.md from the campaign's committed analysis (analyse.sh).

Reads campaigns/paper_coarse/analysis/ (the fits' JSON or their NAME.error.txt, the figures,
leapfrog_steps.csv), each part's costs.csv and flowcurves.csv, and notes.md (the hand-written
reasons for what differs from the paper). Standard library only.

The numbers in the comparison table are printed with a fixed number of decimals per quantity
(DECIMALS); tests/paper_campaign.rs formats the committed fit the same way and looks for it.
"""
import csv
import json
import math
import os
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
CAMP = os.path.join(ROOT, "campaigns", "paper_coarse")
ANA = os.path.join(CAMP, "analysis")
DOC = os.path.join(ROOT, "docs", "reproducing-the-paper.md")
PARTS = [("high_rate", "γ̇* = 10⁻⁵ … 10⁻³ (5 rates)"), ("low_rate", "γ̇* = 10⁻⁹ … 3.2·10⁻⁶ (8 rates)")]
PHIS = 13
RATES = {"high_rate": 5, "low_rate": 8}

# The paper's values (its Table and Sec. V-VII): (value, error or None).
PAPER_SCALING = [
    ("phi_c", "φc", 0.6404, 0.0005, 4),
    ("y_over_znu", "y/zν", 0.270, 0.016, 3),
    ("one_over_znu", "1/zν", 0.233, 0.012, 3),
    ("y", "y", 1.16, 0.02, 3),
    ("alpha", "α", 3.13, 0.23, 3),
    ("omega_over_z", "ω/z", 0.31, 0.018, 3),
    ("chi2_dof", "χ²/DOF", 1.7, None, 2),
]
PAPER_SGR = [
    ("mu_c0", "μc(0)", 0.083, 0.002, 4),
    ("a_phi", "aφ", 0.404, None, 3),
    ("b_phi", "bφ", 0.36, None, 3),
    ("c_phi", "cφ", 2.79, None, 3),
    ("d_phi", "dφ", 0.79, None, 3),
    ("a_mu", "aμ", 50.5, None, 3),
    ("b_mu", "bμ", 0.447, None, 3),
    ("c_mu", "cμ", 1.662, None, 3),
    ("d_mu", "dμ", 0.655, None, 3),
]
# What a YADE step costs, for the projection: rheodem's leapfrog (bit for bit YADE's
# integrator) at N = 250 on this machine, and YADE's cost per step over rheodem's on one thread.
LEAPFROG_MS_PER_STEP_N250 = 0.36  # `rheodem bench coupled`, 2026-12-18: 0.35-0.38 ms
YADE_OVER_RHEODEM = 5.6  # ci/bench_vs_yade.sh, N = 1000, 2026-12-12: 5.57 and 5.63


def load_json(name):
    path = os.path.join(ANA, name)
    return json.load(open(path)) if os.path.exists(path) else None


def error_of(name):
    path = os.path.join(ANA, name + ".error.txt")
    return open(path).read().strip() if os.path.exists(path) else None


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def fmt(v, dec):
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{dec}f}"


def comparison(rows, fit, what):
    out = ["| quantity | paper | rheodem | deviation |", "|---|---|---|---|"]
    for key, label, pv, pe, dec in rows:
        paper = f"{pv:g}" + (f" ± {pe:g}" if pe is not None else "")
        if fit is None:
            out.append(f"| {label} | {paper} | not fitted yet | — |")
            continue
        v, e = fit.get(key), fit.get(key + "_err")
        mine = fmt(v, dec) + (f" ± {fmt(e, dec)}" if e is not None else "")
        if v is None:
            dev = "—"
        else:
            sig = math.sqrt((pe or 0.0) ** 2 + (e or 0.0) ** 2)
            dev = f"{abs(v - pv) / sig:.1f} σ" if sig > 0 else "—"
        out.append(f"| {label} | {paper} | {mine} | {dev} |")
    if fit is None:
        reason = error_of(what)
        out.append("")
        out.append(f"Not fitted yet: `rheodem fit` on the points so far says \"{reason}\"."
                   if reason else "Not fitted yet.")
    return out


def main():
    points = {p: read_csv(os.path.join(CAMP, f"{p}_points", "costs.csv")) for p, _ in PARTS}
    done = sum(len(v) for v in points.values())
    total = sum(PHIS * RATES[p] for p, _ in PARTS)
    lines = [
        "# Reproducing the paper with rheodem's own simulations",
        "",
        "This page is written by `bash campaigns/paper_coarse/analyse.sh` from the campaign's",
        "committed points (`campaigns/paper_coarse/`): nothing on it is typed by hand but the notes",
        "at the end. The test command checks that its fits are what `rheodem fit` gives on those",
        "points (`tests/paper_campaign.rs`).",
        "",
        "The paper ran YADE on N = 1000 polydisperse, frictionless, lubricated soft spheres",
        "(roughness ε = 10⁻³, St = 7·10⁻⁴), compressed then sheared to a strain of 10, over",
        "γ̇* = 10⁻⁹ … 10⁻³ and φ across jamming, and fitted critical scaling with corrections",
        "(its Eq. (5)) and a soft granular rheology (SGR). The campaign runs the same protocol with",
        "rheodem, N = 250 first (four times cheaper), 3 replicas per point (seeds 1, 2, 3); error",
        "bars are the replicas' standard errors, the fits' errors jackknife estimates over the",
        "state points.",
        "",
        f"## Status: {done} of {total} points",
        "",
        "| part | rates | points done | φ done (all rates) |",
        "|---|---|---|---|",
    ]
    for p, rates in PARTS:
        rows = points[p]
        by_phi = {}
        for r in rows:
            by_phi.setdefault(float(r["phi"]), 0)
            by_phi[float(r["phi"])] += 1
        full = [f"{phi:g}" for phi, k in sorted(by_phi.items()) if k == RATES[p]]
        lines.append(f"| {p} | {rates} | {len(rows)} of {PHIS * RATES[p]} | "
                     f"{', '.join(full) if full else '—'} |")
    lines += ["", "Until every point is in, the fits below are preliminary: a fit over part of",
              "the φ range or of the rates is not the paper's fit.", ""]

    scaling = load_json("scaling.json")
    sgr = load_json("sgr.json")
    lines += ["## Critical scaling (Eq. (5), `rheodem fit scaling`)", ""]
    lines += comparison(PAPER_SCALING, scaling, "scaling.json")
    if scaling is not None:
        lines += ["", f"{scaling['n_points']} state points, γ̇*_max = {scaling['gdot_max']:g}, "
                  f"{scaling['dof']} degrees of freedom."]
    lines += ["", "## Soft granular rheology (Eqs. (6)-(9), `rheodem fit sgr`)", ""]
    lines += comparison(PAPER_SGR, sgr, "sgr.json")

    figs = [
        ("fig1_viscosity", "Fig. 1: η_τ and η_p against φ per γ̇*, with replica error bars"),
        ("fig2_friction", "Fig. 2: μ against φ per γ̇*"),
        ("fig3_collapse", "Figs. 3-4: scaling collapse of p* and τ* with the fitted exponents"),
        ("fig5_exponents", "Fig. 5: local rate exponents R_τ, R_p over (φ, γ̇*)"),
        ("fig6_sgr_collapse", "Fig. 6: SGR collapse"),
        ("fig7_sgr_predict", "Fig. 7: SGR prediction against the data"),
    ]
    lines += ["", "## Figures", ""]
    for name, caption in figs:
        png = os.path.join(ANA, name + ".png")
        if os.path.exists(png):
            lines += [f"![{caption}](../campaigns/paper_coarse/analysis/{name}.png)", "", f"*{caption}.*", ""]
        else:
            why = error_of(name)
            lines += [f"* {caption}: not drawn yet" + (f" ({why})." if why else "."), ""]

    # Costs against rate and integrator, and what the leapfrog and YADE would have taken.
    lf = {(float(r["phi"]), float(r["gdot_star"])): float(r["leapfrog_shear_steps"])
          for r in read_csv(os.path.join(ANA, "leapfrog_steps.csv"))}
    groups = {}
    total_cpu = total_yade = 0.0
    for p, _ in PARTS:
        for r in points[p]:
            key = (float(r["gdot_star"]), r["integrator"])
            g = groups.setdefault(key, {"n": 0, "cpu": 0.0, "shear": 0.0, "lf": 0.0, "yade": 0.0})
            reps = float(r["replicas"])
            cpu = float(r["cpu_seconds"])
            comp = float(r["compression_steps"])
            lf_steps = lf.get((float(r["phi"]), float(r["gdot_star"])), float("nan"))
            lf_cpu = reps * (comp + lf_steps) * LEAPFROG_MS_PER_STEP_N250 * 1e-3
            g["n"] += 1
            g["cpu"] += cpu
            g["shear"] += float(r["shear_steps"])
            g["lf"] += lf_cpu
            g["yade"] += lf_cpu * YADE_OVER_RHEODEM
            total_cpu += cpu
            total_yade += lf_cpu * YADE_OVER_RHEODEM
    lines += [
        "## What it cost",
        "",
        "Per rate and integrator, the mean over the points done of each point's CPU time (3",
        "replicas, one thread each, compression and shear), the coupled step's shear steps per",
        "replica, and the projection for the same point with YADE's leapfrog: the leapfrog's",
        "steps (`rheodem prepare` of the point with `integrator = \"leapfrog\"`: the compression's",
        "steps as run plus the shear's at its fixed dt) times rheodem's leapfrog cost per step at",
        f"N = 250 ({LEAPFROG_MS_PER_STEP_N250} ms, measured by `rheodem bench coupled` on this",
        f"machine), and times {YADE_OVER_RHEODEM} for YADE itself (YADE's time per step over",
        "rheodem's on one thread in `ci/bench_vs_yade.sh`, N = 1000; taken as the same at",
        "N = 250).",
        "",
        "| γ̇* | integrator | points | CPU s per point | shear steps per replica | leapfrog CPU s (projected) | YADE CPU s (projected) | YADE / rheodem |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for (gd, integ), g in sorted(groups.items()):
        n = g["n"]
        lines.append(
            f"| {gd:.2e} | {integ} | {n} | {g['cpu'] / n:.0f} | {g['shear'] / n:.3g} | "
            f"{g['lf'] / n:.3g} | {g['yade'] / n:.3g} | {g['yade'] / g['cpu']:.0f}× |")
    lines += ["", f"Total so far: {total_cpu / 3600:.2f} CPU hours with rheodem; the same points "
              f"with YADE, projected: {total_yade / 3600:.0f} CPU hours.", ""]

    # N = 1000 against N = 250 at the same state points.
    fs = read_csv(os.path.join(CAMP, "finite_size_points", "flowcurves.csv"))
    small = {(float(r["phi"]), float(r["gdot_star"])): r
             for p, _ in PARTS for r in read_csv(os.path.join(CAMP, f"{p}_points", "flowcurves.csv"))}
    lines += [
        "## Finite size: N = 1000 against N = 250",
        "",
        "The paper used N = 1000. `finite_size.toml` runs a few of the high-rate points at",
        "N = 1000 (3 replicas each); each quantity's difference from N = 250 is given in combined",
        "replica standard errors (σ).",
        "",
    ]
    if not fs:
        lines += ["No N = 1000 point is done yet (`bash campaigns/paper_coarse/slice.sh finite_size`).", ""]
    else:
        lines += ["| φ | γ̇* | η_τ (250) | η_τ (1000) | η_p (250) | η_p (1000) | μ (250) | μ (1000) | Z (250) | Z (1000) |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for r in sorted(fs, key=lambda r: (float(r["phi"]), float(r["gdot_star"]))):
            key = (float(r["phi"]), float(r["gdot_star"]))
            s_ = small.get(key)
            cells = [f"{key[0]:g}", f"{key[1]:.2e}"]
            for q, e in [("eta_tau", "eta_tau_sem"), ("eta_p", "eta_p_sem"), ("mu", "mu_sem"), ("z", "z_sem")]:
                big = f"{float(r[q]):.4g} ± {float(r[e]):.2g}"
                if s_ is None:
                    cells += ["—", big]
                    continue
                a, sa, b, sb = float(s_[q]), float(s_[e]), float(r[q]), float(r[e])
                sig = math.hypot(sa, sb)
                dev = f" ({abs(b - a) / sig:.1f} σ)" if sig > 0 else ""
                cells += [f"{a:.4g} ± {sa:.2g}", big + dev]
            lines.append("| " + " | ".join(cells) + " |")
        cpu = sum(float(r["cpu_seconds"]) for r in read_csv(os.path.join(CAMP, "finite_size_points", "costs.csv")))
        lines += ["", f"The N = 1000 points took {cpu / 3600:.2f} CPU hours.", ""]

    notes = os.path.join(CAMP, "notes.md")
    if os.path.exists(notes):
        lines += ["## Notes", ""] + open(notes).read().rstrip().splitlines() + [""]
    open(DOC, "w").write("\n".join(lines).rstrip() + "\n")


if __name__ == "__main__":
    sys.exit(main())
