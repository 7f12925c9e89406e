"""YADE's examples/Lubrication/SimpleShear_lubrication.py through its compression -> shear
switch, with its PyRunner checkStartShear ported as a callback.

The scene is the committed export of the script where its run starts
(reference/yade_examples/SimpleShear_lubrication/scene.toml: 500 spheres compressed by
velGrad_yy = -10). The script's PyRunner `checkStartShear()` (iterPeriod=10, pyrunners.txt)
switches O.cell.velGrad to simple shear (velGrad_xy = m_shearRate) and kills itself once
1 - porosity() > m_targetVolfrac; here it is a callback with the same period doing the same,
porosity() computed as YADE's Shop::getPorosity does it (cell volume V, the spheres' volume Vs
summed in body order as (4/3.) pi r^3, (V - Vs)/V).

The reference is YADE running the original script itself (its own engines, collider settings
and PyRunners) for 3000 steps: SimpleShear_lubrication/shear/, made by run_shear.py there
(reference/yade_examples/README.md has the commands). The run is chaotic: YADE's own copies
whose initial positions were moved by 1e-13 a (a = 0.1, the radius; four seeds) switch at
2430 or 2440 (YADE itself at 2430), and their stresses differ from YADE's by up to half
the stresses themselves once the packing jams. The export carries the script's collider
verletDist and asks rheodem to sum each body's forces in the order of YADE's interaction
container (sum_order = "yade", which rheodem tracks by emulating YADE's collider), so rheodem
follows YADE bit for bit through the whole run, and that is asserted:
- the switch at YADE's iteration, with YADE's time and 1 - porosity() exactly;
- every 100 steps, each stress part of getTotalStresses() (NC, SC, NL, SL; the largest of its 9
  components) within 1e-8 of the part's magnitude at that step through step STRICT (the whole
  run; the stresses are summed in another order of their own terms, so not bit for bit), and
  within SPREAD x the perturbed copies' largest difference at that step;
- the final positions equal to YADE's, and so within YADE's own spread;
- 1 - porosity() after the switch constant (the shear keeps the volume) and equal to YADE's
  within the copies' spread.
"""

import json
import math
import re

import numpy as np

import rheodem

from conftest import REPO

EXAMPLE = REPO / "reference" / "yade_examples" / "SimpleShear_lubrication"
SHEAR = EXAMPLE / "shear"
STEPS = 3000
TWINS = ["twin0", "twin1", "twin2", "twin3"]
# How many times YADE's own spread rheodem may be from YADE.
SPREAD = 3.0
# Through this step each stress part within 1e-8 of its magnitude: the whole run. The export
# carries the script's verletDist and sums in YADE's order (sum_order = "yade"), so rheodem's
# trajectory is YADE's bit for bit (measured: stresses within 6e-15 of their magnitude, the
# switch and the final positions exact); before it did, 1.5e-9 through step 300, 5e-5 at 400.
STRICT = STEPS
RTOL = 1e-8
PARTS = ["nc", "sc", "nl", "sl"]


def script_value(name):
    """A numeric parameter assigned at the top level of the committed script."""
    text = (EXAMPLE / "SimpleShear_lubrication.py").read_text()
    (value,) = re.findall(rf"^{name} = ([0-9.e+-]+)$", text, re.M)
    return float(value)


def load(name):
    return json.loads((SHEAR / f"{name}.json").read_text())


