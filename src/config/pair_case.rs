//! The pair case file (TOML), read by `rheodem pair` and by `yade_scripts/pair.py`.
//!
//! ```toml
//! [case]
//! dt = 1.0e-3              # time step [s]
//! steps = 400              # total steps = sum of the motion segments
//! detection_factor = 2.0   # Bo1 aabbEnlargeFactor = Ig2 interactionDetectionFactor (default 1)
//! [law]                    # Ip2 + Law2 attributes, snake_case of YADE's names, YADE's defaults
//! eta = 1.0                # viscosity [Pa·s]
//! eps = 1.0e-3             # roughness [-]
//! keps = 1.0               # asperity stiffness / kn [-]
//! resolution = 0           # 0, 1, 2 or 3
//! theta = 0.55
//! max_sub_steps = 4
//! solution_tol = 1.0e-8
//! max_iter = 30
//! max_dist = 2.0           # MaxDist [a]
//! tangential = true        # activateTangencialLubrication
//! twist = true
//! roll = true
//! [[sphere]]               # exactly two; young/poisson/density/friction_angle default to FrictMat's
//! radius = 1.0
//! position = [0.0, 0.0, 0.0]
//! [[motion]]               # consecutive segments of imposed velocities (default zero)
//! steps = 200
//! velocity = [[0.0, 0.0, 0.0], [-1.0e-3, 0.0, 0.0]]
//! angular_velocity = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
//! [cell]                   # optional: periodic; columns of h are the cell vectors (YADE hSize)
//! h = [[10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [0.0, 0.0, 10.0]]
//! vel_grad = [[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
//! ```

use super::reader::{parse_toml, TableReader};
use crate::error::ConfigError;
use crate::law::{FluidParams, LubricationLaw, Material, Resolution};
use crate::vec3::{Mat3, Vec3};

/// One sphere of a pair case.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereSpec {
    /// Radius \[m\].
    pub radius: f64,
    /// Material.
    pub material: Material,
    /// Initial position \[m\].
    pub position: Vec3,
}

/// A segment of prescribed motion.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionSegment {
    /// Number of steps it lasts.
    pub steps: u64,
    /// Velocities of spheres 1 and 2 [m/s].
    pub velocity: [Vec3; 2],
    /// Angular velocities of spheres 1 and 2 [rad/s].
    pub angular_velocity: [Vec3; 2],
}

/// A periodic cell for the pair.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSpec {
    /// Cell vectors as columns \[m\].
    pub h: Mat3,
    /// Velocity gradient [1/s].
    pub vel_grad: Mat3,
}

/// A whole pair case.
#[derive(Debug, Clone, PartialEq)]
pub struct PairCase {
    /// Time step \[s\].
    pub dt: f64,
    /// Total number of steps.
    pub steps: u64,
    /// Detection factor (collider enlargement = Ig2 detection factor).
    pub detection_factor: f64,
    /// Fluid parameters of Ip2.
    pub fluid: FluidParams,
    /// Law2 parameters.
    pub law: LubricationLaw,
    /// The two spheres.
    pub spheres: [SphereSpec; 2],
    /// The motion segments.
    pub motion: Vec<MotionSegment>,
    /// The periodic cell, if any.
    pub cell: Option<CellSpec>,
}

fn positive(field: String, x: f64) -> Result<f64, ConfigError> {
    if x > 0. {
        Ok(x)
    } else {
        Err(ConfigError::new(field, x.to_string(), "must be > 0"))
    }
}

