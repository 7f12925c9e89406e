//! The many-body harness of the engine charts ([`work_precision`], [`stability`],
//! [`max_dist`]): a sheared state prepared once, then continued under simple shear with
//! another method, time step or law setting, sampled at fixed strains and watched for blow-ups.
//!
//! ## Methods
//! An [`EngineMethod`] is everything that says how the engine integrates one step: the normal
//! resolution and θ of the law and the integrator of the spheres (YADE's leapfrog, or the
//! implicit self-coupling integrator of [`crate::engine::self_coupling`]). The charts take a list of
//! them; another integrator is one more entry of that list.
//!
//! ## Preparation
//! * [`prepare_suspension`]: a suspension file's compress-then-shear protocol (`docs/protocol.md`,
//!   driven by [`crate::drive::protocol::Controller`] exactly as `rheodem run` drives it) up to a
//!   post-compression strain; the state is then in steady shear at the target φ.
//! * [`prepare_packed`]: a dense FIRE packing at φ ([`crate::config::packing::dense_packing`]), set in
//!   simple shear from rest (as `rheodem pack` scenes are) and sheared to a strain.
//!
//! ## A continued run ([`run_shear`])
//! From a copy of the prepared state the method and dt are set (nothing else changes: positions,
//! velocities and every pair's history carry over), the run settles over `settle` strain, then
//! the stresses are sampled every `1/samples_per_strain` of strain over `window` (the first step
//! whose end reaches each sampling strain, so runs at different dt sample the same strains to
//! within a step). A run stops early, *blown up*, on the first of:
//! * a law failure (resolution 0 finding no positive gap even with backward Euler), as
//!   `rheodem run` reports it ([`crate::error::Error::Unstable`]);
//! * what `rheodem run` checks at each record (`run::blow_up`): a non-finite position or
//!   velocity, an overlap deeper than a radius;
//! * a non-finite or non-positive gap of a live interaction, or a non-finite force;
//! * runaway kinetic energy: a fluctuating velocity |v − Lx| or |ω − ω_L| r above
//!   [`RUNAWAY_FACTOR`] γ̇ ℓ (ℓ the cell's smallest width; γ̇ replaced by the largest entry of
//!   the cell's velocity gradient where that is larger, as in a protocol's compression), or
//!   the fluctuating kinetic energy above [`KE_GROWTH`] times its value at the start of the
//!   run (when that is non-zero).
//!
//! These are checked every [`CHECK_EVERY`] steps and at every sample.

use std::time::Instant;

use crate::config::packing::{dense_packing, CloudSpec};
use crate::config::particle_file::SphereRow;
use crate::config::scene::{CellSpec, RunSpec, Scene, TimeStep};
use crate::config::suspension::{Suspension, TimeScales};
use crate::drive::protocol::{Controller, Next, Phase, Sample};
use crate::drive::stepping::{drive, End, Observer, StepInfo, Updaters};
pub use crate::engine::integrator::Integrator;
use crate::engine::kernel::Kernel;
use crate::engine::simulation::{Simulation, Snapshot};
use crate::engine::stress::{phi, stresses};
use crate::error::Error;
use crate::law::{FluidParams, Resolution};
use crate::vec3::{mat_vec, Mat3, Vec3};

pub mod max_dist;
mod prepare;
mod shear;
pub mod stability;
pub mod work_precision;

pub use prepare::{prepare_packed, prepare_suspension, prepare_suspension_with, PackedSpec};
pub use shear::{continued, run_continued, run_shear, steady, LawChange, Length, RunOutcome};

/// A fluctuating velocity above this many γ̇ ℓ (ℓ the cell's smallest width) is a blow-up: a
/// sheared suspension's fluctuations are of order γ̇ a, ℓ is ~20 a here.
pub const RUNAWAY_FACTOR: f64 = 100.0;

/// The fluctuating kinetic energy growing by more than this factor over a run is a blow-up.
pub const KE_GROWTH: f64 = 1e6;

/// Steps between checks for a blow-up (besides every sample).
pub const CHECK_EVERY: u64 = 20;

/// One way of running the engine: the law's normal resolution and θ, and the integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineMethod {
    /// Normal resolution.
    pub resolution: Resolution,
    /// θ of the θ-method.
    pub theta: f64,
    /// Integrator of the spheres.
    pub integrator: Integrator,
}

impl EngineMethod {
    /// YADE's explicit leapfrog with resolution `r` and θ.
    pub fn leapfrog(r: Resolution, theta: f64) -> Self {
        Self {
            resolution: r,
            theta,
            integrator: Integrator::Leapfrog,
        }
    }

    /// The implicit self-coupling integrator ([`crate::engine::self_coupling`]) with resolution `r`
    /// and θ.
    pub fn implicit(r: Resolution, theta: f64) -> Self {
        Self {
            resolution: r,
            theta,
            integrator: Integrator::Implicit,
        }
    }

    /// Human-readable name, e.g. `res 0, θ=0.55, leapfrog`.
    pub fn label(&self) -> String {
        format!(
            "res {}, θ={}, {}",
            self.resolution as i32,
            self.theta,
            self.integrator.name()
        )
    }

