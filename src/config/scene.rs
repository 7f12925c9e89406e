//! Scene files for many-body runs (`docs/scene-format.md`): cell, material, law, particles, run.

use std::path::{Path, PathBuf};

use super::pair_case::{read_law, read_material, LAW_KEYS};
use super::particle_file::{read_particles, SphereRow};
use super::reader::{parse_toml, TableReader};
use crate::config::coupled::CoupledKeys;
use crate::engine::cell::PeriodicCell;
use crate::engine::coupled::CoupledSettings;
use crate::engine::integrator::{Integrator, Newton};
use crate::engine::materials::BodyMaterials;
use crate::engine::neighbors::{cell_list_candidates, open_cell_list_candidates};
use crate::engine::particles::Particles;
use crate::engine::simulation::{Setup, Simulation};
use crate::engine::timestep::pwave_time_step;
use crate::error::{ConfigError, Error};
use crate::law::{FluidParams, LubricationLaw, Material, Resolution};
use crate::vec3::{det, Mat3, Vec3};

/// The `[cell]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct CellSpec {
    /// Whether the scene is periodic (YADE `O.periodic`; default true). Without a cell the
    /// other fields are those of [`CellSpec::aperiodic`].
    pub periodic: bool,
    /// Cell vectors as columns \[m\] (rows of the TOML matrix are rows of YADE `hSize`).
    pub h: Mat3,
    /// Velocity gradient [1/s].
    pub vel_grad: Mat3,
    /// YADE `Cell.homoDeform` (0, 1 or 2).
    pub homo_deform: u8,
    /// YADE `Cell.flipFlippable`.
    pub flip: bool,
}

impl CellSpec {
    /// The `[cell]` of an aperiodic scene: no cell vectors (`h` = 0), no velocity gradient,
    /// no homothetic terms, no flips.
    pub fn aperiodic() -> Self {
        Self {
            periodic: false,
            h: Mat3::zeros(),
            vel_grad: Mat3::zeros(),
            homo_deform: 0,
            flip: false,
        }
    }
}

/// The keys of a periodic `[cell]`: `h` (required, positive volume), `vel_grad`,
/// `homo_deform`, `flip`.
fn read_periodic_cell(c: &mut TableReader) -> Result<CellSpec, ConfigError> {
    let h = m3(c
        .mat3_opt("h")?
        .ok_or_else(|| ConfigError::new(c.field("h"), "<missing>", "is required"))?);
    let vol = det(&h);
    if vol.is_nan() || vol <= 0. {
        return Err(ConfigError::new(
            c.field("h"),
            format!("det = {vol}"),
            "must have a positive volume",
        ));
    }
    let vel_grad = m3(c.mat3_opt("vel_grad")?.unwrap_or([[0.0; 3]; 3]));
    let homo_deform = c.i64_or("homo_deform", 2)?;
    if !(0..=2).contains(&homo_deform) {
        return Err(ConfigError::new(
            c.field("homo_deform"),
            homo_deform.to_string(),
            "must be 0, 1 or 2",
        ));
    }
    let flip = c.bool_or("flip", false)?;
    Ok(CellSpec {
        periodic: true,
        h,
        vel_grad,
        homo_deform: homo_deform as u8,
        flip,
    })
}

/// How the time step is chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeStep {
    /// A fixed step \[s\].
    Fixed(f64),
    /// YADE's `GlobalStiffnessTimeStepper`.
    Stiffness {
        /// `timestepSafetyCoefficient`.
        safety: f64,
        /// `viscEl`: include the viscous damping coefficients.
        visc_el: bool,
        /// `timeStepUpdateInterval` \[steps\].
        every: u64,
        /// `defaultDt`, the dt before any loaded interaction; `None`: safety · `PWaveTimeStep`.
        default_dt: Option<f64>,
        /// `maxDt`, the largest dt the stepper sets; `None`: no bound.
        max_dt: Option<f64>,
        /// `O.dt` before the run, the dt of step 0 (the stepper sets it from step 1 on);
        /// `None`: YADE's default `Scene.dt`.
        first_dt: Option<f64>,
    },
}

