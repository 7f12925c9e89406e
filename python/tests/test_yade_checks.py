"""YADE's own checks of this law, scripts/checks-and-tests/checks/checkLubrication.py and
checkLubricationWithRoughness.py, ported with yade_scripts/export.py and the Python front: a
sphere sediments under gravity onto a fixed one, and their PyRunner `check()` (every 10000 steps
of O.run(100000)) asserts that the lubricated gap follows the analytic law
u(t) = a exp(-8/9 t / tau_c), bounded below by the asperity contact, to m_tol = 1e-5.

The scene is the committed export, reference/yade_examples/NAME/scene.toml (reference/
yade_examples/README.md has the command), and the criterion is the script's own: its parameters
and its `check()` function are taken from the committed copy of the script
(reference/yade_examples/NAME/NAME.py, verbatim as Debian's yade 2023.02a ships it) and run as a
callback with the PyRunner's period, with a stand-in for the few YADE objects `check()` reads
(O.interactions.has, isReal, phys.u, phys.ue, phys.kn, O.time, YadeCheckError).
"""

import ast
import tomllib
from types import SimpleNamespace

import pytest

import rheodem

from conftest import REPO

EXAMPLES = REPO / "reference" / "yade_examples"


class YadeCheckError(AssertionError):
    """YADE's exception of a failed check (raised by the script's check())."""


class _Interactions:
    """`O.interactions` as check() reads it: has(i, j), then [i, j].isReal and .phys."""

    def __init__(self, sim):
        self.sim = sim

    def has(self, i, j):
        return self.sim.interaction(i, j) is not None

    def __getitem__(self, ij):
        ph = self.sim.interaction(*ij)
        return SimpleNamespace(isReal=ph is not None, phys=SimpleNamespace(**ph) if ph else None)


class _Omega:
    """`O` as check() reads it."""

    def __init__(self, sim):
        self.sim = sim
        self.interactions = _Interactions(sim)

    @property
    def time(self):
        return self.sim.time


def script_check(script, sim):
    """The script's parameters (every statement before `def check`) and its `check()`, executed
    from the script's own text with `O` standing for `sim`. Returns the namespace."""
    tree = ast.parse(script.read_text(), str(script))
    body = []
    for node in tree.body:
        body.append(node)
        if isinstance(node, ast.FunctionDef) and node.name == "check":
            break
    else:
        raise AssertionError(f"{script} has no check()")
    ns = {"O": _Omega(sim), "YadeCheckError": YadeCheckError}
    exec(compile(ast.Module(body=body, type_ignores=[]), str(script), "exec"), ns)
    return ns


@pytest.mark.parametrize("name", ["checkLubrication", "checkLubricationWithRoughness"])
def test_yade_check_lubrication(name):
    scene = EXAMPLES / name / "scene.toml"
    # The export is the script's scene: aperiodic, and checkLubrication.py's has no roughness.
    with open(scene, "rb") as f:
        cfg = tomllib.load(f)
    assert cfg["cell"]["periodic"] is False
    sim = rheodem.Simulation(str(scene))
    ns = script_check(EXAMPLES / name / f"{name}.py", sim)
    assert cfg["law"]["eps"] == ns["m_roughness"]
    assert cfg["run"]["dt"] == 1e-5 and cfg["run"]["steps"] == 100000
    # The script's PyRunner, as the export listed it.
    pyrunners = (EXAMPLES / name / "pyrunners.txt").read_text()
    assert "PyRunner: command='check()' iterPeriod=10000" in pyrunners
    checked = []

    def check():
        ns["check"]()  # raises YadeCheckError as YADE's check() does
        ph = sim.interaction(1, 0)
        if ph is not None:
            checked.append((sim.iter, ph["u"], ph["contact"]))

    sim.add_callback(check, iter_period=10000)  # PyRunner(command='check()', iterPeriod=10000)
    sim.run(cfg["run"]["steps"])  # O.run(100000, True)
    # The PyRunner's steps, each with the interaction there to check.
    assert [c[0] for c in checked] == list(range(10000, 100000, 10000))
    assert not any(c[2] for c in checked)
    # The sphere did sediment: the gap closed by 8 % over the run, as the law says.
    radius = ns["m_radius"]
    assert checked[-1][1] < 0.93 * radius
    # The fixed sphere stayed where it was.
    assert not sim.positions[0].any()


def test_yade_check_fails_on_a_wrong_gap():
    """The script's criterion, run this way, can fail: with the gap's law off by 2e-5 (twice
    m_tol) the same check() raises YadeCheckError at its first call."""
    name = "checkLubrication"
    sim = rheodem.Simulation(str(EXAMPLES / name / "scene.toml"))
    ns = script_check(EXAMPLES / name / f"{name}.py", sim)
    ns["m_radius"] = ns["m_radius"] + 2 * ns["m_tol"]
    sim.add_callback(ns["check"], iter_period=10000)
    with pytest.raises(YadeCheckError, match="should be at position"):
        sim.run(20000)
    assert sim.iter == 10001