def part_diff(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def run_rheodem():
    target = script_value("m_targetVolfrac")
    rate = script_value("m_shearRate")
    sim = rheodem.Simulation(str(EXAMPLE / "scene.toml"))
    vs = 0.0
    for r in sim.radii:  # Shop::getSpheresVolume
        vs += (4 / 3.0) * math.pi * float(r) ** 3

    def phi():  # 1 - utils.porosity(): Shop::getPorosity on the periodic cell
        v = sim.volume
        return 1.0 - (v - vs) / v

    switch = {}

    def check_start_shear():
        p = phi()
        if target < p:
            sim.vel_grad = np.array([[0.0, rate, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
            # O.cell.trsf = identity: trsf is only reported (nothing in the step reads it).
            sim.remove_callback(cb)  # beginCheck.dead = 1
            switch.update(iter=sim.iter, time=sim.time, phi=p)

    cb = sim.add_callback(check_start_shear, iter_period=10)  # PyRunner(iterPeriod=10)
    rows = []
    while sim.iter < STEPS:
        assert sim.run(100) == 100
        nc, sc, nl, sl, _ = sim.total_stresses()
        rows.append(dict(iter=sim.iter, time=sim.time, phi=phi(), nc=nc, sc=sc, nl=nl, sl=sl))
    return sim, switch, rows, np.array(sim.vel_grad)


def test_simple_shear_compression_then_shear_by_callback():
    assert "command='checkStartShear()' iterPeriod=10" in (EXAMPLE / "pyrunners.txt").read_text()
    yade = load("yade")
    twins = [load(t) for t in TWINS]
    assert all(t["perturb"] == "1e-13" for t in twins)
    sim, switch, rows, vel_grad = run_rheodem()

    # The switch happened, once, to the script's shear.
    assert switch, "checkStartShear never switched"
    assert vel_grad[0, 1] == script_value("m_shearRate") and vel_grad[1, 1] == 0.0
    ys = yade["switch"]
    assert switch["iter"] in {ys["iter"]} | {t["switch"]["iter"] for t in twins}, (switch, ys)
    for key in ("time", "phi"):
        spread = max(abs(t["switch"][key] - ys[key]) for t in twins)
        assert abs(switch[key] - ys[key]) <= SPREAD * spread, (key, switch[key], ys[key], spread)
    assert switch["phi"] > script_value("m_targetVolfrac")

    # Every 100 steps, each stress part within SPREAD x the copies' largest distance then.
    assert [r["iter"] for r in rows] == [r["iter"] for r in yade["steps"]]
    for part in PARTS:
        for k, (ours, ref) in enumerate(zip(rows, yade["steps"])):
            twin_max = max(part_diff(t["steps"][k][part], ref[part]) for t in twins)
            d = part_diff(ours[part], ref[part])
            assert d <= SPREAD * twin_max, (part, ours["iter"], d, twin_max)
            if ours["iter"] <= STRICT:
                scale = float(np.max(np.abs(ref[part])))
                assert d <= RTOL * scale, (part, ours["iter"], d, scale)

    # 1 - porosity() is constant once the shear runs (one more compression step after the
    # switching call: the new velGrad waits for the next step), and YADE's within the spread.
    after = [r["phi"] for r in rows if r["iter"] > switch["iter"] + 1]
    assert max(after) - min(after) <= 1e-12 * after[0]
    spread = max(abs(t["steps"][-1]["phi"] - yade["steps"][-1]["phi"]) for t in twins)
    assert abs(after[-1] - yade["steps"][-1]["phi"]) <= SPREAD * spread

    # In YADE's order of the sums the switch and the final positions are YADE's bit for bit.
    assert (switch["iter"], switch["time"], switch["phi"]) == (ys["iter"], ys["time"], ys["phi"])
    ref = np.loadtxt(SHEAR / "yade_positions.csv", delimiter=",", skiprows=1)[:, 1:]
    assert np.array_equal(sim.positions, ref), np.abs(sim.positions - ref).max()

    # (And so within SPREAD x the copies' largest distance from YADE's, as asked before.)
    dist = np.linalg.norm(sim.positions - ref, axis=1)
    spread = max(t["dpos_final"]["max"] for t in twins)
    assert dist.max() <= SPREAD * spread, (dist.max(), spread)
    spread = max(t["dpos_final"]["rms"] for t in twins)
    assert np.sqrt(np.mean(dist**2)) <= spread, (np.sqrt(np.mean(dist**2)), spread)