/// The `[run]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Time step rule.
    pub time_step: TimeStep,
    /// Steps to run.
    pub steps: u64,
    /// A timeseries row every this many steps, from step 0.
    pub record_every: u64,
    /// A trajectory frame every this many steps (0: none).
    pub trajectory_every: u64,
    /// VTK files for ParaView every this many steps (0: none; `vtk/`, [`crate::drive::vtk`]).
    pub vtk_every: u64,
    /// `interactions.csv` lists the interaction set at the end of every step below this
    /// (0: no file).
    pub interactions_until: u64,
    /// How velocities are updated (`integrator = "leapfrog"`, YADE's and the default,
    /// `"implicit"` or `"coupled"`).
    pub integrator: Integrator,
    /// The coupled integrator's settings (`[coupled]`, resolved with the first dt; the
    /// defaults for other integrators, which do not read them).
    pub coupled: CoupledSettings,
    /// Gravitational acceleration (YADE `NewtonIntegrator.gravity`; default 0) [m/s²].
    pub gravity: Vec3,
    /// The order of the per-body and stress sums (`sum_order`, with `verlet_dist`).
    pub sum_order: SumOrder,
}

/// In which order each body's forces, the time stepper's stiffnesses and the stresses are
/// summed over the interactions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SumOrder {
    /// By `(i, j)` (`sum_order = "sorted"`, the default): the fastest, and independent of any
    /// history.
    Sorted,
    /// As YADE sums them, in the order of its interaction container (`sum_order = "yade"`),
    /// tracked by emulating `InsertionSortCollider` with this `verletDist` (`verlet_dist`,
    /// default −0.5: half the smallest radius): bit for bit YADE on dense scenes, at the cost
    /// of a second broad phase ([`crate::engine::collider`]).
    Yade {
        /// YADE's `InsertionSortCollider.verletDist`.
        verlet_dist: f64,
    },
}

/// The resolved protocol (`[protocol]` of a derived scene).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProtocolSpec {
    /// Target volume fraction.
    pub phi: f64,
    /// Volume fraction of the initial cloud.
    pub phi_init: f64,
    /// Shear rate [1/s].
    pub gdot: f64,
    /// Fraction of the remaining density gap closed per step.
    pub compression_gain: f64,
    /// Compression stops once |φ_target − φ| is below this.
    pub switch_tolerance: f64,
    /// Post-compression strain of the run.
    pub strain: f64,
    /// Steady-state averages over this last part of the strain.
    pub average_strain: f64,
}

/// One of a scene's `[[materials]]`: a `FrictMat` and its YADE `Material.id`, which the
/// particle file's `material` column names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneMaterial {
    /// YADE's `Material.id` (an integer >= 0, unique in the scene).
    pub id: i64,
    /// Its properties.
    pub material: Material,
}

/// A whole scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The periodic cell.
    pub cell: CellSpec,
    /// The one material of all spheres (`[material]`); with `[[materials]]`, the first of them
    /// (the engine takes each sphere's own: [`Scene::material_of`]).
    pub material: Material,
    /// The `[[materials]]`, each sphere with the one its `material` column names; empty with
    /// the one `[material]` (or none: YADE's `FrictMat` defaults), which every sphere then has.
    pub materials: Vec<SceneMaterial>,
    /// Fluid parameters (Ip2).
    pub fluid: FluidParams,
    /// Law2 settings.
    pub law: LubricationLaw,
    /// Collider enlargement = Ig2 detection factor.
    pub detection_factor: f64,
    /// The spheres.
    pub spheres: Vec<SphereRow>,
    /// The particle file, as resolved.
    pub particle_file: PathBuf,
    /// Run control.
    pub run: RunSpec,
    /// The compress-then-shear protocol, for derived suspension scenes (`docs/protocol.md`).
    pub protocol: Option<ProtocolSpec>,
}

