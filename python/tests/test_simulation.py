"""The Python front: loading, stepping, get/set, bad input, callbacks, checkpoints, stresses."""

import math

import numpy as np
import pytest

import rheodem
from conftest import SMALL, bits, rheodem_run

CHAIN = SMALL / "chain3_shear" / "scene.toml"  # 3 spheres, dt 0.0278, simple shear
LATTICE = SMALL / "lattice64_contact_friction" / "scene.toml"  # contacts with friction
STEPPER = SMALL / "r16_phi020_timestepper" / "scene.toml"  # GlobalStiffnessTimeStepper
SHEAR64 = SMALL / "r64_phi055_shear" / "scene.toml"


def test_load_and_run():
    sim = rheodem.Simulation(str(CHAIN))
    assert len(sim) == 3
    assert (sim.iter, sim.time, sim.dt) == (0, 0.0, 0.0278)
    assert sim.positions.shape == (3, 3) and sim.positions.dtype == np.float64
    assert sim.h.shape == (3, 3) and sim.h[0, 0] == 12.0
    # The scene's velocity gradient waits for step 0's NewtonIntegrator, as O.cell.velGrad does.
    assert not sim.vel_grad.any()
    before = sim.positions
    assert sim.run(10) == 10
    assert sim.iter == 10
    # O.time is the sum of the steps' dt, in that order.
    t = 0.0
    for _ in range(10):
        t += 0.0278
    assert sim.time == t
    assert sim.vel_grad[0, 1] == 0.01
    assert not np.array_equal(before, sim.positions)
    assert sim.interaction_count == 2
    sim.step()
    assert sim.iter == 11


def test_run_matches_rheodem_run_trajectory(rheodem_bin, tmp_path):
    """The same scene stepped from Python and by `rheodem run` gives the same bits."""
    rheodem_run(rheodem_bin, CHAIN, tmp_path)
    rows = (tmp_path / "trajectory.csv").read_text().splitlines()[1:]
    frames = {}
    for line in rows:
        f = line.split(",")
        frames.setdefault(int(f[0]), []).append([float(x) for x in f[2:5]])
    sim = rheodem.Simulation(str(CHAIN))
    seen = []

    def frame():
        if sim.iter in frames:
            assert np.array_equal(bits(sim.positions), bits(np.array(frames[sim.iter]))), sim.iter
            seen.append(sim.iter)

    sim.add_callback(frame, iter_period=50, init_run=True)
    sim.run(2000)
    assert seen == sorted(frames)


def test_get_set_roundtrip():
    sim = rheodem.Simulation(str(CHAIN))
    sim.run(3)
    for name in ("positions", "velocities", "spins"):
        new = getattr(sim, name) * 1.5 + 0.25
        setattr(sim, name, new)
        assert np.array_equal(getattr(sim, name), new), name
    # A non-contiguous view is read by its values.
    p = np.asfortranarray(sim.positions + 1e-3)
    sim.positions = p
    assert np.array_equal(sim.positions, p)
    h = sim.h * 1.01
    sim.h = h
    assert np.array_equal(sim.h, h)
    # velGrad: as in YADE, the new value is applied by the next step's integrator.
    old = sim.vel_grad
    new = np.zeros((3, 3))
    new[0, 2] = 0.02
    sim.vel_grad = new
    assert np.array_equal(sim.vel_grad, old)
    sim.step()
    assert np.array_equal(sim.vel_grad, new)
    sim.dt = 0.01
    assert sim.dt == 0.01
    t = sim.time
    sim.step()
    assert sim.time == t + 0.01
    # Moved bodies move the run: the positions set are those integrated from.
    a = rheodem.Simulation(str(CHAIN))
    b = rheodem.Simulation(str(CHAIN))
    b.positions = b.positions + np.array([0.0, 0.5, 0.0])
    a.run(5)
    b.run(5)
    assert not np.array_equal(a.positions, b.positions - np.array([0.0, 0.5, 0.0]))


