//! Suspension scenes in the paper's terms (`docs/protocol.md`) and their derivation into a
//! regular scene plus the resolved protocol.

use std::f64::consts::PI;
use std::path::Path;

use super::pair_case::LAW_KEYS;
use super::reader::{parse_toml, TableReader};
use super::scene::{CellSpec, ProtocolSpec, RunSpec, Scene, TimeStep};
use crate::config::coupled::CoupledKeys;
use crate::config::packing::{random_cloud, CloudSpec};
use crate::config::particle_file::SphereRow;
use crate::engine::integrator::Integrator;
use crate::error::{ConfigError, Error};
use crate::law::{FluidParams, LubricationLaw, Material};
use crate::vec3::{Mat3, Vec3};

/// The `[suspension]` table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SuspensionSpec {
    /// Spheres.
    pub n: usize,
    /// Target volume fraction (with the roughness layer).
    pub phi: f64,
    /// η₀γ̇/E.
    pub gdot_star: f64,
    /// ρa²γ̇/η₀.
    pub stokes: f64,
    /// Roughness ε.
    pub eps: f64,
    /// Asperity stiffness factor.
    pub keps: f64,
    /// Relative standard deviation of the radii.
    pub polydispersity: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Poisson ratio (ks = ν kn).
    pub poisson: f64,
    /// Seed of the initial cloud (of the first replica; replica k uses seed + k).
    pub seed: u64,
    /// Independent replicas of the point (runs that differ only in their seed), whose scatter
    /// gives the error bars (docs/protocol.md, "Replicas").
    pub replicas: usize,
}

/// The time-step constraints of a suspension, for its smallest sphere \[s\].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TimeScales {
    /// √(m/kn).
    pub t_contact: f64,
    /// I / (3/2 π η r³ ln(1/(2ε))).
    pub t_rot: f64,
    /// m / ν_t(u = 2εr).
    pub t_tangential: f64,
}

impl TimeScales {
    /// The smallest and its name.
    pub fn binding(&self) -> (f64, &'static str) {
        let all = [
            (self.t_contact, "contact stiffness sqrt(m/kn)"),
            (self.t_rot, "rotational (roll) lubrication time"),
            (self.t_tangential, "tangential lubrication time"),
        ];
        all.into_iter()
            .fold((f64::INFINITY, ""), |b, x| if x.0 < b.0 { x } else { b })
    }
}

/// A suspension file: the point, the protocol knobs, law overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct Suspension {
    /// The state point.
    pub spec: SuspensionSpec,
    /// The protocol.
    pub protocol: ProtocolSpec,
    /// dt = dt_factor × min(time scales the integrator is limited by).
    pub dt_factor: f64,
    /// The velocity update: YADE's leapfrog, or the implicit self-coupling one, which is
    /// limited by the contact stiffness only.
    pub integrator: Integrator,
    /// The coupled integrator's `[coupled]` table (resolved with the first dt).
    pub coupled: CoupledKeys,
    /// Timeseries rows per unit strain.
    pub samples_per_strain: f64,
    /// Law settings (overrides on YADE's defaults).
    pub law: LubricationLaw,
    /// Detection factor.
    pub detection_factor: f64,
}

fn in_range(
    t: &TableReader,
    key: &str,
    x: f64,
    lo: f64,
    hi: f64,
    what: &str,
) -> Result<f64, ConfigError> {
    if x > lo && x <= hi {
        Ok(x)
    } else {
        Err(ConfigError::new(
            t.field(key),
            x.to_string(),
            what.to_string(),
        ))
    }
}

/// The most replicas a point may have.
pub const MAX_REPLICAS: usize = 1000;

/// The Stokes number up to which a suspension counts as overdamped ([`Suspension::warnings`]).
pub const OVERDAMPED_STOKES: f64 = 0.1;

