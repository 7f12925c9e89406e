# rheodem — the scene file's keys and the YADE attributes they stand for.
# SPDX-License-Identifier: GPL-2.0-or-later
#
# Shared by yade_scripts/run.py (scene -> YADE objects) and yade_scripts/export.py (YADE objects
# -> scene), so the two directions cannot drift apart. Plain Python: importable without YADE.
# docs/scene-format.md is the spec.

TOP_KEYS = ["cell", "material", "materials", "law", "particles", "run"]
CELL_KEYS = ["periodic", "h", "vel_grad", "homo_deform", "flip"]
# The keys only a periodic cell takes (`periodic = false` refuses them).
PERIODIC_CELL_KEYS = ["h", "vel_grad", "homo_deform", "flip"]
MATERIAL_KEYS = ["young", "poisson", "density", "friction_angle"]
# One [[materials]] table: a FrictMat with its Material.id, which the particle file's
# MATERIAL_COLUMN names.
MATERIALS_KEYS = ["id"] + MATERIAL_KEYS
PARTICLE_KEYS = ["file"]
RUN_KEYS = [
    "dt",
    "steps",
    "record_every",
    "trajectory_every",
    "timestepper",
    "integrator",
    "interactions_until",
    "gravity",
    "sum_order",
    "verlet_dist",
]
TIMESTEPPER_KEYS = ["safety", "visc_el", "every", "default_dt", "max_dt", "first_dt"]
BASE_COLUMNS = ["id", "x", "y", "z", "radius"]
VEL_COLUMNS = ["vx", "vy", "vz", "wx", "wy", "wz"]
BLOCKED_COLUMN = "blocked"
MATERIAL_COLUMN = "material"
DOF_LETTERS = "xyzXYZ"

# [material] key -> FrictMat attribute.
MATERIAL_ATTRS = [
    ("young", "young"),
    ("poisson", "poisson"),
    ("density", "density"),
    ("friction_angle", "frictionAngle"),
]

# [law] key -> (YADE object, attribute). "Ig2" is Ig2_Sphere_Sphere_ScGeom (whose
# interactionDetectionFactor is also Bo1_Sphere_Aabb.aabbEnlargeFactor), "Ip2" is
# Ip2_FrictMat_FrictMat_LubricationPhys, "Law2" is Law2_ScGeom_ImplicitLubricationPhys.
LAW_ATTRS = [
    ("detection_factor", "Ig2", "interactionDetectionFactor"),
    ("eta", "Ip2", "eta"),
    ("eps", "Ip2", "eps"),
    ("keps", "Ip2", "keps"),
    ("resolution", "Law2", "resolution"),
    ("theta", "Law2", "theta"),
    ("max_sub_steps", "Law2", "maxSubSteps"),
    ("solution_tol", "Law2", "SolutionTol"),
    ("max_iter", "Law2", "MaxIter"),
    ("max_dist", "Law2", "MaxDist"),
    ("tangential", "Law2", "activateTangencialLubrication"),
    ("twist", "Law2", "activateTwistLubrication"),
    ("roll", "Law2", "activateRollLubrication"),
]
LAW_KEYS = [k for k, _, _ in LAW_ATTRS]

# [run.timestepper] key -> GlobalStiffnessTimeStepper attribute (first_dt is O.dt before the run).
TIMESTEPPER_ATTRS = [
    ("safety", "timestepSafetyCoefficient"),
    ("visc_el", "viscEl"),
    ("every", "timeStepUpdateInterval"),
    ("default_dt", "defaultDt"),
    ("max_dt", "maxDt"),
]
