#!/usr/bin/env python3
"""Offline cross-check of rheodem's fits against scipy.optimize.least_squares (method 'trf').

Fits the committed synthetic examples with an independent numpy implementation of the paper's
models and writes ci/scipy_reference.json, which tests/analysis_validation.rs reads: rheodem,
started from the same point, must reach the same optimum to 1e-6 relative.

  * critical scaling, Eq. (5), of examples/flowcurves_fine.csv with gdot_star <= 3.2e-6:
    tau* = eta_tau*gdot and p* = eta_p*gdot fitted together, residuals (model - data)/SEM;
  * SGR, Eqs. (6)+(8) (phi, unweighted) and (7)+(9) (mu, weighted by its SEM), of
    examples/flowcurves_coarse.csv with phi_c(0) = 0.6404.

The scaling optimum is also given after Newton refinement (theta_newton): trf's stopping rule
leaves ~1e-6 relative in the flattest polynomial coefficient.

Run (needs numpy and scipy):  python3 ci/scipy_crosscheck.py
"""
import json
import os
import sys

import numpy as np
import scipy
from scipy.optimize import least_squares

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NF, NGT, NGP = 6, 4, 2
TOL = dict(ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=20000, method="trf", x_scale="jac")


def read_curves(path):
    rows = [l for l in open(os.path.join(ROOT, path)) if not l.startswith("#") and l.strip()]
    head = rows[0].strip().split(",")
    data = np.array([[float(x) for x in r.strip().split(",")] for r in rows[1:]])
    return {h: data[:, k] for k, h in enumerate(head)}


# ---------- critical scaling, Eq. (5) ----------
def split(t):
    o = 4
    ft = t[o:o + NF]; o += NF
    gt = t[o:o + NGT]; o += NGT
    fp = t[o:o + NF]; o += NF
    gp = t[o:o + NGP]
    return ft, gt, fp, gp


def quantity(t, cf, cg, phi, lg):
    phic, a, b, w = t[:4]
    x = (phi - phic) * np.exp(-b * lg)
    F = np.polynomial.polynomial.polyval(x, cf)
    G = np.polynomial.polynomial.polyval(x, cg)
    A = np.exp(F)
    B = np.exp(w * lg + G)
    ga = np.exp(a * lg)
    val = ga * (A + B)
    dF = np.polynomial.polynomial.polyval(x, np.polynomial.polynomial.polyder(cf))
    dG = np.polynomial.polynomial.polyval(x, np.polynomial.polynomial.polyder(cg))
    dpdx = ga * (A * dF + B * dG)
    jac_exp = np.stack([-dpdx * np.exp(-b * lg), lg * val, -dpdx * x * lg, ga * B * lg], axis=1)
    jf = np.stack([ga * A * x ** k for k in range(len(cf))], axis=1)
    jg = np.stack([ga * B * x ** k for k in range(len(cg))], axis=1)
    return val, jac_exp, jf, jg


def scaling_fun(t, d):
    ft, gt, fp, gp = split(t)
    vt = quantity(t, ft, gt, d["phi"], d["lg"])[0]
    vp = quantity(t, fp, gp, d["phi"], d["lg"])[0]
    return np.concatenate([(vt - d["tau"]) / d["tau_sem"], (vp - d["p"]) / d["p_sem"]])


def scaling_jac(t, d):
    ft, gt, fp, gp = split(t)
    n = len(d["phi"])
    J = np.zeros((2 * n, len(t)))
    _, je, jf, jg = quantity(t, ft, gt, d["phi"], d["lg"])
    J[:n, :4] = je
    J[:n, 4:4 + NF] = jf
    J[:n, 4 + NF:4 + NF + NGT] = jg
    J[:n] /= d["tau_sem"][:, None]
    _, je, jf, jg = quantity(t, fp, gp, d["phi"], d["lg"])
    o = 4 + NF + NGT
    J[n:, :4] = je
    J[n:, o:o + NF] = jf
    J[n:, o + NF:] = jg
    J[n:] /= d["p_sem"][:, None]
    return J