/// The `[[materials]]` tables: each a `FrictMat` (the keys of `[material]`) with an `id`, an
/// integer >= 0 that no other of them has; at least one.
fn read_materials(tables: Vec<TableReader<'_>>) -> Result<Vec<SceneMaterial>, ConfigError> {
    if tables.is_empty() {
        return Err(ConfigError::new(
            "materials",
            "[]",
            "needs at least one [[materials]] table",
        ));
    }
    let mut out: Vec<SceneMaterial> = Vec::with_capacity(tables.len());
    for (k, t) in tables.into_iter().enumerate() {
        let mut t = t.allow_only(&["id", "young", "poisson", "density", "friction_angle"])?;
        let id = t.i64_req("id")?;
        if id < 0 {
            return Err(ConfigError::new(
                t.field("id"),
                id.to_string(),
                "must be >= 0 (YADE's Material.id)",
            ));
        }
        if let Some(j) = out.iter().position(|m| m.id == id) {
            return Err(ConfigError::new(
                t.field("id"),
                id.to_string(),
                format!("repeats materials[{j}].id: each material needs its own id"),
            ));
        }
        let material = read_material(&mut t)?;
        t.finish()?;
        debug_assert_eq!(out.len(), k);
        out.push(SceneMaterial { id, material });
    }
    Ok(out)
}

fn m3(rows: [[f64; 3]; 3]) -> Mat3 {
    Mat3::from_fn(|i, j| rows[i][j])
}

fn positive_int(
    t: &mut TableReader,
    key: &str,
    default: i64,
    min: i64,
) -> Result<u64, ConfigError> {
    let v = t.i64_or(key, default)?;
    if v < min {
        return Err(ConfigError::new(
            t.field(key),
            v.to_string(),
            format!("must be >= {min}"),
        ));
    }
    Ok(v as u64)
}

impl Scene {
    /// The index into [`Scene::materials`] of sphere `s`'s material (its `material` id; the
    /// only one when there is one and the particle file has no `material` column); `None`
    /// with the one `[material]`, and an error message when the sphere names none of them.
    fn material_index(&self, s: &SphereRow) -> Result<Option<usize>, String> {
        if self.materials.is_empty() {
            return match s.material {
                None => Ok(None),
                Some(id) => Err(format!(
                    "material = {id}: the particle file's material column names [[materials]] \
                     ids, and this scene has none (one [material] for every sphere): drop the \
                     column or give the materials as [[materials]] with an id"
                )),
            };
        }
        match s.material {
            None if self.materials.len() == 1 => Ok(Some(0)),
            None => Err(format!(
                "has no column `material`, which {} [[materials]] (ids {}) need: each sphere's \
                 material id",
                self.materials.len(),
                self.material_ids()
            )),
            Some(id) => self
                .materials
                .iter()
                .position(|m| m.id == id)
                .map(Some)
                .ok_or_else(|| {
                    format!(
                        "material = {id} is not the id of any [[materials]] (ids {})",
                        self.material_ids()
                    )
                }),
        }
    }

    /// The ids of the `[[materials]]`, comma-separated.
    fn material_ids(&self) -> String {
        let ids: Vec<String> = self.materials.iter().map(|m| m.id.to_string()).collect();
        ids.join(", ")
    }

    /// Sphere `s`'s material.
    ///
    /// # Panics
    /// If it names no material of the scene (a scene read from a file has been checked:
    /// [`Scene::validate_spheres`]).
    pub fn material_of(&self, s: &SphereRow) -> &Material {
        match self.material_index(s) {
            Ok(None) => &self.material,
            Ok(Some(k)) => &self.materials[k].material,
            Err(e) => panic!("sphere with an unknown material: {e}"),
        }
    }

    /// The spheres' materials for the engine: `None` when every sphere has the same one (by
    /// value: the engine's one-material path, bit for bit what it always ran), else each
    /// sphere's among all of the `[[materials]]`.
    pub fn body_materials(&self) -> Option<BodyMaterials> {
        let first = self.spheres.first().map(|s| self.material_of(s))?;
        if self.spheres.iter().all(|s| self.material_of(s) == first) {
            return None;
        }
        let of_body = self
            .spheres
            .iter()
            .map(|s| match self.material_index(s) {
                Ok(Some(k)) => k as u32,
                _ => unreachable!("several materials are [[materials]]"),
            })
            .collect();
        Some(BodyMaterials::new(
            self.materials.iter().map(|m| m.material).collect(),
            self.materials.iter().map(|m| m.id).collect(),
            of_body,
        ))
    }

