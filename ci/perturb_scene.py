#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Write a copy of a scene whose initial positions are displaced by 1e-13*a (seeded).

usage: python3 ci/perturb_scene.py SCENE_DIR OUT_DIR [--size 1e-13] [--a 1.0]

SCENE_DIR holds scene.toml and its particle file; OUT_DIR receives scene.toml (copied byte for
byte) and the particle file with every position moved by a vector of length size*a in a uniformly
random direction, a being the length unit of the scenes (the nominal radius, 1 in reference/small). The generator is seeded from a fixed base
and the scene directory's name, so the perturbation is the same on every machine and every run.
Comparing a run of the scene with a run of this copy measures how fast the many-body dynamics
itself amplifies a round-off-sized difference (ci/divergence.py).
"""
import argparse
import csv
import os
import shutil
import sys
import tomllib
import zlib

import numpy as np

BASE_SEED = 1313


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene_dir")
    ap.add_argument("out_dir")
    ap.add_argument("--size", type=float, default=1e-13, help="displacement length in units of a")
    ap.add_argument("--a", type=float, default=1.0, help="the length unit a (default 1)")
    a = ap.parse_args()
    scene = os.path.join(a.scene_dir, "scene.toml")
    with open(scene, "rb") as f:
        particles = tomllib.load(f)["particles"]["file"]
    name = os.path.basename(os.path.normpath(os.path.abspath(a.scene_dir)))
    with open(os.path.join(a.scene_dir, particles), newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    rng = np.random.default_rng([BASE_SEED, zlib.crc32(name.encode())])
    direction = rng.normal(size=(len(body), 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    shift = a.size * a.a * direction
    os.makedirs(a.out_dir, exist_ok=True)
    shutil.copyfile(scene, os.path.join(a.out_dir, "scene.toml"))
    out = os.path.join(a.out_dir, particles)
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    changed = 0
    with open(out, "w", newline="") as f:
        f.write(",".join(header) + "\n")
        for r, d in zip(body, shift):
            new = [float(r[1 + k]) + float(d[k]) for k in range(3)]
            changed += sum(new[k] != float(r[1 + k]) for k in range(3))
            f.write(",".join([r[0]] + [repr(x) for x in new] + r[4:]) + "\n")
    if changed == 0:
        sys.exit(f"perturb_scene: {a.size} * a is below the resolution of every coordinate")
    print(f"perturb_scene: {name}: {len(body)} positions moved by {a.size * a.a:.3g} ({changed} coordinates changed)")


if __name__ == "__main__":
    main()
