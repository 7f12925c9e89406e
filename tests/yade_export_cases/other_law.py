# rheodem test input for yade_scripts/export.py (tests/yade_export.rs): spheres with YADE's
# frictional Cundall-Strack contact instead of the lubrication law, and NewtonIntegrator left at
# YADE's default damping (0.2). Expected refusals: the Ip2, the Law2 and the damping; exit 2,
# nothing written.
O.periodic = True
O.cell.hSize = Matrix3(10, 0, 0, 0, 10, 0, 0, 0, 10)
O.bodies.append([sphere((2, 2, 2), 1.0), sphere((4.1, 2, 2), 1.0)])
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(),
]
O.dt = 1e-3
O.run(100, True)