    /// The spheres as the engine holds them (struct-of-arrays, masses and inertia from each
    /// sphere's material's density, as `yade.utils.sphere` makes them).
    pub fn particles(&self) -> Particles {
        let mut particles = Particles::default();
        for (k, s) in self.spheres.iter().enumerate() {
            let density = self.material_of(s).density;
            particles.push(s.pos, s.radius, density, s.vel, s.ang_vel);
            particles.set_blocked(k, s.blocked);
        }
        particles
    }

    /// The scene's simulation at step 0, with time step `dt`.
    pub fn simulation(&self, dt: f64) -> Simulation {
        let mut sim = Simulation::new(Setup {
            cell: PeriodicCell::new(self.cell.h, self.cell.vel_grad),
            periodic: self.cell.periodic,
            particles: self.particles(),
            law: self.law,
            fluid: self.fluid,
            material: self
                .spheres
                .first()
                .map_or(self.material, |s| *self.material_of(s)),
            materials: self.body_materials(),
            detection_factor: self.detection_factor,
            flip: self.cell.flip,
            newton: Newton::new(self.cell.homo_deform).with_gravity(self.run.gravity),
            integrator: self.run.integrator,
            coupled: self.run.coupled,
            dt,
        });
        if let SumOrder::Yade { verlet_dist } = self.run.sum_order {
            sim.track_yade_order(verlet_dist);
        }
        sim
    }

    /// The time stepper's fallback dt before any loaded contact: safety · `PWaveTimeStep`
    /// (`GlobalStiffnessTimeStepper::defaultDt`; safety 1 with a fixed dt), each sphere with
    /// its own material's Young's modulus.
    pub fn stepper_fallback_dt(&self) -> f64 {
        let safety = match self.run.time_step {
            TimeStep::Stiffness {
                default_dt: Some(dt),
                ..
            } => return dt,
            TimeStep::Stiffness { safety, .. } => safety,
            TimeStep::Fixed(_) => 1.0,
        };
        let p = self.particles();
        let young: Vec<f64> = self
            .spheres
            .iter()
            .map(|s| self.material_of(s).young)
            .collect();
        safety * pwave_time_step(&young, &p.radius, &p.mass)
    }

    /// Read and validate a scene file; the particle file is resolved relative to it.
    pub fn from_file(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let config = |source| Error::Config {
            path: path.display().to_string(),
            source,
        };
        let (mut scene, file) = Self::from_toml(&text).map_err(config)?;
        let particle_path = base.join(&file);
        if !particle_path.is_file() {
            let message = format!("no such file (looked for {})", particle_path.display());
            return Err(config(ConfigError::new(
                "particles.file",
                format!("{file:?}"),
                message,
            )));
        }
        scene.spheres = read_particles(&particle_path)?;
        scene.particle_file = particle_path;
        scene.validate_spheres().map_err(config)?;
        Ok(scene)
    }

