# rheodem test input for yade_scripts/export.py (tests/yade_export.rs): four spheres of three
# FrictMat materials that differ in young, poisson, density and frictionAngle, two of them in
# O.materials (ids 0 and 1) and one given to utils.sphere only (id -1), in a sheared periodic cell.
# The export must write three [[materials]] and a material column, and both engines must run it.
O.periodic = True
O.cell.hSize = Matrix3(9, 0, 0, 0, 9, 0, 0, 0, 9)
m0 = O.materials.append(FrictMat(young=1.0, poisson=0.3, density=5.0, frictionAngle=0.0))
m1 = O.materials.append(FrictMat(young=2.5, poisson=0.2, density=8.0, frictionAngle=0.4))
loose = FrictMat(young=0.7, poisson=0.4, density=6.0, frictionAngle=0.6)
O.bodies.append(
    [
        sphere((1.5, 2.0, 3.0), 1.0, material=m0),
        sphere((3.55, 2.1, 3.0), 0.95, material=m1),
        sphere((5.55, 2.3, 3.1), 1.05, material=loose),
        sphere((3.5, 4.2, 3.0), 1.1, material=m1),
    ]
)
O.cell.velGrad = Matrix3(0, 0.01, 0, 0, 0, 0, 0, 0, 0)
O.bodies[0].state.vel = Vector3(0.05, 0.0, 0.01)
O.bodies[2].state.angVel = Vector3(0.0, 0.0, 0.03)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=1.5)]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=1.5)],
        [Ip2_FrictMat_FrictMat_LubricationPhys(eta=1.0, eps=1e-3, keps=1.0)],
        [Law2_ScGeom_ImplicitLubricationPhys(MaxDist=1.5)],
    ),
    NewtonIntegrator(damping=0),
]
O.dt = 0.02
O.run(400, True)
