#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Differences between two runs of the same scene (a run and its perturbed twin).

usage: python3 ci/divergence.py A_DIR B_DIR OUT_DIR

A_DIR and B_DIR each hold the trajectory.csv and timeseries.csv of one run (docs/scene-format.md).
Writes two tables into OUT_DIR (created if needed):

  divergence.csv         step,max_dpos,rms_dpos,max_dvel,max_dspin
      one row per trajectory frame; over the bodies of the frame, the largest and the root mean
      square of |pos_A - pos_B| (Euclidean, unwrapped positions as recorded), the largest
      |vel_A - vel_B| and the largest |angVel_A - angVel_B| (Euclidean).
  divergence_stress.csv  step,nc,sc,nl,sl,kin,time,dt
      one row per timeseries row; for each stress part (nc, sc, nl, sl, kin) the largest |A - B|
      over its 9 components (nc_xx ... nc_zz), and |A - B| of the time and dt columns.

Values are written with repr() (shortest round-trip). The two runs must have the same frames,
bodies and timeseries steps. If one run has fewer frames or rows (a run that died), each table is
still written up to the last common frame or row, and the script then exits 1; different bodies
in a frame, or different steps in a row, exit 1 at once.
"""
import csv
import math
import os
import sys

PARTS = ("nc", "sc", "nl", "sl", "kin")
AXES = ("xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz")


def frames(path):
    out = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            out.setdefault(int(r["step"]), {})[int(r["id"])] = tuple(
                float(r[c]) for c in ("x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz")
            )
    return out


def timeseries(path):
    with open(path, newline="") as f:
        return [(int(r["step"]), r) for r in csv.DictReader(f)]


def dist(p, q, lo):
    return math.sqrt(sum((p[c] - q[c]) ** 2 for c in range(lo, lo + 3)))


def write_positions(a_path, b_path, out_path):
    """divergence.csv; returns a list of problems (empty when every frame matched)."""
    a, b = frames(a_path), frames(b_path)
    steps = sorted(a)
    if not steps:
        sys.exit(f"divergence: no frames in {a_path}")
    problems = []
    if len(b) > len(a):
        problems.append(f"{b_path} has {len(b)} frames, {a_path} only {len(a)}")
    with open(out_path, "w") as out:
        out.write("step,max_dpos,rms_dpos,max_dvel,max_dspin\n")
        for k in steps:
            if k not in b:
                problems.append(f"frame {k} missing from {b_path}; divergence.csv ends at the last common frame")
                break
            fa, fb = a[k], b[k]
            if set(fa) != set(fb):
                sys.exit(f"divergence: frame {k} has different bodies in the two files")
            ids = sorted(fa)
            d2 = [sum((fa[i][c] - fb[i][c]) ** 2 for c in range(3)) for i in ids]
            dvel = max(dist(fa[i], fb[i], 3) for i in ids)
            dspin = max(dist(fa[i], fb[i], 6) for i in ids)
            out.write(
                f"{k},{repr(math.sqrt(max(d2)))},{repr(math.sqrt(sum(d2) / len(d2)))},{repr(dvel)},{repr(dspin)}\n"
            )
    return problems


def write_stresses(a_path, b_path, out_path):
    """divergence_stress.csv; returns a list of problems (empty when every row matched)."""
    a, b = timeseries(a_path), timeseries(b_path)
    if not a:
        sys.exit(f"divergence: no rows in {a_path}")
    problems = []
    if len(a) != len(b):
        problems.append(f"{a_path} has {len(a)} rows, {b_path} {len(b)}; divergence_stress.csv ends at the last common row")
    with open(out_path, "w") as out:
        out.write("step," + ",".join(PARTS) + ",time,dt\n")
        for (ka, ra), (kb, rb) in zip(a, b):
            if ka != kb:
                sys.exit(f"divergence: timeseries rows out of step: {ka} in {a_path}, {kb} in {b_path}")
            vals = [max(abs(float(ra[f"{p}_{c}"]) - float(rb[f"{p}_{c}"])) for c in AXES) for p in PARTS]
            vals += [abs(float(ra[c]) - float(rb[c])) for c in ("time", "dt")]
            out.write(f"{ka}," + ",".join(repr(v) for v in vals) + "\n")
    return problems


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: divergence.py A_DIR B_DIR OUT_DIR   (A_DIR, B_DIR: trajectory.csv and timeseries.csv of two runs)")
    a_dir, b_dir, out_dir = sys.argv[1:]
    os.makedirs(out_dir, exist_ok=True)
    problems = write_positions(
        os.path.join(a_dir, "trajectory.csv"), os.path.join(b_dir, "trajectory.csv"), os.path.join(out_dir, "divergence.csv")
    )
    problems += write_stresses(
        os.path.join(a_dir, "timeseries.csv"), os.path.join(b_dir, "timeseries.csv"), os.path.join(out_dir, "divergence_stress.csv")
    )
    if problems:
        for p in problems:
            sys.stderr.write(f"divergence: {p}\n")
        sys.exit(1)


if __name__ == "__main__":
    main()