    /// Parse the TOML part; returns the scene (without spheres) and the particle file name.
    pub fn from_toml(text: &str) -> Result<(Self, String), ConfigError> {
        let root = parse_toml(text)?;
        let mut r = TableReader::new("", &root).allow_only(&[
            "cell",
            "material",
            "materials",
            "law",
            "particles",
            "run",
            "protocol",
            "coupled",
        ])?;

        let mut c = r.table_req("cell")?.allow_only(&[
            "periodic",
            "h",
            "vel_grad",
            "homo_deform",
            "flip",
        ])?;
        let periodic = c.bool_or("periodic", true)?;
        let cell = if periodic {
            read_periodic_cell(&mut c)?
        } else {
            for key in ["h", "vel_grad", "homo_deform", "flip"] {
                if let Some(v) = c.raw(key) {
                    return Err(ConfigError::new(
                        c.field(key),
                        v,
                        "is a property of the periodic cell: an aperiodic scene \
                         (cell.periodic = false) has none; remove it",
                    ));
                }
            }
            CellSpec::aperiodic()
        };
        c.finish()?;

        let single = r.table_opt("material")?;
        let several = if r.has("materials") {
            Some(r.table_array("materials")?)
        } else {
            None
        };
        let (material, materials) = match (single, several) {
            (Some(_), Some(_)) => {
                return Err(ConfigError::new(
                    "materials",
                    "given with [material]",
                    "give one of them: [material] for one material of every sphere, \
                     [[materials]] (each with an id) for several",
                ))
            }
            (Some(t), None) => {
                let mut t = t.allow_only(&["young", "poisson", "density", "friction_angle"])?;
                let m = read_material(&mut t)?;
                t.finish()?;
                (m, Vec::new())
            }
            (None, None) => (Material::default(), Vec::new()),
            (None, Some(tables)) => {
                let materials = read_materials(tables)?;
                (materials[0].material, materials)
            }
        };

        let (fluid, law, detection_factor) = match r.table_opt("law")? {
            Some(t) => {
                let mut keys: Vec<&str> = LAW_KEYS.to_vec();
                keys.push("detection_factor");
                let mut t = t.allow_only(&keys)?;
                let (f, l) = read_law(&mut t, true)?;
                let d = t.f64_or("detection_factor", 1.0)?;
                if d < 1. {
                    return Err(ConfigError::new(
                        t.field("detection_factor"),
                        d.to_string(),
                        "must be >= 1",
                    ));
                }
                t.finish()?;
                (f, l, d)
            }
            None => (FluidParams::default(), LubricationLaw::default(), 1.0),
        };

        let mut p = r.table_req("particles")?.allow_only(&["file"])?;
        let file = p
            .str_opt("file")?
            .ok_or_else(|| ConfigError::new(p.field("file"), "<missing>", "is required"))?;
        p.finish()?;

        let mut t = r.table_req("run")?.allow_only(&[
            "dt",
            "timestepper",
            "steps",
            "record_every",
            "trajectory_every",
            "vtk_every",
            "integrator",
            "interactions_until",
            "gravity",
            "sum_order",
            "verlet_dist",
        ])?;
        let dt = t.f64_opt("dt")?;
        let stepper = t.table_opt("timestepper")?;
        let time_step = match (dt, stepper) {
            (Some(_), Some(_)) => {
                return Err(ConfigError::new(
                    t.field("dt"),
                    "given with [run.timestepper]",
                    "give one of them",
                ))
            }
            (None, None) => {
                return Err(ConfigError::new(
                    t.field("dt"),
                    "<missing>",
                    "give dt or a [run.timestepper] table",
                ))
            }
            (Some(dt), None) => {
                if dt <= 0. {
                    return Err(ConfigError::new(
                        t.field("dt"),
                        dt.to_string(),
                        "must be > 0",
                    ));
                }
                TimeStep::Fixed(dt)
            }
            (None, Some(s)) => {
                let mut s = s.allow_only(&[
                    "safety",
                    "visc_el",
                    "every",
                    "default_dt",
                    "max_dt",
                    "first_dt",
                ])?;
                let safety = s.f64_or("safety", 0.8)?;
                if !(safety > 0. && safety <= 1.) {
                    return Err(ConfigError::new(
                        s.field("safety"),
                        safety.to_string(),
                        "must be in (0, 1]",
                    ));
                }
                let visc_el = s.bool_or("visc_el", false)?;
                let every = positive_int(&mut s, "every", 1, 1)?;
                let mut positive = |key: &str| -> Result<Option<f64>, ConfigError> {
                    match s.f64_opt(key)? {
                        Some(v) if v.is_nan() || v <= 0. => {
                            Err(ConfigError::new(s.field(key), v.to_string(), "must be > 0"))
                        }
                        v => Ok(v),
                    }
                };
                let default_dt = positive("default_dt")?;
                let max_dt = positive("max_dt")?;
                let first_dt = positive("first_dt")?;
                s.finish()?;
                TimeStep::Stiffness {
                    safety,
                    visc_el,
                    every,
                    default_dt,
                    max_dt,
                    first_dt,
                }
            }
        };
        let steps = positive_int(&mut t, "steps", 0, 1).map_err(|e| {
            if e.value == "0" {
                ConfigError::new(e.field, "<missing>", "is required (>= 1)")
            } else {
                e
            }
        })?;
        let record_every = positive_int(&mut t, "record_every", 1, 1)?;
        let trajectory_every = positive_int(&mut t, "trajectory_every", 0, 0)?;
        let vtk_every = positive_int(&mut t, "vtk_every", 0, 0)?;
        let interactions_until = positive_int(&mut t, "interactions_until", 0, 0)?;
        let integrator = match t.str_opt("integrator")? {
            None => Integrator::Leapfrog,
            Some(name) => Integrator::from_name(&name).ok_or_else(|| {
                ConfigError::new(
                    t.field("integrator"),
                    format!("{name:?}"),
                    "must be \"leapfrog\", \"implicit\" or \"coupled\"",
                )
            })?,
        };
        let gravity = t.vec3_opt("gravity")?.map_or_else(Vec3::zeros, Vec3::from);
        let verlet_dist = t.f64_opt("verlet_dist")?;
        let sum_order = match (t.str_opt("sum_order")?.as_deref(), verlet_dist) {
            (None | Some("sorted"), Some(v)) => {
                return Err(ConfigError::new(
                    t.field("verlet_dist"),
                    v.to_string(),
                    "is read only with sum_order = \"yade\"",
                ))
            }
            (None | Some("sorted"), None) => SumOrder::Sorted,
            (Some("yade"), v) => {
                let verlet_dist = v.unwrap_or(crate::engine::collider::DEFAULT_VERLET_DIST);
                if !verlet_dist.is_finite() || verlet_dist == 0. {
                    return Err(ConfigError::new(
                        t.field("verlet_dist"),
                        verlet_dist.to_string(),
                        "must be finite and non-zero (negative: that many smallest radii)",
                    ));
                }
                if integrator != Integrator::Leapfrog {
                    return Err(ConfigError::new(
                        t.field("sum_order"),
                        "\"yade\"",
                        "needs integrator = \"leapfrog\" (YADE's own)",
                    ));
                }
                SumOrder::Yade { verlet_dist }
            }
            (Some(other), _) => {
                return Err(ConfigError::new(
                    t.field("sum_order"),
                    format!("{other:?}"),
                    "must be \"sorted\" or \"yade\"",
                ))
            }
        };
        t.finish()?;
        let coupled_keys = match r.table_opt("coupled")? {
            Some(c) => CoupledKeys::read(c)?,
            None => CoupledKeys::default(),
        };
        let coupled = match (integrator, &time_step) {
            (Integrator::Coupled, TimeStep::Fixed(dt)) => coupled_keys.resolve(*dt)?,
            (Integrator::Coupled, TimeStep::Stiffness { .. }) => {
                return Err(ConfigError::new(
                    "run.timestepper",
                    "given with integrator = \"coupled\"",
                    "the coupled integrator adapts its own dt: give run.dt, its first",
                ))
            }
            (_, TimeStep::Fixed(dt)) if !coupled_keys.given() => CoupledSettings::defaults(*dt),
            (_, TimeStep::Stiffness { .. }) if !coupled_keys.given() => {
                CoupledSettings::defaults(1.0)
            }
            (other, _) => {
                return Err(ConfigError::new(
                    "coupled",
                    format!("given with integrator = {:?}", other.name()),
                    "is read only by integrator = \"coupled\"",
                ))
            }
        };
        let protocol = match r.table_opt("protocol")? {
            Some(t) => {
                let mut t = t.allow_only(&[
                    "phi",
                    "phi_init",
                    "gdot",
                    "compression_gain",
                    "switch_tolerance",
                    "strain",
                    "average_strain",
                ])?;
                let mut get = |k: &str| -> Result<f64, ConfigError> {
                    let v = t.f64_req(k)?;
                    if v > 0. {
                        Ok(v)
                    } else {
                        Err(ConfigError::new(t.field(k), v.to_string(), "must be > 0"))
                    }
                };
                let p = ProtocolSpec {
                    phi: get("phi")?,
                    phi_init: get("phi_init")?,
                    gdot: get("gdot")?,
                    compression_gain: get("compression_gain")?,
                    switch_tolerance: get("switch_tolerance")?,
                    strain: get("strain")?,
                    average_strain: get("average_strain")?,
                };
                t.finish()?;
                Some(p)
            }
            None => None,
        };
        r.finish()?;
        if !cell.periodic && protocol.is_some() {
            return Err(ConfigError::new(
                "protocol",
                "given with cell.periodic = false",
                "the compress-then-shear protocol deforms the periodic cell: it needs a \
                 periodic scene",
            ));
        }

        Ok((
            Scene {
                cell,
                material,
                materials,
                fluid,
                law,
                detection_factor,
                spheres: Vec::new(),
                particle_file: PathBuf::new(),
                run: RunSpec {
                    time_step,
                    steps,
                    record_every,
                    trajectory_every,
                    vtk_every,
                    integrator,
                    interactions_until,
                    coupled,
                    gravity,
                    sum_order,
                },
                protocol,
            },
            file,
        ))
    }

