#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Sanity checks and a summary of the YADE outputs of reference/small (or another OUTDIR).

usage: /usr/bin/python3 ci/check_small.py [DIR ...]      (default: every reference/small/*/)

For each scene directory (scene.toml, yade/{timeseries.csv,trajectory.csv,run.json,yade.log},
divergence.csv) prints one summary line and the checks below; exits 1 if a check fails.
  * the run completed all its steps, exit 0, no warning lines counted;
  * every stress column is finite;
  * dense scenes (phi >= 0.5) have interactions at every recorded step;
  * a scene with volumetric velGrad changes its volume by the amount velGrad predicts (2%);
  * a scene with flip = true flips: h_xy jumps by -h_yy at one step, trsf does not jump, and the
    stress at the flip changes no more than its typical step-to-step change (x10);
  * the perturbed run (divergence.csv) starts at ~1e-13 and every frame is present, with the
    max_dvel and max_dspin columns; divergence_stress.csv has one row per timeseries row.
"""
import csv
import glob
import json
import math
import os
import re
import sys
import tomllib

import numpy as np

AXES = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"]


def load_ts(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {k: data[:, i] for i, k in enumerate(head)}


def total_shear(ts, k):
    return sum(ts[f"{c}_xy"][k] for c in ("nc", "sc", "nl", "sl"))


def check(d):
    fails = []
    name = os.path.basename(os.path.normpath(d))
    with open(os.path.join(d, "scene.toml"), "rb") as f:
        scene = tomllib.load(f)
    run = json.load(open(os.path.join(d, "yade", "run.json")))
    log = open(os.path.join(d, "yade", "yade.log")).read()
    wall = float(re.search(r"wall seconds: ([0-9.]+)", log).group(1))
    exit_line = re.search(r"exit: (.*)", log).group(1)
    ts = load_ts(os.path.join(d, "yade", "timeseries.csv"))
    n = run["particles"]
    steps = scene["run"]["steps"]
    if not run.get("completed") or run["steps_run"] != steps or exit_line.strip() != "0":
        fails.append(f"run incomplete: exit {exit_line}, {run['steps_run']}/{steps} steps")
    warn = run["warnings"]["total"]
    periodic = scene["cell"].get("periodic", True)
    if not periodic:
        # Without a cell YADE's stress functions log one error each per recorded row and return
        # zero (docs/scene-format.md): exactly those, and every stress column exactly 0.
        rows = len(ts["step"])
        expected = {
            "<ERROR> Law#_ScGeom_VirtualLubricationPhys: This method can only be used in periodic simulations": rows,
            "<ERROR> Shop: Must provide volume if scene is not periodic!": rows,
        }
        if run["warnings"]["by_message"] != expected:
            fails.append(f"aperiodic: expected only the two stress errors once per row, got {run['warnings']['by_message']}")
        if any(np.any(ts[f"{c}_{a}"] != 0) for c in ("nc", "sc", "nl", "sl", "kin") for a in AXES):
            fails.append("aperiodic: a nonzero stress (YADE returns zero without a cell)")
        warn -= 2 * rows
    if warn:
        fails.append(f"{warn} warning lines: {run['warnings']['by_message']}")
    if len(ts["step"]) != steps // scene["run"].get("record_every", 1) + (1 if steps % scene["run"].get("record_every", 1) else 0):
        fails.append(f"{len(ts['step'])} timeseries rows for {steps} steps")
    stress_cols = [f"{c}_{a}" for c in ("nc", "sc", "nl", "sl", "kin") for a in AXES]
    if not all(np.all(np.isfinite(ts[c])) for c in stress_cols):
        fails.append("non-finite stress")
    phi0, phi1 = ts["phi"][0], ts["phi"][-1]
    vol0, vol1 = ts["volume"][0], ts["volume"][-1]
    if phi0 >= 0.5 and ts["interactions"].min() == 0:
        fails.append("a dense scene with no interactions at some step")
    vg = np.array(scene["cell"].get("vel_grad", np.zeros((3, 3))))
    dt = ts["dt"]
    t_run = float(np.sum(dt[1:]))  # steps 1..N-1 moved the cell (step 0's velGrad is deferred)
    tr = float(np.trace(vg))
    if tr != 0:
        expect = math.exp(tr * t_run)
        got = vol1 / vol0
        if abs(got - expect) > 0.02 * abs(1 - expect) + 1e-12:
            fails.append(f"volume ratio {got:.6f}, velGrad predicts {expect:.6f}")
    # shear strain: hSize[0,1]/hSize[1,1] increments (a flip subtracts 1)
    hxy_ratio = ts["h_xy"] / ts["h_yy"] if periodic else np.zeros(len(ts["step"]))
    jumps = np.where(np.abs(np.diff(hxy_ratio)) > 0.25)[0]
    strain = float(np.sum(np.diff(hxy_ratio)[np.abs(np.diff(hxy_ratio)) <= 0.25]))
    flip_note = ""
    if scene["cell"].get("flip", False):
        if len(jumps) != 1:
            fails.append(f"flip = true but h_xy/h_yy jumped {len(jumps)} times")
        else:
            k = int(jumps[0]) + 1
            dr = hxy_ratio[k] - hxy_ratio[k - 1]
            trsf_jump = abs(ts["trsf_xy"][k] - ts["trsf_xy"][k - 1])
            trsf_typ = float(np.median(np.abs(np.diff(ts["trsf_xy"]))))
            s = np.array([total_shear(ts, i) for i in range(len(ts["step"]))])
            ds = np.abs(np.diff(s))
            typ = float(np.median(ds))
            at = float(ds[k - 1])
            nint = ts["interactions"]
            flip_note = (
                f"flip at step {int(ts['step'][k])}: h_xy/h_yy {hxy_ratio[k - 1]:.5f} -> {hxy_ratio[k]:.5f}; "
                f"|d trsf_xy| {trsf_jump:.3g} (median {trsf_typ:.3g}); |d sigma_xy| {at:.3g} (median {typ:.3g}); "
                f"interactions {int(nint[k - 1])} -> {int(nint[k])}"
            )
            step_inc = float(np.median(np.diff(hxy_ratio)))
            if abs(dr - (step_inc - 1.0)) > 1e-9:
                fails.append(f"flip changed h_xy/h_yy by {dr}, not -1 + one step of shear ({step_inc:.3g})")
            if trsf_jump > 10 * trsf_typ + 1e-15:
                fails.append("trsf jumps at the flip")
            if at > 10 * typ + 1e-15:
                fails.append(f"stress jumps at the flip: {at:.3g} vs median step change {typ:.3g}")
    elif len(jumps):
        fails.append(f"h_xy/h_yy jumped at steps {jumps} without flip")
    div_path = os.path.join(d, "divergence.csv")
    div = load_ts(div_path) if os.path.exists(div_path) else None
    traj_every = scene["run"].get("trajectory_every", 0)
    if div is None:
        fails.append("no divergence.csv")
    else:
        frames = len(range(0, steps, traj_every)) if traj_every else 0
        if len(div["step"]) != frames:
            fails.append(f"divergence has {len(div['step'])} frames, expected {frames}")
        if not 0.5e-13 < div["max_dpos"][0] < 1e-11:
            fails.append(f"divergence at step 0 is {div['max_dpos'][0]:.3g}, expected ~1e-13")
        for c in ("max_dvel", "max_dspin"):
            if c not in div:
                fails.append(f"divergence.csv lacks {c} (rerun ci/regen_small.sh)")
    ds_path = os.path.join(d, "divergence_stress.csv")
    if not os.path.exists(ds_path):
        fails.append("no divergence_stress.csv")
    else:
        ds = load_ts(ds_path)
        if len(ds["step"]) != len(ts["step"]) or not np.array_equal(ds["step"], ts["step"]):
            fails.append(f"divergence_stress.csv has {len(ds['step'])} rows, timeseries {len(ts['step'])}")
    # summary
    # getTotalStresses is tension-positive: a viscous resistance to vx = gamma_dot*y gives sigma_xy > 0
    shear_stress = np.array([total_shear(ts, i) for i in range(len(ts["step"]))])
    pressure_l = -(ts["nl_xx"] + ts["nl_yy"] + ts["nl_zz"]) / 3
    pressure_c = -(ts["nc_xx"] + ts["nc_yy"] + ts["nc_zz"]) / 3
    half = len(ts["step"]) // 2
    line = {
        "name": name,
        "N": n,
        "phi0": phi0,
        "phi1": phi1,
        "vol_ratio": vol1 / vol0,
        "strain": strain,
        "dt": (float(dt.min()), float(dt.max())),
        "steps": steps,
        "wall": wall,
        "warnings": warn,
        "inter": (int(ts["interactions"].min()), float(ts["interactions"].mean()), int(ts["interactions"].max())),
        "contacts_max": int(ts["contacts"].max()),
        "contacts_final": int(ts["contacts"][-1]),
        "tau_late": float(np.mean(shear_stress[half:])),
        "p_lub_late": float(np.mean(pressure_l[half:])),
        "p_con_late": float(np.mean(pressure_c[half:])),
        "sc_max": float(np.max(np.abs(np.concatenate([ts[f"sc_{a}"] for a in AXES])))),
        "kin_max": float(np.max(np.abs(ts["kin_xx"]) + np.abs(ts["kin_yy"]) + np.abs(ts["kin_zz"]))),
        "div_final": float(div["max_dpos"][-1]) if div is not None else float("nan"),
        "div_max": float(np.max(div["max_dpos"])) if div is not None else float("nan"),
    }
    return line, fails, flip_note


def main():
    dirs = sys.argv[1:] or sorted(glob.glob(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "reference", "small", "*", "")))
    dirs = [d for d in dirs if os.path.exists(os.path.join(d, "scene.toml"))]
    bad = 0
    for d in dirs:
        try:
            line, fails, flip_note = check(d)
        except (OSError, KeyError, ValueError, AttributeError) as e:
            print(f"{os.path.basename(os.path.normpath(d))}: cannot check: {e}")
            bad += 1
            continue
        L = line
        print(
            f"{L['name']:28s} N={L['N']:3d} phi {L['phi0']:.4f}->{L['phi1']:.4f} V x{L['vol_ratio']:.4f} strain {L['strain']:.4f} "
            f"dt {L['dt'][0]:.4g}..{L['dt'][1]:.4g} steps {L['steps']} wall {L['wall']:.1f}s warn {L['warnings']} | "
            f"inter {L['inter'][0]}/{L['inter'][1]:.1f}/{L['inter'][2]} contacts max {L['contacts_max']} end {L['contacts_final']} | "
            f"tau {L['tau_late']:.3e} p_lub {L['p_lub_late']:.3e} p_con {L['p_con_late']:.3e} |sc| {L['sc_max']:.2e} kin {L['kin_max']:.2e} | "
            f"div end {L['div_final']:.2e} max {L['div_max']:.2e}"
        )
        if flip_note:
            print(f"    {flip_note}")
        for f in fails:
            print(f"    FAIL: {f}")
        bad += bool(fails)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
