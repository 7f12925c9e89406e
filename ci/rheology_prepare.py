#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Prepare a rheology reference point for YADE: `rheodem prepare`, then checks YADE needs.

usage: ci/rheology_prepare.py SUSPENSION.toml DIR [--rheodem PATH]

1. Runs `rheodem prepare SUSPENSION.toml --out DIR` (DIR/derived.toml, DIR/initial.csv), and
   leaves both files exactly as written.  The binary is --rheodem, else $RHEODEM, else `rheodem`
   on PATH.
2. Checks that derived.toml says `flip = true` (YADE's Cell.flipFlippable; rheodem writes it since
   commit 4249cfb).  YADE cannot run the protocol without it: the compression ramp and the shear
   skew the cell without bound, Bo1_Sphere_Aabb widens every box by (h_xy/h_yy)^2 / 2 of its
   size, and InsertionSortCollider aborts ("Body larger than half of the cell size encountered")
   once a box spans half the cell; with N = 400 at phi = 0.64 that happens near h_xy/h_yy = 0.6,
   within the first unit of strain.  With flipping the skew stays in [-0.5, 0.5].
3. Checks that YADE's collider will accept the cell at the target phi even at the largest skew
   (0.5): a box is 2 (detection_factor r (1 + 0.5^2 / 2) + verletDist) wide, verletDist being
   InsertionSortCollider's default 0.5 r_min, and has to stay below half the cube's side.
Exit 1 with the numbers when a check fails (for 3: use more spheres).
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tomllib

def fail(msg, code=1):
    sys.stderr.write(f"rheology_prepare.py: {msg}\n")
    sys.exit(code)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("suspension")
    ap.add_argument("dir")
    ap.add_argument("--rheodem", default=os.environ.get("RHEODEM") or shutil.which("rheodem"))
    a = ap.parse_args()
    if not a.rheodem:
        fail("no rheodem binary: give --rheodem PATH or set RHEODEM", 2)
    subprocess.run([a.rheodem, "prepare", a.suspension, "--out", a.dir], check=True)
    path = os.path.join(a.dir, "derived.toml")
    with open(path) as f:
        text = f.read()
    if not re.search(r"(?m)^flip = true$", text):
        fail(f"{path}: the cell does not flip (no 'flip = true' in [cell]); YADE's collider aborts once the skew passes ~0.5")
    d = tomllib.loads(text)
    with open(os.path.join(a.dir, d["particles"]["file"])) as f:
        rows = [line.split(",") for line in f.read().split("\n")[1:] if line.strip()]
    radii = [float(r[4]) for r in rows]
    eps = d["law"]["eps"]
    det = d["law"].get("detection_factor", 1.0)
    phi = d["protocol"]["phi"]
    solid = 4.0 * math.pi / 3.0 * sum((r * (1.0 + eps)) ** 3 for r in radii)
    side = (solid / phi) ** (1.0 / 3.0)
    rmax, rmin = max(radii), min(radii)
    box = 2.0 * (det * rmax * (1.0 + 0.5 * 0.5**2) + 0.5 * rmin)
    print(
        f"{a.dir}: N = {len(radii)}, r = {rmin:.4f}..{rmax:.4f}, cube side at phi = {phi}: {side:.4f}; "
        f"widest collider box at skew 0.5: {box:.4f} (must be < {side / 2:.4f})"
    )
    if not box < side / 2:
        fail(f"{a.dir}: YADE's collider would abort at phi = {phi} (box {box:.4f} >= half side {side / 2:.4f}): use more spheres")


if __name__ == "__main__":
    main()
