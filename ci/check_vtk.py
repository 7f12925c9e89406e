#!/usr/bin/env python3
"""Read a run's VTK output with a real VTK reader (meshio) and check it against the run's own
trajectory.csv (tests/vtk.rs):

    check_vtk.py OUT_DIR

For every frame of OUT/vtk/frames.csv: spheres_<step>.vtu has one vertex per sphere whose
position is the trajectory's position wrapped into the cell (equal modulo the cell matrix of
cell_<step>.vtu) and inside the cell, with the trajectory's velocity and spin; the interaction
lines are shorter than half the cell's smallest width (the image of the second sphere, not a
line across the cell) and start at their first sphere; the .pvd collections list every frame
with its TIME. Prints one line per frame; exits 1 with the reason on the first mismatch.
"""
import csv
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np


def fail(msg):
    sys.exit(f"check_vtk.py: {msg}")


def main(out):
    vtk = Path(out) / "vtk"
    frames = [(int(r["step"]), float(r["time"])) for r in csv.DictReader(open(vtk / "frames.csv"))]
    if not frames:
        fail("no frame in frames.csv")
    traj = {}
    for r in csv.DictReader(open(Path(out) / "trajectory.csv")):
        traj.setdefault(int(r["step"]), []).append(r)
    for what in ("spheres", "interactions", "cell"):
        listed = [(float(d.get("timestep")), d.get("file")) for d in ET.parse(vtk / f"{what}.pvd").getroot().iter("DataSet")]
        if listed != [(t, f"{what}_{s:09d}.vtu") for s, t in frames]:
            fail(f"{what}.pvd lists {listed}, frames.csv {frames}")
    for step, time in frames:
        name = f"{step:09d}.vtu"
        cell = meshio.read(vtk / f"cell_{name}")
        h = np.column_stack([cell.points[1], cell.points[3], cell.points[4]])
        sph = meshio.read(vtk / f"spheres_{name}")
        if abs(float(sph.field_data["TIME"][0]) - time) > 1e-12 * max(1.0, abs(time)):
            fail(f"{name}: TIME {sph.field_data['TIME']} != {time}")
        rows = sorted(traj[step], key=lambda r: int(r["id"]))
        if len(rows) != len(sph.points):
            fail(f"{name}: {len(sph.points)} spheres, trajectory has {len(rows)}")
        pos = np.array([[float(r[k]) for k in ("x", "y", "z")] for r in rows])
        vel = np.array([[float(r[k]) for k in ("vx", "vy", "vz")] for r in rows])
        spin = np.array([[float(r[k]) for k in ("wx", "wy", "wz")] for r in rows])
        s = np.linalg.solve(h, (sph.points - pos).T).T
        if np.abs(s - np.round(s)).max() > 1e-9:
            fail(f"{name}: a sphere is not at its trajectory position modulo the cell")
        inside = np.linalg.solve(h, sph.points.T).T
        if inside.min() < -1e-12 or inside.max() >= 1 + 1e-12:
            fail(f"{name}: a sphere outside the cell (cell coordinates {inside.min()}..{inside.max()})")
        for key, want in (("velocity", vel), ("angular_velocity", spin)):
            if np.abs(sph.point_data[key] - want).max() > 1e-12 * max(1.0, np.abs(want).max()):
                fail(f"{name}: {key} differs from the trajectory")
        ids = sph.point_data["id"]
        if not (ids == np.arange(len(ids))).all():
            fail(f"{name}: ids are not 0..N-1")
        it = meshio.read(vtk / f"interactions_{name}")
        lines = it.cells_dict.get("line", np.zeros((0, 2), dtype=int))
        pair_ids = it.cell_data["ids"][0]
        widths = [abs(np.linalg.det(h)) / np.linalg.norm(np.cross(h[:, (k + 1) % 3], h[:, (k + 2) % 3])) for k in range(3)]
        length = np.linalg.norm(it.points[lines[:, 1]] - it.points[lines[:, 0]], axis=1)
        if len(length) and length.max() >= 0.5 * min(widths):
            fail(f"{name}: an interaction line {length.max()} long crosses the cell (width {min(widths)})")
        start = it.points[lines[:, 0]]
        if len(start) and np.abs(start - sph.points[pair_ids[:, 0]]).max() > 1e-12 * np.abs(h).max():
            fail(f"{name}: an interaction line does not start at its first sphere")
        for key in ("normal_force", "normal_contact_force", "normal_lubrication_force", "shear_force", "u", "contact"):
            if len(it.cell_data[key][0]) != len(lines):
                fail(f"{name}: {key} has {len(it.cell_data[key][0])} values for {len(lines)} lines")
        nf = it.cell_data["normal_force"][0]
        parts = it.cell_data["normal_contact_force"][0] + it.cell_data["normal_lubrication_force"][0]
        if len(nf) and np.abs(nf - parts).max() > 1e-9 * max(1e-300, np.abs(nf).max()):
            fail(f"{name}: normal_force is not the sum of its contact and lubrication parts")
        print(f"frame {step}: {len(sph.points)} spheres, {len(lines)} interactions, longest line {length.max() if len(length) else 0:.3f}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        fail("usage: check_vtk.py OUT_DIR")
    main(sys.argv[1])