impl Suspension {
    /// Parse and validate.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let root = parse_toml(text)?;
        let empty = toml::Table::new();
        let mut r = TableReader::new("", &root).allow_only(&[
            "suspension",
            "protocol",
            "law",
            "coupled",
        ])?;
        let mut s = r.table_req("suspension")?.allow_only(&[
            "n",
            "phi",
            "gdot_star",
            "stokes",
            "eps",
            "keps",
            "polydispersity",
            "friction",
            "poisson",
            "seed",
            "replicas",
        ])?;
        let n = s.i64_req("n")?;
        if !(2..=10_000_000).contains(&n) {
            return Err(ConfigError::new(
                s.field("n"),
                n.to_string(),
                "must be in 2..=10000000",
            ));
        }
        let phi = s.f64_req("phi")?;
        let phi = in_range(&s, "phi", phi, 0.0, 0.95, "must be in (0, 0.95]")?;
        let gdot_star = s.f64_req("gdot_star")?;
        let gdot_star = in_range(&s, "gdot_star", gdot_star, 0.0, 1.0, "must be in (0, 1]")?;
        let stokes = s.f64_or("stokes", 7e-4)?;
        let stokes = in_range(&s, "stokes", stokes, 0.0, 1e3, "must be in (0, 1000]")?;
        let eps = s.f64_or("eps", 1e-3)?;
        let eps = in_range(&s, "eps", eps, 0.0, 0.1, "must be in (0, 0.1]")?;
        let keps = s.f64_or("keps", 5e4)?;
        let keps = in_range(&s, "keps", keps, 0.0, 1e9, "must be > 0")?;
        let polydispersity = s.f64_or("polydispersity", 0.10)?;
        if !(0.0..0.3).contains(&polydispersity) {
            return Err(ConfigError::new(
                s.field("polydispersity"),
                polydispersity.to_string(),
                "must be in [0, 0.3)",
            ));
        }
        let friction = s.f64_or("friction", 0.0)?;
        if !(0.0..=10.0).contains(&friction) {
            return Err(ConfigError::new(
                s.field("friction"),
                friction.to_string(),
                "must be in [0, 10]",
            ));
        }
        let poisson = s.f64_or("poisson", 0.3)?;
        let poisson = in_range(&s, "poisson", poisson, 0.0, 0.5, "must be in (0, 0.5]")?;
        let seed = s.i64_or("seed", 1)?;
        if seed < 0 {
            return Err(ConfigError::new(
                s.field("seed"),
                seed.to_string(),
                "must be >= 0",
            ));
        }
        let replicas = s.i64_or("replicas", 1)?;
        if !(1..=MAX_REPLICAS as i64).contains(&replicas) {
            return Err(ConfigError::new(
                s.field("replicas"),
                replicas.to_string(),
                format!("must be in 1..={MAX_REPLICAS}"),
            ));
        }
        s.finish()?;

        let mut p = match r.table_opt("protocol")? {
            Some(t) => t.allow_only(&[
                "phi_init",
                "compression_gain",
                "switch_tolerance",
                "strain",
                "average_strain",
                "dt_factor",
                "samples_per_strain",
                "integrator",
            ])?,
            None => TableReader::new("protocol", &empty),
        };
        let phi_init = p.f64_or("phi_init", 0.1)?;
        let phi_init = in_range(&p, "phi_init", phi_init, 0.0, 0.45, "must be in (0, 0.45]")?;
        if phi_init >= phi {
            return Err(ConfigError::new(
                p.field("phi_init"),
                phi_init.to_string(),
                format!("must be below suspension.phi = {phi}"),
            ));
        }
        let gain = p.f64_or("compression_gain", 1e-3)?;
        let compression_gain = in_range(
            &p,
            "compression_gain",
            gain,
            0.0,
            0.5,
            "must be in (0, 0.5]",
        )?;
        let tol = p.f64_or("switch_tolerance", 1e-5)?;
        let switch_tolerance =
            in_range(&p, "switch_tolerance", tol, 0.0, 0.1, "must be in (0, 0.1]")?;
        let strain = p.f64_or("strain", 10.0)?;
        let strain = in_range(&p, "strain", strain, 0.0, 1e4, "must be > 0")?;
        let average_strain = p.f64_or("average_strain", 7.5)?;
        let average_strain = in_range(
            &p,
            "average_strain",
            average_strain,
            0.0,
            strain,
            &format!("must be in (0, strain = {strain}]"),
        )?;
        let dt_factor = p.f64_or("dt_factor", 0.15)?;
        let dt_factor = in_range(&p, "dt_factor", dt_factor, 0.0, 10.0, "must be in (0, 10]")?;
        let integrator = match p.str_opt("integrator")? {
            None => Integrator::Leapfrog,
            Some(name) => Integrator::from_name(&name).ok_or_else(|| {
                ConfigError::new(
                    p.field("integrator"),
                    format!("{name:?}"),
                    "must be \"leapfrog\", \"implicit\" or \"coupled\"",
                )
            })?,
        };
        let coupled = match r.table_opt("coupled")? {
            Some(_) if integrator != Integrator::Coupled => {
                return Err(ConfigError::new(
                    "coupled",
                    format!("given with protocol.integrator = {:?}", integrator.name()),
                    "is read only by integrator = \"coupled\"",
                ));
            }
            Some(c) => CoupledKeys::read(c)?,
            None => CoupledKeys::default(),
        };
        let sps = p.f64_or("samples_per_strain", 200.0)?;
        let samples_per_strain = in_range(&p, "samples_per_strain", sps, 0.0, 1e9, "must be > 0")?;
        p.finish()?;