    /// Checks that need the spheres: at least one, each with a material of the scene, the
    /// cell larger than the interaction range, (resolution 0) no overlapping surfaces at the
    /// start, and blocked degrees of freedom only with the leapfrog or the coupled integrator.
    pub fn validate_spheres(&self) -> Result<(), ConfigError> {
        if self.spheres.is_empty() {
            return Err(ConfigError::new(
                "particles.file",
                self.particle_file.display().to_string(),
                "has no spheres",
            ));
        }
        for (k, s) in self.spheres.iter().enumerate() {
            if let Err(e) = self.material_index(s) {
                let e = if s.material.is_some() {
                    format!("line {}: {e}", k + 2)
                } else {
                    e
                };
                return Err(ConfigError::new(
                    "particles.file",
                    self.particle_file.display().to_string(),
                    e,
                ));
            }
        }
        if self.run.integrator == Integrator::Implicit {
            if let Some(k) = self.spheres.iter().position(|s| !s.blocked.is_free()) {
                return Err(ConfigError::new(
                    "particles.file",
                    self.particle_file.display().to_string(),
                    format!(
                        "line {}: blocked = {:?} with run.integrator = {:?}: blocked degrees of \
                         freedom are integrated by the leapfrog and the coupled integrator only \
                         (integrator = \"leapfrog\" or \"coupled\")",
                        k + 2,
                        self.spheres[k].blocked.name(),
                        self.run.integrator.name()
                    ),
                ));
            }
        }
        let rmax = self.spheres.iter().map(|s| s.radius).fold(0.0, f64::max);
        let reach = crate::engine::neighbors::interaction_reach(
            rmax,
            self.detection_factor,
            self.law.max_dist,
        );
        let widths = crate::engine::neighbors::perpendicular_widths(&self.cell.h);
        let wmin = widths.iter().cloned().fold(f64::INFINITY, f64::min);
        if self.cell.periodic && wmin < 2. * reach {
            return Err(ConfigError::new(
                "cell.h",
                format!("smallest width {wmin}"),
                format!("must exceed twice the interaction range 2*{reach} (one image per pair)"),
            ));
        }
        if self.law.resolution == Resolution::Exact {
            self.check_initial_overlaps()?;
        }
        Ok(())
    }