def initial_guess(d, phic, a, b, w):
    x = (d["phi"] - phic) * np.exp(-b * d["lg"])
    V = np.stack([x ** k for k in range(NF)], axis=1)
    t = [phic, a, b, w]
    parts = []
    for val, sem, ng in [(d["tau"], d["tau_sem"], NGT), (d["p"], d["p_sem"], NGP)]:
        y = np.log(val) - a * d["lg"]
        wts = val / sem
        c = np.linalg.lstsq(V * wts[:, None], y * wts, rcond=None)[0]
        g = c[:ng].copy()
        g[0] += np.log(0.1) - w * d["lg"].max()
        parts.append((c, g))
    return np.concatenate([t, parts[0][0], parts[0][1], parts[1][0], parts[1][1]])


def fit_scaling():
    c = read_curves("examples/flowcurves_fine.csv")
    keep = c["gdot_star"] <= 3.2e-6
    g = c["gdot_star"][keep]
    d = dict(phi=c["phi"][keep], lg=np.log(g),
             tau=c["eta_tau"][keep] * g, tau_sem=c["eta_tau_sem"][keep] * g,
             p=c["eta_p"][keep] * g, p_sem=c["eta_p_sem"][keep] * g)
    lo = np.full(4 + 2 * NF + NGT + NGP, -np.inf); hi = -lo
    lo[:4] = [0.3, 0.0, 1e-3, 0.0]; hi[:4] = [1.0, 1.0, 2.0, 3.0]
    # The same grid of starts as rheodem (scaling.rs): phi_c at 50, 35, 65 % of the phi range,
    # (y/znu, 1/znu) in three pairs, omega/z = 0.3, coefficients of ln f from a weighted linear
    # fit of ln(P/gdot^(y/znu)) on powers of x, g = f truncated and lowered to 10 % of f at the
    # largest rate. Each start is fitted; the lowest chi2 is the optimum.
    plo, phi_hi = d["phi"].min(), d["phi"].max()
    best = None
    for q in [0.5, 0.35, 0.65]:
        for a, b in [(0.27, 0.23), (0.35, 0.3), (0.2, 0.18)]:
            start = initial_guess(d, plo + q * (phi_hi - plo), a, b, 0.3)
            r = least_squares(scaling_fun, start, jac=scaling_jac, bounds=(lo, hi), args=(d,), **TOL)
            if best is None or np.sum(r.fun ** 2) < np.sum(best[0].fun ** 2):
                best = (r, start)
    r, start = best
    chi2 = float(np.sum(r.fun ** 2))
    dof = len(r.fun) - len(start)
    t = r.x
    # trf stops (xtol/ftol) with ~1e-6 relative left in the flattest coefficient; Newton steps on
    # the analytic gradient with a central-difference Hessian take it to the stationary point.
    grad = lambda u: scaling_jac(u, d).T @ scaling_fun(u, d)
    tn = t.copy()
    for _ in range(6):
        g = grad(tn)
        H = np.zeros((len(tn), len(tn)))
        for k in range(len(tn)):
            h = 1e-5 * max(abs(tn[k]), 1e-2)
            e = np.zeros(len(tn)); e[k] = h
            H[:, k] = (grad(tn + e) - grad(tn - e)) / (2 * h)
        H = 0.5 * (H + H.T)
        step = np.linalg.solve(H, -g)
        tt = np.clip(tn + step, lo, hi)
        if not (np.sum(scaling_fun(tt, d) ** 2) <= np.sum(scaling_fun(tn, d) ** 2) * (1 + 1e-13)
                and np.linalg.norm(grad(tt)) < np.linalg.norm(g)):
            break
        tn = tt
    chi2_newton = float(np.sum(scaling_fun(tn, d) ** 2))
    return dict(data="examples/flowcurves_fine.csv", gdot_max=3.2e-6, n_points=int(keep.sum()),
                start=start.tolist(), theta=t.tolist(), chi2=chi2, chi2_dof=chi2 / dof,
                theta_newton=tn.tolist(), chi2_newton=chi2_newton,
                y=t[1] / t[2], alpha=(1 - t[1]) / t[2], status=int(r.status), nfev=int(r.nfev),
                optimality=float(r.optimality))


