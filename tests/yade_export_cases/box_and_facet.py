# rheodem test input for yade_scripts/export.py (tests/yade_export.rs): the lubrication law with a
# box and a facet among the spheres. Expected refusals (5 lines): the Box and Facet bound functors,
# the facet-sphere geometry functor, the Box shape and the Facet shape; exit 2, nothing written.
O.periodic = True
O.cell.hSize = Matrix3(10, 0, 0, 0, 10, 0, 0, 0, 10)
mat = O.materials.append(FrictMat(young=1.0, poisson=0.3, density=1.0, frictionAngle=0.0))
O.bodies.append([sphere((2, 2, 2), 1.0, material=mat), sphere((4.1, 2, 2), 1.0, material=mat)])
O.bodies.append(box((5, 5, 5), (1, 1, 1), material=mat))
O.bodies.append(facet([(0, 0, 8), (3, 0, 8), (0, 3, 8)], material=mat))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=1.5), Bo1_Box_Aabb(), Bo1_Facet_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=1.5), Ig2_Facet_Sphere_ScGeom()],
        [Ip2_FrictMat_FrictMat_LubricationPhys(eta=1.0, eps=1e-3)],
        [Law2_ScGeom_ImplicitLubricationPhys()],
    ),
    NewtonIntegrator(damping=0.0),
]
O.dt = 1e-3
O.run(100, True)
