"""Ports of YADE's own checks of this law, scripts/checks-and-tests/checks/checkLubrication.py
and checkLubricationWithRoughness.py: a sphere sediments under gravity onto a fixed one, and
their PyRunner `check()` (every 10000 steps of O.run(100000)) asserts that the lubricated gap
follows the analytic law u(t) = a exp(-8/9 t / tau_c), bounded below by the asperity contact,
to m_tol = 1e-5. Here the scene is the scripts' (the same engines, material and law settings)
and check() runs as a callback with the same period and YADE's own criterion.

The scene is aperiodic, as the scripts' (O.periodic = False: `[cell] periodic = false`), and
checkLubrication.py's has no roughness (eps = 0).
"""

import math

import pytest

import rheodem

# The scripts' parameters.
M_DENSITY = 1000
M_RADIUS = 0.01
M_VISCOSITY = 100
M_GRAVITY = -1
M_TAUC = -M_VISCOSITY / (M_RADIUS * M_DENSITY * M_GRAVITY)
M_TOL = 1e-5


def write_scene(directory, roughness):
    """The scripts' scene as a rheodem scene file."""
    eps = float(roughness)
    # CohFrictMat(density, young=1e9, poisson=0.3, frictionAngle=radians(60)): Ip2_FrictMat_
    # FrictMat_LubricationPhys reads it as the FrictMat it derives from.
    scene = f"""
[cell]
periodic = false         # O.periodic = False

[material]
young = 1e9
poisson = 0.3
density = {M_DENSITY!r}
friction_angle = {math.radians(60)!r}

[law]
detection_factor = 3.0   # Bo1_Sphere_Aabb(aabbEnlargeFactor=3), Ig2(interactionDetectionFactor=3)
eta = {float(M_VISCOSITY)!r}
eps = {eps!r}
tangential = true        # activateTangencialLubrication
twist = true             # activateTwistLubrication
roll = true              # activateRollLubrication
theta = 1.0
resolution = 2
max_dist = 50.0          # MaxDist
solution_tol = 1e-10     # SolutionTol
max_iter = 100           # MaxIter

[particles]
file = "spheres.csv"

[run]
dt = 1e-5                # O.dt; GlobalStiffnessTimeStepper(active=0) leaves it
steps = 100000
gravity = [0.0, {float(M_GRAVITY)!r}, 0.0]
"""
    (directory / "scene.toml").write_text(scene)
    # sphere((0, 0, 0), fixed=True) and sphere((0, 3 a, 0)).
    (directory / "spheres.csv").write_text(
        "id,x,y,z,radius,vx,vy,vz,wx,wy,wz,blocked\n"
        f"0,0.0,0.0,0.0,{M_RADIUS!r},0,0,0,0,0,0,xyzXYZ\n"
        f"1,0.0,{3 * M_RADIUS!r},0.0,{M_RADIUS!r},0,0,0,0,0,0,\n"
    )
    return directory / "scene.toml"


@pytest.mark.parametrize("roughness", [0.0, 1e-2], ids=["checkLubrication", "checkLubricationWithRoughness"])
def test_yade_check_lubrication(roughness, tmp_path):
    sim = rheodem.Simulation(str(write_scene(tmp_path, roughness)))
    checked = []

    def check():
        # O.interactions.has(1, 0) and isReal
        ph = sim.interaction(1, 0)
        if ph is not None:
            u = ph["u"]
            u_ = M_RADIUS * math.exp(-8 / 9 * sim.time / M_TAUC)
            ul = M_RADIUS * roughness * 2 + 4.0 / 3.0 * math.pi * M_RADIUS**3 * M_DENSITY * M_GRAVITY / ph["kn"]
            u_ = max(u_, ul)  # Take roughness into account
            if abs(u - u_) > M_TOL:
                raise AssertionError(f"The moving body should be at position {u_:.5e} and is at position {u:.5e}")
            checked.append((sim.iter, u, u_, ph["contact"]))

    sim.add_callback(check, iter_period=10000)  # PyRunner(command='check()', iterPeriod=10000)
    sim.run(100000)  # O.run(100000, True)
    # The PyRunner's steps, each with the interaction there to check.
    assert [c[0] for c in checked] == list(range(10000, 100000, 10000))
    assert not any(c[3] for c in checked)
    # The sphere did sediment: the gap closed by 8 % over the run, as the law says.
    assert checked[-1][1] < 0.93 * M_RADIUS
    # The fixed sphere stayed where it was.
    assert not sim.positions[0].any()
