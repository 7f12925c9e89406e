#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Per-frame position difference between two trajectory.csv files of the same scene.

usage: python3 ci/divergence.py A/trajectory.csv B/trajectory.csv OUT.csv

Writes `step,max_dpos,rms_dpos`: over the bodies of each frame, the largest and the root mean
square of |pos_A - pos_B| (Euclidean, unwrapped positions as recorded). Both files must have the
same frames and bodies; a frame missing from one of them (a run that died) ends the table there.
"""
import csv
import math
import sys


def frames(path):
    out = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            out.setdefault(int(r["step"]), {})[int(r["id"])] = (float(r["x"]), float(r["y"]), float(r["z"]))
    return out


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: divergence.py A/trajectory.csv B/trajectory.csv OUT.csv")
    a, b = frames(sys.argv[1]), frames(sys.argv[2])
    steps = sorted(a)
    if not steps:
        sys.exit(f"divergence: no frames in {sys.argv[1]}")
    with open(sys.argv[3], "w") as out:
        out.write("step,max_dpos,rms_dpos\n")
        for k in steps:
            if k not in b:
                sys.stderr.write(f"divergence: frame {k} missing from {sys.argv[2]}; table ends at the last common frame\n")
                break
            fa, fb = a[k], b[k]
            if set(fa) != set(fb):
                sys.exit(f"divergence: frame {k} has different bodies in the two files")
            d2 = [sum((fa[i][c] - fb[i][c]) ** 2 for c in range(3)) for i in sorted(fa)]
            out.write(f"{k},{repr(math.sqrt(max(d2)))},{repr(math.sqrt(sum(d2) / len(d2)))}\n")


if __name__ == "__main__":
    main()