def test_bad_input_names_the_field():
    sim = rheodem.Simulation(str(CHAIN))
    with pytest.raises(ValueError, match=r"positions: expected shape \(3, 3\), got \(3,\)"):
        sim.positions = np.zeros(3)
    with pytest.raises(ValueError, match=r"velocities: expected shape \(3, 3\), got \(2, 3\)"):
        sim.velocities = np.zeros((2, 3))
    with pytest.raises(TypeError, match=r"spins: expected dtype float64, got int64"):
        sim.spins = np.zeros((3, 3), dtype=np.int64)
    with pytest.raises(TypeError, match=r"positions: expected a numpy.ndarray of float64 with shape \(3, 3\), got list"):
        sim.positions = [[0.0] * 3] * 3
    with pytest.raises(ValueError, match=r"vel_grad: expected shape \(3, 3\), got \(2, 2\)"):
        sim.vel_grad = np.zeros((2, 2))
    with pytest.raises(TypeError, match=r"h: expected dtype float64, got float32"):
        sim.h = np.eye(3, dtype=np.float32)
    with pytest.raises(ValueError, match=r"h: the cell vectors .* positive volume"):
        sim.h = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"h: smallest width 2 must exceed twice the interaction range 2\*4.4"):
        sim.h = np.eye(3) * 2.0
    bad = sim.positions
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"positions: non-finite value NaN at \[1, 2\]"):
        sim.positions = bad
    with pytest.raises(ValueError, match=r"dt: must be finite and > 0"):
        sim.dt = -1.0
    with pytest.raises(TypeError, match=r"function: expected a callable"):
        sim.add_callback(3, iter_period=1)
    with pytest.raises(ValueError, match=r"give at least one period"):
        sim.add_callback(lambda: None)
    with pytest.raises(ValueError, match=r"iter_period: must be >= 0"):
        sim.add_callback(lambda: None, iter_period=-2)
    # Nothing was changed by the refused calls.
    fresh = rheodem.Simulation(str(CHAIN))
    for name in ("positions", "velocities", "spins", "h", "vel_grad"):
        assert np.array_equal(getattr(sim, name), getattr(fresh, name)), name


def test_bad_files_raise(tmp_path):
    with pytest.raises(OSError, match="no_such.toml"):
        rheodem.Simulation(str(tmp_path / "no_such.toml"))
    scene = tmp_path / "scene.toml"
    scene.write_text(CHAIN.read_text().replace("[law]", "[law]\nbogus = 1"))
    (tmp_path / "initial.csv").write_text((CHAIN.parent / "initial.csv").read_text())
    with pytest.raises(ValueError, match="bogus"):
        rheodem.Simulation(str(scene))
    with pytest.raises(OSError, match="checkpoint.bin"):
        rheodem.Simulation.load(str(tmp_path / "empty"))


def step_starts(scene, n):
    """(iter, time) at the start of each of the first n steps, stepping one at a time."""
    sim = rheodem.Simulation(str(scene))
    starts = []
    for _ in range(n):
        starts.append((sim.iter, sim.time))
        sim.step()
    return starts


def yade_periodic(starts, iter_period=0, virt_period=0.0, init_run=False):
    """The steps at which YADE's PeriodicEngine (a PyRunner) runs, from its rule."""
    fired, last_iter, last_time, done = [], 0, 0.0, 0
    for it, t in starts:
        if (iter_period > 0 and it - last_iter >= iter_period) or (virt_period > 0 and t - last_time >= virt_period):
            last_iter, last_time, done = it, t, done + 1
            fired.append((it, t))
        elif done == 0:
            last_iter, last_time, done = it, t, 1
            if init_run:
                fired.append((it, t))
    return fired