    /// No two spheres may start with overlapping surfaces under resolution 0: a new interaction
    /// with a negative gap has no positive root of the gap equation even by backward Euler
    /// (YADE recurses on it without end; rheodem would stop at step 0). Named by their lines in
    /// the particle file, with the overlap.
    fn check_initial_overlaps(&self) -> Result<(), ConfigError> {
        let pos: Vec<_> = self.spheres.iter().map(|s| s.pos).collect();
        let radius: Vec<f64> = self.spheres.iter().map(|s| s.radius).collect();
        let cell = PeriodicCell::new(self.cell.h, self.cell.vel_grad);
        let candidates = if self.cell.periodic {
            cell_list_candidates(&self.cell.h, &pos, &radius, 1.0, 0.0)
        } else {
            open_cell_list_candidates(&pos, &radius, 1.0, 0.0)
        };
        for c in candidates {
            let (i, j) = (c.i as usize, c.j as usize);
            let dist = (pos[j] + cell.shift_pos(&c.cell_dist) - pos[i]).norm();
            let overlap = radius[i] + radius[j] - dist;
            if overlap > 0.0 {
                return Err(ConfigError::new(
                    "particles.file",
                    self.particle_file.display().to_string(),
                    format!(
                        "spheres {i} and {j} (lines {} and {}) overlap by {overlap:e} at the \
                         start (centres {dist:e} apart, radii {} and {}); resolution 0 cannot start \
                         an interaction with a negative gap: move them apart (rheodem pack makes \
                         clouds without overlaps)",
                        i + 2,
                        j + 2,
                        radius[i],
                        radius[j]
                    ),
                ));
            }
        }
        Ok(())
    }
}