fn non_negative(field: String, x: f64) -> Result<f64, ConfigError> {
    if x >= 0. {
        Ok(x)
    } else {
        Err(ConfigError::new(field, x.to_string(), "must be >= 0"))
    }
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn m3(rows: [[f64; 3]; 3]) -> Mat3 {
    Mat3::from_fn(|i, j| rows[i][j])
}

/// Keys of the `[law]` table.
pub const LAW_KEYS: &[&str] = &[
    "eta",
    "eps",
    "keps",
    "resolution",
    "theta",
    "max_sub_steps",
    "solution_tol",
    "max_iter",
    "max_dist",
    "tangential",
    "twist",
    "roll",
];

/// Read the `[law]` table: Ip2's fluid parameters and Law2's settings. `smooth_ok`: whether
/// `eps = 0` (smooth spheres, never an asperity contact: YADE's `checkLubrication.py`) is
/// accepted (scene files), or `eps` must be > 0 (pair cases, suspensions, whose time step
/// scales with ln(1/(2 eps))).
pub fn read_law(
    t: &mut TableReader,
    smooth_ok: bool,
) -> Result<(FluidParams, LubricationLaw), ConfigError> {
    let d = LubricationLaw::default();
    let fd = FluidParams::default();
    let eta = non_negative(t.field("eta"), t.f64_or("eta", fd.eta)?)?;
    let eps = t.f64_or("eps", fd.eps)?;
    let eps = if smooth_ok {
        non_negative(t.field("eps"), eps)?
    } else {
        positive(t.field("eps"), eps)?
    };
    let keps = positive(t.field("keps"), t.f64_or("keps", fd.keps)?)?;
    let res = t.i64_or("resolution", d.resolution as i64)?;
    let resolution = Resolution::from_index(res).ok_or_else(|| {
        ConfigError::new(
            t.field("resolution"),
            res.to_string(),
            "must be 0, 1, 2 or 3",
        )
    })?;
    let theta = t.f64_or("theta", d.theta)?;
    if !(theta > 0. && theta <= 1.) {
        return Err(ConfigError::new(
            t.field("theta"),
            theta.to_string(),
            "must be in (0, 1]",
        ));
    }
    let max_sub_steps = t.i64_or("max_sub_steps", d.max_sub_steps as i64)?;
    if !(0..=60).contains(&max_sub_steps) {
        return Err(ConfigError::new(
            t.field("max_sub_steps"),
            max_sub_steps.to_string(),
            "must be in 0..=60",
        ));
    }
    let solution_tol = positive(
        t.field("solution_tol"),
        t.f64_or("solution_tol", d.solution_tol)?,
    )?;
    let max_iter = t.i64_or("max_iter", d.max_iter as i64)?;
    if !(1..=100_000).contains(&max_iter) {
        return Err(ConfigError::new(
            t.field("max_iter"),
            max_iter.to_string(),
            "must be in 1..=100000",
        ));
    }
    let max_dist = positive(t.field("max_dist"), t.f64_or("max_dist", d.max_dist)?)?;
    let law = LubricationLaw {
        resolution,
        theta,
        max_sub_steps: max_sub_steps as i32,
        solution_tol,
        max_iter: max_iter as i32,
        max_dist,
        tangential: t.bool_or("tangential", d.tangential)?,
        twist: t.bool_or("twist", d.twist)?,
        roll: t.bool_or("roll", d.roll)?,
    };
    Ok((FluidParams { eta, eps, keps }, law))
}

/// Read a `FrictMat` from a table (YADE's defaults for missing keys).
pub fn read_material(t: &mut TableReader) -> Result<Material, ConfigError> {
    let d = Material::default();
    let young = positive(t.field("young"), t.f64_or("young", d.young)?)?;
    let poisson = t.f64_or("poisson", d.poisson)?;
    if !(poisson > 0. && poisson <= 0.5) {
        return Err(ConfigError::new(
            t.field("poisson"),
            poisson.to_string(),
            "must be in (0, 0.5]",
        ));
    }
    let density = positive(t.field("density"), t.f64_or("density", d.density)?)?;
    let friction_angle = t.f64_or("friction_angle", d.friction_angle)?;
    if !(0.0..std::f64::consts::FRAC_PI_2).contains(&friction_angle) {
        return Err(ConfigError::new(
            t.field("friction_angle"),
            friction_angle.to_string(),
            "must be in [0, pi/2) radians",
        ));
    }
    Ok(Material {
        young,
        poisson,
        density,
        friction_angle,
    })
}

impl PairCase {
    /// Parse and validate a pair case from TOML text.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let root = parse_toml(text)?;
        let r = TableReader::new("", &root);

        let mut r = r.allow_only(&["case", "law", "sphere", "motion", "cell"])?;
        let mut c = r
            .table_req("case")?
            .allow_only(&["dt", "steps", "detection_factor"])?;
        let dt = positive(c.field("dt"), c.f64_req("dt")?)?;
        let steps_i = c.i64_req("steps")?;
        if steps_i < 1 {
            return Err(ConfigError::new(
                c.field("steps"),
                steps_i.to_string(),
                "must be >= 1",
            ));
        }
        let steps = steps_i as u64;
        let detection_factor = c.f64_or("detection_factor", 1.0)?;
        if detection_factor < 1. {
            return Err(ConfigError::new(
                c.field("detection_factor"),
                detection_factor.to_string(),
                "must be >= 1",
            ));
        }
        c.finish()?;

        let (fluid, law) = match r.table_opt("law")? {
            Some(t) => {
                let mut t = t.allow_only(LAW_KEYS)?;
                let v = read_law(&mut t, false)?;
                t.finish()?;
                v
            }
            None => (FluidParams::default(), LubricationLaw::default()),
        };

        let sphere_tables = r.table_array("sphere")?;
        if sphere_tables.len() != 2 {
            return Err(ConfigError::new(
                "sphere",
                format!("{} table(s)", sphere_tables.len()),
                "a pair case needs exactly two [[sphere]] tables",
            ));
        }
        let mut spheres = Vec::with_capacity(2);
        for t in sphere_tables {
            let mut t = t.allow_only(&[
                "radius",
                "position",
                "young",
                "poisson",
                "density",
                "friction_angle",
            ])?;
            let radius = positive(t.field("radius"), t.f64_req("radius")?)?;
            let material = read_material(&mut t)?;
            let position = v3(t.vec3_req("position")?);
            t.finish()?;
            spheres.push(SphereSpec {
                radius,
                material,
                position,
            });
        }
        let spheres: [SphereSpec; 2] = [spheres[0].clone(), spheres[1].clone()];

        let motion_tables = r.table_array("motion")?;
        if motion_tables.is_empty() {
            return Err(ConfigError::new(
                "motion",
                "<missing>",
                "at least one [[motion]] segment is required",
            ));
        }
        let mut motion = Vec::new();
        let mut total = 0u64;
        for t in motion_tables {
            let mut t = t.allow_only(&["steps", "velocity", "angular_velocity"])?;
            let s = t.i64_req("steps")?;
            if s < 1 {
                return Err(ConfigError::new(
                    t.field("steps"),
                    s.to_string(),
                    "must be >= 1",
                ));
            }
            let zero = vec![[0.0; 3]; 2];
            let vel = t
                .vec3_list_opt("velocity", 2)?
                .unwrap_or_else(|| zero.clone());
            let ang = t.vec3_list_opt("angular_velocity", 2)?.unwrap_or(zero);
            t.finish()?;
            total += s as u64;
            motion.push(MotionSegment {
                steps: s as u64,
                velocity: [v3(vel[0]), v3(vel[1])],
                angular_velocity: [v3(ang[0]), v3(ang[1])],
            });
        }
        if total != steps {
            return Err(ConfigError::new(
                "motion[*].steps",
                total.to_string(),
                format!("the segments must sum to case.steps = {steps}"),
            ));
        }

        let cell = match r.table_opt("cell")? {
            Some(t) => {
                let mut t = t.allow_only(&["h", "vel_grad"])?;
                let h = m3(t
                    .mat3_opt("h")?
                    .ok_or_else(|| ConfigError::new(t.field("h"), "<missing>", "is required"))?);
                let vel_grad = m3(t.mat3_opt("vel_grad")?.unwrap_or([[0.0; 3]; 3]));
                let vol = crate::vec3::det(&h);
                if vol.is_nan() || vol <= 0. {
                    return Err(ConfigError::new(
                        t.field("h"),
                        format!("det = {vol}"),
                        "must have a positive volume",
                    ));
                }
                t.finish()?;
                Some(CellSpec { h, vel_grad })
            }
            None => None,
        };
        r.finish()?;

        let case = PairCase {
            dt,
            steps,
            detection_factor,
            fluid,
            law,
            spheres,
            motion,
            cell,
        };
        case.check_overlap()?;
        Ok(case)
    }

    /// Reject spheres that start overlapping by more than the smaller radius: no physical state
    /// of the law starts there (YADE would loop on "minimal sub-step reached").
    fn check_overlap(&self) -> Result<(), ConfigError> {
        let [s1, s2] = &self.spheres;
        let mut p2 = s2.position;
        if let Some(c) = &self.cell {
            let cell = crate::engine::cell::PeriodicCell::new(c.h, c.vel_grad);
            p2 += cell.shift_pos(&cell.nearest_image(&s1.position, &s2.position));
        }
        let dist = (p2 - s1.position).norm();
        let overlap = s1.radius + s2.radius - dist;
        if overlap > s1.radius.min(s2.radius) {
            return Err(ConfigError::new(
                "sphere[1].position",
                format!("{:?}", [s2.position.x, s2.position.y, s2.position.z]),
                format!("overlaps sphere[0] by {overlap}, more than a radius"),
            ));
        }
        Ok(())
    }

    /// The motion segment in force at step `k`.
    pub fn segment_at(&self, k: u64) -> &MotionSegment {
        let mut end = 0;
        for s in &self.motion {
            end += s.steps;
            if k < end {
                return s;
            }
        }
        self.motion.last().expect("validated: at least one segment")
    }
}