@pytest.mark.parametrize(
    "scene, kwargs",
    [
        (CHAIN, dict(iter_period=10)),
        (CHAIN, dict(iter_period=7, init_run=True)),
        (CHAIN, dict(virt_period=0.1)),
        (STEPPER, dict(virt_period=1.0, init_run=True)),
    ],
)
def test_callback_periods(scene, kwargs):
    n = 60
    expected = yade_periodic(step_starts(scene, n), **kwargs)
    sim = rheodem.Simulation(str(scene))
    got = []
    sim.add_callback(lambda: got.append((sim.iter, sim.time)), **kwargs)
    sim.run(n // 2)
    sim.run(n - n // 2)  # a run in two calls schedules as one
    assert got == expected
    assert len(got) >= 4
    # Outside a callback, O.iter is the steps done.
    assert sim.iter == n


def test_callbacks_order_removal_and_errors():
    sim = rheodem.Simulation(str(CHAIN))
    log = []
    a = sim.add_callback(lambda: log.append("a"), iter_period=2)
    sim.add_callback(lambda: log.append("b"), iter_period=2)
    sim.run(5)
    assert log == ["a", "b", "a", "b"]
    assert sim.remove_callback(a) and not sim.remove_callback(a)

    def fail():
        if sim.iter == 8:
            raise RuntimeError("stop here")

    sim.add_callback(fail, iter_period=1)
    with pytest.raises(RuntimeError, match="stop here"):
        sim.run(100)
    # The step the callback ran after is complete, as in YADE.
    assert sim.iter == 9


def test_callback_changes_vel_grad_like_a_pyrunner():
    """A PyRunner that switches O.cell.velGrad after 20 steps, ported as a callback."""
    sim = rheodem.Simulation(str(CHAIN))
    stop = np.zeros((3, 3))

    def switch():
        if sim.iter == 20:
            sim.vel_grad = stop

    sim.add_callback(switch, iter_period=1)
    sim.run(21)
    assert sim.vel_grad[0, 1] == 0.01  # set after step 20's integrator: pending
    sim.run(1)
    assert not sim.vel_grad.any()


@pytest.mark.parametrize("scene", [SHEAR64, STEPPER])
def test_save_load_bitwise(scene, tmp_path):
    n = 150
    whole = rheodem.Simulation(str(scene))
    whole.run(2 * n)
    half = rheodem.Simulation(str(scene))
    half.run(n)
    half.save(str(tmp_path / "cp"))
    resumed = rheodem.Simulation.load(str(tmp_path / "cp"))
    assert (resumed.iter, resumed.time, resumed.dt) == (half.iter, half.time, half.dt)
    resumed.run(n)
    for name in ("positions", "velocities", "spins", "forces", "h"):
        assert np.array_equal(bits(getattr(resumed, name)), bits(getattr(whole, name))), name
    assert (resumed.iter, resumed.time, resumed.dt) == (whole.iter, whole.time, whole.dt)
    for a, b in zip(resumed.total_stresses(), whole.total_stresses()):
        assert np.array_equal(bits(a), bits(b))
    # The run really moved: the test would see a resume that did nothing.
    assert not np.array_equal(half.positions, whole.positions)


AXES = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"]


def matrix(row, prefix):
    return np.array([row[f"{prefix}_{a}"] for a in AXES]).reshape(3, 3)


@pytest.mark.parametrize(
    "scene, parts",
    [(LATTICE, {"nc", "sc", "nl", "sl", "kin"}), (STEPPER, {"nl", "sl", "kin"})],  # STEPPER: no contact
)
def test_total_stresses_equal_timeseries(scene, parts, rheodem_bin, tmp_path):
    """getTotalStresses from a callback at every step (the recorder's PyRunner: iterPeriod =
    record_every, initRun) equals every row `rheodem run` writes, bit for bit."""
    rows = rheodem_run(rheodem_bin, scene, tmp_path)
    sim = rheodem.Simulation(str(scene))
    got = []

    def record():
        nc, sc, nl, sl, npot = sim.total_stresses()
        got.append((sim.iter, sim.time, sim.dt, nc, sc, nl, sl, npot, sim.kinetic_stress(), sim.h, sim.trsf))

    sim.add_callback(record, iter_period=1, init_run=True)
    sim.run(len(rows))
    assert len(got) == len(rows)
    nonzero = set()
    for k, (row, (it, t, dt, nc, sc, nl, sl, npot, kin, h, trsf)) in enumerate(zip(rows, got)):
        assert (it, t) == (row["step"], row["time"])
        # O.dt in a PyRunner after the time stepper is the next step's dt (the column has the
        # step's own).
        if k + 1 < len(rows):
            assert dt == rows[k + 1]["dt"]
        for prefix, m in (("nc", nc), ("sc", sc), ("nl", nl), ("sl", sl), ("kin", kin), ("h", h), ("trsf", trsf)):
            assert np.array_equal(bits(m), bits(matrix(row, prefix))), (it, prefix)
            if m.any():
                nonzero.add(prefix)
        assert not npot.any()
    # The parts the scene has were exercised somewhere in the run.
    assert parts <= nonzero
    # And outside a callback, after run(n), they are those of the last step.
    last = rows[-1]
    assert np.array_equal(bits(sim.total_stresses()[0]), bits(matrix(last, "nc")))


def test_interactions_arrays():
    sim = rheodem.Simulation(str(LATTICE))
    sim.run(200)
    inter = sim.interactions()
    m = sim.interaction_count
    assert inter["ids"].shape == (m, 2) and inter["ids"].dtype == np.int64
    assert np.all(inter["ids"][:, 0] < inter["ids"][:, 1])
    keys = [tuple(k) for k in inter["ids"]]
    assert keys == sorted(keys)
    for name in ("u", "ue", "kn", "ks", "cn", "cs"):
        assert inter[name].shape == (m,) and np.all(np.isfinite(inter[name])), name
    for name in ("normal_force", "shear_force", "normal_contact_force", "normal_lubrication_force"):
        assert inter[name].shape == (m, 3), name
    assert inter["contact"].dtype == np.bool_ and inter["contact"].any()
    # The force is its parts' sum, and contact means u below the asperity height 2 eps a.
    assert np.allclose(inter["normal_force"], inter["normal_contact_force"] + inter["normal_lubrication_force"], rtol=1e-12, atol=0)
    # One pair, in either order, is the row of the arrays.
    i, j = keys[0]
    one = sim.interaction(j, i)
    assert one["ids"] == (i, j) and one["u"] == inter["u"][0] and one["contact"] == inter["contact"][0]
    assert np.array_equal(one["normal_force"], inter["normal_force"][0])
    assert sim.interaction(0, 10**6) is None
    # The summed stress is the interactions' forces times their branch vectors over the volume.
    p = sim.positions
    branch = p[inter["ids"][:, 1]] + inter["cell_dist"] @ sim.h.T - p[inter["ids"][:, 0]]
    nc = np.einsum("ki,kj->ij", inter["normal_contact_force"], branch) / sim.volume
    assert np.allclose(sim.total_stresses()[0], nc, rtol=1e-10, atol=1e-14 * abs(nc).max())
    assert math.isfinite(sim.volume)


def body_stress_of(sim, inter, at, forces):
    """getStressForEachBody's formula in numpy, with ScGeom's contact point at positions `at`."""
    r, now = sim.radii, sim.positions
    i, j = inter["ids"][:, 0], inter["ids"][:, 1]
    shift = inter["cell_dist"] @ sim.h.T
    branch = at[j] + shift - at[i]
    dist = np.linalg.norm(branch, axis=1)
    normal = branch / dist[:, None]
    depth = r[i] + r[j] - dist
    cp = at[i] + normal * (r[i] - 0.5 * depth)[:, None]
    l1 = (cp - now[i]) * (3 / (4 * np.pi * r[i] ** 3))[:, None]
    l2 = (cp - (now[j] + shift)) * (3 / (4 * np.pi * r[j] ** 3))[:, None]
    out = np.zeros((len(sim), 3, 3))
    np.add.at(out, i, np.einsum("ka,kb->kab", forces, l1))
    np.add.at(out, j, -np.einsum("ka,kb->kab", forces, l2))
    return out


def test_stress_for_each_body(tmp_path):
    """getStressForEachBody: per body, F ⊗ (contact point − centre)·3/(4πr³), the contact point
    that of the step's geometry (its start positions); volume-weighted, it sums to
    getTotalStresses."""
    sim = rheodem.Simulation(str(LATTICE))
    sim.run(199)
    start = sim.positions  # where step 199 computes its forces
    sim.step()
    per_body = sim.stress_for_each_body()
    assert len(per_body) == 4 and all(s.shape == (len(sim), 3, 3) for s in per_body)
    volume_weights = 4.0 / 3.0 * np.pi * sim.radii**3
    for part, total in zip(per_body, sim.total_stresses()):
        summed = np.einsum("b,bij->ij", volume_weights, part) / sim.volume
        assert np.allclose(summed, total, rtol=1e-9, atol=1e-12 * abs(total).max())
    # The same from the interactions in numpy, with the contact point of the step's start; the
    # positions after the step would give another one.
    inter = sim.interactions()
    f = inter["normal_contact_force"]
    right = body_stress_of(sim, inter, start, f)
    wrong = body_stress_of(sim, inter, sim.positions, f)
    assert abs(right).max() > 0
    err_right, err_wrong = abs(per_body[0] - right).max(), abs(per_body[0] - wrong).max()
    assert err_right < 1e-9 * abs(right).max() and err_right < 1e-3 * err_wrong
    # After load the start positions are unknown until a step has run.
    sim.save(str(tmp_path))
    loaded = rheodem.Simulation.load(str(tmp_path))
    with pytest.raises(rheodem.RheodemError, match="run a step after load"):
        loaded.stress_for_each_body()
    loaded.step()
    assert loaded.stress_for_each_body()[0].shape == (len(sim), 3, 3)


def test_several_materials(rheodem_bin, tmp_path):
    """A scene with [[materials]] loads with each body's material id and density, and steps to
    the bits of `rheodem run`, also across a save and load half way (`O.save`/`O.load`)."""
    scene = SMALL / "r64_phi062_materials3_shear_compress" / "scene.toml"
    rheodem_run(rheodem_bin, scene, tmp_path / "cli")
    frames = {}
    for line in (tmp_path / "cli" / "trajectory.csv").read_text().splitlines()[1:]:
        f = line.split(",")
        frames.setdefault(int(f[0]), []).append([float(x) for x in f[2:5]])
    sim = rheodem.Simulation(str(scene))
    ids = sim.material_ids
    assert ids.dtype == np.int64 and ids.tolist() == [k % 3 for k in range(64)]
    density = np.array([5.0, 8.0, 6.5])[ids]
    r = sim.radii
    np.testing.assert_allclose(sim.masses, (4.0 / 3.0) * math.pi * r**3 * density, rtol=1e-15)
    # A one-material scene: every body has id 0.
    assert not rheodem.Simulation(str(CHAIN)).material_ids.any()
    sim.run(400)
    sim.save(str(tmp_path / "ck"))
    again = rheodem.Simulation.load(str(tmp_path / "ck"))
    assert again.material_ids.tolist() == ids.tolist()
    seen = []

    def frame():
        if again.iter in frames:
            assert np.array_equal(bits(again.positions), bits(np.array(frames[again.iter]))), again.iter
            seen.append(again.iter)

    again.add_callback(frame, iter_period=25)
    again.run(600)
    assert seen == [k for k in sorted(frames) if k >= 400]