        let (law, detection_factor) = match r.table_opt("law")? {
            Some(t) => {
                let mut keys: Vec<&str> = LAW_KEYS
                    .iter()
                    .filter(|k| !["eta", "eps", "keps"].contains(k))
                    .cloned()
                    .collect();
                keys.push("detection_factor");
                let mut t = t.allow_only(&keys)?;
                let (_, law) = super::pair_case::read_law(&mut t, false)?;
                let d = t.f64_or("detection_factor", 2.0)?;
                if d < 1. {
                    return Err(ConfigError::new(
                        t.field("detection_factor"),
                        d.to_string(),
                        "must be >= 1",
                    ));
                }
                t.finish()?;
                (law, d)
            }
            None => (LubricationLaw::default(), 2.0),
        };
        r.finish()?;
        Ok(Self {
            spec: SuspensionSpec {
                n: n as usize,
                phi,
                gdot_star,
                stokes,
                eps,
                keps,
                polydispersity,
                friction,
                poisson,
                seed: seed as u64,
                replicas: replicas as usize,
            },
            protocol: ProtocolSpec {
                phi,
                phi_init,
                gdot: gdot_star,
                compression_gain,
                switch_tolerance,
                strain,
                average_strain,
            },
            dt_factor,
            integrator,
            coupled,
            samples_per_strain,
            law,
            detection_factor,
        })
    }

    /// Read a file.
    pub fn from_file(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml(&text).map_err(|source| Error::Config {
            path: path.display().to_string(),
            source,
        })
    }

    /// What the file allows but a physicist should hear about: a Stokes number that is not
    /// small (above [`OVERDAMPED_STOKES`], inertia is no longer negligible and the flow curves
    /// are not the overdamped ones of the paper, St = 7e-4).
    pub fn warnings(&self) -> Vec<String> {
        let st = self.spec.stokes;
        if st > OVERDAMPED_STOKES {
            vec![format!(
                "suspension.stokes = {st}: not << 1, so the suspension is not overdamped (inertia \
                 matters); its rheology is not comparable with the paper's (St = 7e-4). Below \
                 {OVERDAMPED_STOKES} it is"
            )]
        } else {
            Vec::new()
        }
    }

    /// Replica `k` of the point (0-based): the same suspension with seed `seed + k`, run once.
    pub fn replica(&self, k: usize) -> Suspension {
        let mut r = self.clone();
        r.spec.seed = self.spec.seed + k as u64;
        r.spec.replicas = 1;
        r
    }

    /// Density in the paper's units: ρ = St/γ̇* (a = 1, η₀ = 1).
    pub fn density(&self) -> f64 {
        self.spec.stokes / self.spec.gdot_star
    }

    /// Time scales of the smallest sphere of radius `r`.
    pub fn time_scales(&self, r: f64) -> TimeScales {
        let rho = self.density();
        let m = 4. / 3. * PI * r.powi(3) * rho;
        let kn = r; // E = 1, equal spheres: kn = E r
        let u = 2. * self.spec.eps * r;
        let nut = PI / 2. * (-2. * r + (2. * r + u) * ((2. * r + u) / u).ln());
        TimeScales {
            t_contact: (m / kn).sqrt(),
            t_rot: crate::config::packing::t_rot(r, rho, 1.0, self.spec.eps),
            t_tangential: m / nut,
        }
    }

    /// Where the cell of `h` is narrower than twice the interaction range of `spheres` (the
    /// scene's check: one image per pair), its smallest width and that range.
    fn one_image_shortfall(&self, h: &Mat3, spheres: &[SphereRow]) -> Option<(f64, f64)> {
        let rmax = spheres.iter().map(|s| s.radius).fold(0.0, f64::max);
        let reach = crate::engine::neighbors::interaction_reach(
            rmax,
            self.detection_factor,
            self.law.max_dist,
        );
        let widths = crate::engine::neighbors::perpendicular_widths(h);
        let wmin = widths.iter().cloned().fold(f64::INFINITY, f64::min);
        (wmin < 2. * reach).then_some((wmin, reach))
    }

    /// The scene's one-image check failed for the starting cloud of `cloud`: the error, said of
    /// the user's `n`, with the smallest n (with this seed) that passes.
    fn too_few_spheres(&self, cloud: &CloudSpec, (wmin, reach): (f64, f64)) -> ConfigError {
        let mut enough = cloud.n + 1;
        while enough < 100 * cloud.n {
            match random_cloud(&CloudSpec {
                n: enough,
                ..*cloud
            }) {
                Ok((h, spheres)) if self.one_image_shortfall(&h, &spheres).is_none() => break,
                _ => enough += 1 + enough / 50,
            }
        }
        ConfigError::new(
            "n",
            cloud.n.to_string(),
            format!(
                "too few spheres: their starting cell (phi_init = {}) is {wmin:.3} wide, less than \
                 twice the interaction range 2*{reach:.3} (one image per pair); n = {enough} is \
                 enough with this seed, or lower detection_factor",
                self.protocol.phi_init
            ),
        )
    }

    /// Build the initial cloud and the derived scene.
    pub fn derive(&self) -> Result<Derived, ConfigError> {
        let cloud = CloudSpec {
            n: self.spec.n,
            phi: self.protocol.phi_init,
            eps: self.spec.eps,
            mean_radius: 1.0,
            polydispersity: self.spec.polydispersity,
            min_gap: 0.05,
            seed: self.spec.seed,
        };
        let (h, spheres) = random_cloud(&cloud)?;
        if let Some(short) = self.one_image_shortfall(&h, &spheres) {
            return Err(self.too_few_spheres(&cloud, short));
        }
        let r_min = spheres
            .iter()
            .map(|s| s.radius)
            .fold(f64::INFINITY, f64::min);
        let scales = self.time_scales(r_min);
        let (t_min, binding) = match self.integrator {
            Integrator::Leapfrog => scales.binding(),
            // The viscous couplings are implicit: only the contact stiffness limits dt.
            Integrator::Implicit => (scales.t_contact, "contact stiffness sqrt(m/kn)"),
            // The compression runs with YADE's leapfrog at its dt (Controller::start), the
            // paper's protocol; the shear starts from that dt and adapts.
            Integrator::Coupled => {
                let (t, _) = scales.binding();
                (
                    t,
                    "the leapfrog's binding time (the compression's dt, YADE's leapfrog; the shear's adapts)",
                )
            }
        };
        let dt = self.dt_factor * t_min;
        let coupled = self.coupled.resolve(dt)?;
        let gdot = self.protocol.gdot;
        let compression_cap = (25.0 / self.protocol.compression_gain).ceil() as u64 + 1000;
        let (shear_steps, record_every) = match self.integrator {
            Integrator::Coupled => {
                // At least strain / (γ̇ dt) steps at the dt the flow bound (or dt_max) allows;
                // the cap allows 4 times that and the rows follow that dt.
                let per_step = gdot * coupled.flow_dt(gdot);
                let steps = 4 * (self.protocol.strain / per_step).ceil() as u64;
                let every =
                    ((1.0 / (self.samples_per_strain * per_step)).round() as u64).clamp(1, 100);
                (steps, every)
            }
            _ => (
                (self.protocol.strain / (gdot * dt)).ceil() as u64,
                ((1.0 / (self.samples_per_strain * gdot * dt)).round() as u64).clamp(1, 100),
            ),
        };
        let scene = Scene {
            cell: CellSpec {
                periodic: true,
                h,
                vel_grad: Mat3::zeros(),
                homo_deform: 2,
                flip: true,
            },
            material: Material {
                young: 1.0,
                poisson: self.spec.poisson,
                density: self.density(),
                friction_angle: self.spec.friction.atan(),
            },
            materials: Vec::new(),
            fluid: FluidParams {
                eta: 1.0,
                eps: self.spec.eps,
                keps: self.spec.keps,
            },
            law: self.law,
            detection_factor: self.detection_factor,
            spheres,
            particle_file: "initial.csv".into(),
            run: RunSpec {
                time_step: TimeStep::Fixed(dt),
                steps: shear_steps + compression_cap,
                record_every,
                trajectory_every: 0,
                vtk_every: 0,
                integrator: self.integrator,
                interactions_until: 0,
                coupled,
                gravity: Vec3::zeros(),
                sum_order: crate::config::scene::SumOrder::Sorted,
            },
            protocol: Some(self.protocol.clone()),
        };
        Ok(Derived {
            scene,
            protocol: self.protocol.clone(),
            scales,
            binding,
        })
    }
}