    /// Name for CSV files, e.g. `res0_theta0.55_leapfrog`.
    pub fn id(&self) -> String {
        format!(
            "res{}_theta{}_{}",
            self.resolution as i32,
            self.theta,
            self.integrator.name()
        )
    }

    /// Parse an id written by [`EngineMethod::id`] (also without the integrator suffix, which
    /// then means YADE's leapfrog).
    pub fn parse(s: &str) -> Option<Self> {
        let rest = s.strip_prefix("res")?;
        let (r, rest) = rest.split_once("_theta")?;
        let (theta, integ) = match rest.split_once('_') {
            Some((t, i)) => (t, Some(i)),
            None => (rest, None),
        };
        let resolution = Resolution::from_index(r.parse().ok()?)?;
        let theta: f64 = theta.parse().ok()?;
        if !(theta > 0.0 && theta <= 1.0) {
            return None;
        }
        let integrator = match integ {
            None => Integrator::Leapfrog,
            Some(name) => Integrator::from_name(name)?,
        };
        Some(Self {
            resolution,
            theta,
            integrator,
        })
    }

    /// Set this method on a simulation.
    pub fn apply(&self, sim: &mut Simulation) {
        sim.law.resolution = self.resolution;
        sim.law.theta = self.theta;
        sim.integrator = self.integrator;
    }
}

/// Resolution 0 (the only one that honours keps, `docs/choosing-a-method.md`) with YADE's
/// θ = 0.55 and the trapezoid θ = 0.5, each with YADE's leapfrog and with the implicit
/// integrator (each chart picks its own default list from these).
pub fn resolution0_methods() -> Vec<EngineMethod> {
    let mut v = Vec::new();
    for integ in [Integrator::Leapfrog, Integrator::Implicit] {
        for theta in [0.55, 0.5] {
            v.push(EngineMethod {
                resolution: Resolution::Exact,
                theta,
                integrator: integ,
            });
        }
    }
    v
}

/// A sheared state to continue from, and what it is.
#[derive(Clone)]
pub struct Prepared {
    /// The state.
    pub snapshot: Snapshot,
    /// Time scales of the smallest sphere.
    pub scales: TimeScales,
    /// Shear rate γ̇ [1/s].
    pub gdot: f64,
    /// Spheres.
    pub n: usize,
    /// Fluid viscosity η₀.
    pub eta: f64,
    /// The time step it was prepared with.
    pub dt: f64,
    /// Steps of the preparation.
    pub steps: u64,
    /// Shear strain of the preparation (post-compression for a suspension).
    pub strain: f64,
    /// Volume fraction (with the roughness layer).
    pub phi: f64,
    /// Density of the spheres.
    pub density: f64,
}