# ---------- SGR, Eqs. (6)-(9) ----------
def phi_fun(t, d, phic0):
    a, b, cc, dd = t
    return phic0 * (1 + cc * d["p"] ** dd) * (1 - a * d["j"] ** b) - d["phi"]


def phi_jac(t, d, phic0):
    a, b, cc, dd = t
    pd = d["p"] ** dd; jb = d["j"] ** b
    s = 1 + cc * pd; q = 1 - a * jb
    return phic0 * np.stack([-s * jb, -s * a * jb * np.log(d["j"]), q * pd, q * cc * pd * np.log(d["p"])], axis=1)


def mu_fun(t, d):
    m, a, b, cc, dd = t
    return (m * (1 - cc * d["p"] ** dd) * (1 + a * d["j"] ** b) - d["mu"]) / d["mu_sem"]


def mu_jac(t, d):
    m, a, b, cc, dd = t
    pd = d["p"] ** dd; jb = d["j"] ** b
    T = 1 - cc * pd; U = 1 + a * jb
    J = np.stack([T * U, m * T * jb, m * T * a * jb * np.log(d["j"]), -m * U * pd, -m * U * cc * pd * np.log(d["p"])], axis=1)
    return J / d["mu_sem"][:, None]


def fit_sgr():
    c = read_curves("examples/flowcurves_coarse.csv")
    d = dict(phi=c["phi"], j=c["j"], p=c["p_star"], mu=c["mu"], mu_sem=c["mu_sem"])
    phic0 = 0.6404
    s_phi = np.array([0.404, 0.36, 2.79, 0.79])
    s_mu = np.array([0.083, 50.5, 0.447, 1.662, 0.655])
    rp = least_squares(phi_fun, s_phi, jac=phi_jac, args=(d, phic0),
                       bounds=([1e-6, 1e-3, 0.0, 1e-3], [10.0, 5.0, 1e3, 5.0]), **TOL)
    rm = least_squares(mu_fun, s_mu, jac=mu_jac, args=(d,),
                       bounds=([1e-6, 0.0, 1e-3, 0.0, 1e-3], [10.0, 1e5, 5.0, 1e4, 5.0]), **TOL)
    return dict(data="examples/flowcurves_coarse.csv", phi_c0=phic0, n_points=len(d["phi"]),
                start=np.concatenate([s_phi, s_mu]).tolist(),
                theta=np.concatenate([rp.x, rm.x]).tolist(),
                phi_chi2=float(np.sum(rp.fun ** 2)), mu_chi2=float(np.sum(rm.fun ** 2)),
                status=[int(rp.status), int(rm.status)], nfev=[int(rp.nfev), int(rm.nfev)])


def main():
    out = dict(
        generator="ci/scipy_crosscheck.py",
        scipy=scipy.__version__, numpy=np.__version__, python=sys.version.split()[0],
        method="trf", tolerances=dict(ftol=1e-15, xtol=1e-15, gtol=1e-15),
        scaling=fit_scaling(), sgr=fit_sgr())
    path = os.path.join(ROOT, "ci", "scipy_reference.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    s = out["scaling"]
    print("scaling: max relative change by Newton refinement",
          max(abs(a - b) / max(abs(a), abs(b)) for a, b in zip(s["theta"], s["theta_newton"])))
    print(f"scaling: phi_c={s['theta'][0]:.8f} y/znu={s['theta'][1]:.8f} 1/znu={s['theta'][2]:.8f} "
          f"omega/z={s['theta'][3]:.8f} chi2/dof={s['chi2_dof']:.8f} status={s['status']} nfev={s['nfev']}")
    g = out["sgr"]
    print("sgr:", " ".join(f"{v:.8g}" for v in g["theta"]), "status", g["status"])
    print("wrote", os.path.relpath(path, ROOT))


if __name__ == "__main__":
    main()