/// A derived suspension: the scene, the protocol, and why dt is what it is.
#[derive(Debug, Clone)]
pub struct Derived {
    /// The scene (with the initial cloud).
    pub scene: Scene,
    /// The protocol.
    pub protocol: ProtocolSpec,
    /// The time scales of the smallest sphere.
    pub scales: TimeScales,
    /// Which of them sets dt.
    pub binding: &'static str,
}

fn mat(m: &Mat3) -> String {
    format!(
        "[[{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}]]",
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)]
    )
}

impl Derived {
    /// The `derived.toml` text: a scene file plus `[protocol]`.
    pub fn to_toml(&self, source: &str) -> String {
        let s = &self.scene;
        let l = &s.law;
        let TimeStep::Fixed(dt) = s.run.time_step else {
            unreachable!("derived scenes have a fixed dt")
        };
        format!(
            "# Derived by rheodem {ver} from {source}: the paper's units a = 1, E = 1, eta0 = 1.\n\
             # dt = dt_factor * {binding}; time scales of the smallest sphere: t_contact = {tc:e},\n\
             # t_rot = {tr:e}, t_tangential = {tt:e}.\n\
             [cell]\nh = {h}\nvel_grad = {vg}\nhomo_deform = 2\nflip = {flip}\n\
             [material]\nyoung = {young:?}\npoisson = {poisson:?}\ndensity = {density:?}\nfriction_angle = {fa:?}\n\
             [law]\ndetection_factor = {df:?}\neta = {eta:?}\neps = {eps:?}\nkeps = {keps:?}\nresolution = {res}\n\
             theta = {theta:?}\nmax_sub_steps = {mss}\nsolution_tol = {stol:?}\nmax_iter = {mi}\nmax_dist = {md:?}\n\
             tangential = {tan}\ntwist = {tw}\nroll = {roll}\n\
             [particles]\nfile = \"initial.csv\"\n\
             [run]\ndt = {dt:?}\nsteps = {steps}\nrecord_every = {re}\n{integ}{coupled}\
             [protocol]\nphi = {phi:?}\nphi_init = {pi:?}\ngdot = {gdot:?}\ncompression_gain = {cg:?}\n\
             switch_tolerance = {st:?}\nstrain = {strain:?}\naverage_strain = {avg:?}\n",
            ver = crate::VERSION,
            binding = self.binding,
            tc = self.scales.t_contact,
            tr = self.scales.t_rot,
            tt = self.scales.t_tangential,
            h = mat(&s.cell.h),
            flip = s.cell.flip,
            vg = mat(&s.cell.vel_grad),
            young = s.material.young,
            poisson = s.material.poisson,
            density = s.material.density,
            fa = s.material.friction_angle,
            df = s.detection_factor,
            eta = s.fluid.eta,
            eps = s.fluid.eps,
            keps = s.fluid.keps,
            res = l.resolution as i32,
            theta = l.theta,
            mss = l.max_sub_steps,
            stol = l.solution_tol,
            mi = l.max_iter,
            md = l.max_dist,
            tan = l.tangential,
            tw = l.twist,
            roll = l.roll,
            steps = s.run.steps,
            re = s.run.record_every,
            integ = match s.run.integrator {
                Integrator::Leapfrog => String::new(),
                other => format!("integrator = \"{}\"\n", other.name()),
            },
            coupled = match s.run.integrator {
                Integrator::Coupled => {
                    let c = &s.run.coupled;
                    let dt_max = if c.dt_max.is_finite() {
                        format!("dt_max = {:?}\n", c.dt_max)
                    } else {
                        String::new()
                    };
                    format!(
                        "[coupled]\nstrain_per_step = {:?}\ngap_change = {:?}\nnewton_tol = {:?}\n\
                         force_tol = {:?}\nmax_newton = {}\ncg_tol = {:?}\nmax_cg = {}\ndt_min = {:?}\n{dt_max}",
                        c.strain_per_step, c.gap_change, c.newton_tol, c.force_tol, c.max_newton, c.cg_tol,
                        c.max_cg, c.dt_min
                    )
                }
                _ => String::new(),
            },
            phi = self.protocol.phi,
            pi = self.protocol.phi_init,
            gdot = self.protocol.gdot,
            cg = self.protocol.compression_gain,
            st = self.protocol.switch_tolerance,
            strain = self.protocol.strain,
            avg = self.protocol.average_strain,
        )
    }

    /// Write `derived.toml` and `initial.csv` into `dir`.
    pub fn write(&self, dir: &Path, source: &str) -> Result<(), Error> {
        let io = |source| Error::Io {
            path: dir.display().to_string(),
            source,
        };
        std::fs::create_dir_all(dir).map_err(io)?;
        super::particle_file::write_particles(&dir.join("initial.csv"), &self.scene.spheres)
            .map_err(io)?;
        std::fs::write(dir.join("derived.toml"), self.to_toml(source)).map_err(io)
    }
}