/// The smallest width of the cell over the flip range of simple shear (the xy tilt between
/// −½ and ½ of the y side, where YADE's flipFlippable keeps it).
pub fn min_width_under_shear(h: &Mat3) -> f64 {
    [-0.5, 0.0, 0.5]
        .iter()
        .map(|&s| {
            let mut g = *h;
            g[(0, 1)] = s * h[(1, 1)];
            crate::engine::neighbors::perpendicular_widths(&g)
                .into_iter()
                .fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min)
}

impl Prepared {
    /// A simulation continuing from this state (time step still the preparation's).
    pub fn simulation(&self) -> Simulation {
        Simulation::from_snapshot(self.snapshot.clone())
    }

    /// Check that with detection factor `df` a pair can interact through one periodic image
    /// only (interactions are keyed by the pair, not by the image): the largest reach
    /// df (r_i + r_j) must be below half the cell's smallest width over the flip range.
    pub fn check_images(&self, df: f64) -> Result<(), Error> {
        let sim = self.simulation();
        let reach = 2.0 * df * sim.particles.max_radius();
        let half = 0.5 * min_width_under_shear(&sim.cell.h);
        if reach < half {
            Ok(())
        } else {
            Err(Error::Config {
                path: "chart".into(),
                source: crate::error::ConfigError::new(
                    "detection_factor",
                    df.to_string(),
                    format!(
                        "the reach {reach:.3} of the largest pair is not below half the cell's \
                         smallest width ({half:.3}) with {} spheres: a pair could interact \
                         through two images; use more spheres or a shorter range",
                        self.n
                    ),
                ),
            })
        }
    }

    /// The same state with spheres of density `density`: masses and inertias scaled, velocities
    /// kept (the Stokes number changes, the microstructure does not).
    pub fn with_density(&self, density: f64) -> Prepared {
        let mut sim = self.simulation();
        let f = density / self.density;
        sim.particles.mass.iter_mut().for_each(|m| *m *= f);
        sim.particles.inertia.iter_mut().for_each(|i| *i *= f);
        sim.material.density = density;
        let scale_t = |t: f64, p: f64| t * f.powf(p);
        Prepared {
            snapshot: sim.snapshot(),
            scales: TimeScales {
                t_contact: scale_t(self.scales.t_contact, 0.5),
                t_rot: scale_t(self.scales.t_rot, 1.0),
                t_tangential: scale_t(self.scales.t_tangential, 1.0),
            },
            density,
            ..self.clone()
        }
    }
}

/// The fluctuating kinetic energy Σ ½ m |v − Lx|² + ½ I |ω − ω_L|², ω_L the spin of L.
pub fn fluctuating_kinetic_energy(sim: &Simulation) -> f64 {
    let (p, l) = (&sim.particles, &sim.cell.vel_grad);
    let spin = affine_spin(l);
    (0..p.len())
        .map(|b| {
            let v = p.vel[b] - mat_vec(l, &p.pos[b]);
            let w = p.ang_vel[b] - spin;
            0.5 * p.mass[b] * v.norm_squared() + 0.5 * p.inertia[b] * w.norm_squared()
        })
        .sum()
}

fn affine_spin(l: &Mat3) -> Vec3 {
    let r = (l - l.transpose()) * 0.5;
    Vec3::new(-r[(1, 2)], r[(0, 2)], -r[(0, 1)])
}

/// Why the state is unphysical, if it is (see the module docs); `ke0` is the fluctuating
/// kinetic energy at the start of the run (NaN: no growth check).
pub fn unphysical(sim: &Simulation, gdot: f64, ke0: f64) -> Option<String> {
    if let Some(why) = crate::drive::run::blow_up(sim) {
        return Some(why);
    }
    for (it, obs) in sim.live_pairs() {
        let st = &it.state;
        if !(st.u.is_finite() && obs.normal_force.iter().all(|x| x.is_finite())) {
            return Some(format!(
                "bodies {} and {}: non-finite gap or force",
                it.i, it.j
            ));
        }
        if st.u <= 0.0 && st.u != -1.0 {
            return Some(format!(
                "bodies {} and {}: non-positive gap u = {:e}",
                it.i, it.j, st.u
            ));
        }
    }
    let p = &sim.particles;
    let l = &sim.cell.vel_grad;
    let spin = affine_spin(l);
    let width = crate::engine::neighbors::perpendicular_widths(&sim.cell.h)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    // The imposed rate: the shear's, or the cell's own where it deforms faster (a protocol's
    // compression at a low γ̇: its fluctuations follow the compression rate, not γ̇).
    let rate = gdot.max(l.amax());
    let limit = RUNAWAY_FACTOR * rate * width;
    for b in 0..p.len() {
        let v = (p.vel[b] - mat_vec(l, &p.pos[b])).norm();
        let w = (p.ang_vel[b] - spin).norm() * p.radius[b];
        if v > limit || w > limit {
            return Some(format!(
                "runaway {} of body {b}: {:.3e} > {RUNAWAY_FACTOR} x the imposed rate {rate:.3e} x cell width = {limit:.3e}",
                if w > v { "rotation" } else { "velocity" },
                v.max(w)
            ));
        }
    }
    if ke0 > 0.0 {
        let ke = fluctuating_kinetic_energy(sim);
        if ke.is_nan() || ke > KE_GROWTH * ke0 {
            return Some(format!(
                "fluctuating kinetic energy grew from {ke0:.3e} to {ke:.3e}"
            ));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_law_change_selects_its_kernel() {
        let susp = Suspension::from_toml(
            "[suspension]\nn = 40\nphi = 0.3\ngdot_star = 1e-3\nstokes = 0.07\nseed = 2\n",
        )
        .unwrap();
        let prep = prepare_packed(&PackedSpec {
            n: 40,
            phi: 0.3,
            seed: 2,
            suspension: susp,
            strain: 1e-3,
            dt_factor: 0.1,
        })
        .unwrap();
        let m = EngineMethod::leapfrog(Resolution::Exact, 0.55);
        let full = continued(&prep, &m, prep.dt, &LawChange::default());
        assert_eq!(full.kernel, prep.simulation().kernel);
        for change in [
            LawChange {
                no_roll_twist: true,
                ..LawChange::default()
            },
            LawChange {
                no_roll_twist: true,
                no_tangential: true,
                ..LawChange::default()
            },
        ] {
            let sim = continued(&prep, &m, prep.dt, &change);
            assert!(!sim.law.roll && !sim.law.twist);
            assert_eq!(sim.law.tangential, !change.no_tangential);
            assert_eq!(
                sim.kernel,
                Kernel::select(&sim.law, &sim.fluid, &sim.material)
            );
            assert_ne!(sim.kernel, full.kernel, "{change:?}");
        }
    }

    #[test]
    fn method_ids_round_trip() {
        for m in resolution0_methods() {
            assert_eq!(EngineMethod::parse(&m.id()), Some(m));
        }
        assert_eq!(
            EngineMethod::parse("res3_theta1"),
            Some(EngineMethod::leapfrog(Resolution::ExactAdim, 1.0))
        );
        assert_eq!(EngineMethod::parse("res4_theta1"), None);
        assert_eq!(EngineMethod::parse("res0_theta0"), None);
        assert_eq!(EngineMethod::parse("res0_theta0.5_magic"), None);
        assert_eq!(
            EngineMethod::parse("res0_theta0.55_implicit"),
            Some(EngineMethod::implicit(Resolution::Exact, 0.55))
        );
    }
}
