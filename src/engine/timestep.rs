//! The time step: fixed, or YADE's `GlobalStiffnessTimeStepper` (`pkg/dem/GlobalStiffnessTimeStepper.cpp`).
//!
//! The stepper sums, per body, the diagonal translational stiffness n²(kn − ks) + ks and the
//! rotational stiffness ks r² (n_y² + n_z², …) of its loaded interactions (those with a non-zero
//! normal force; the asperity stiffness keps·kn is not counted, as in YADE), and takes
//! dt = √2 · safety · √min(m / k_max, I / k_rot,min). With `visc_el` it also bounds dt by
//! 2 · safety · min(m / c_max, I / c_rot,min) from the viscous coefficients cn = 3ν_n/(2u) and
//! cs = ν_t. The new dt may grow by at most 5 % per update and never exceeds `maxDt` (`max_dt`,
//! unbounded by default). It runs after the integrator, so the dt it sets applies from the next
//! step (step 0 runs at `first_dt`, the `O.dt` a script sets, by default YADE's `Scene.dt` =
//! 1e-8); before any loaded interaction it uses `defaultDt` (`default_dt`), by default
//! safety · `PWaveTimeStep` = safety · min r/√(E/ρ).

use std::fmt;

use crate::engine::simulation::Simulation;
use crate::vec3::Vec3;

/// Which limit set the time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Constraint {
    /// √(m/k): translation against the contact stiffness.
    ElasticTranslation,
    /// √(I/k_rot): rotation against the tangential stiffness.
    ElasticRotation,
    /// m/c: translation against the lubrication dashpots.
    ViscousTranslation,
    /// I/c_rot: rotation against the tangential lubrication dashpot.
    ViscousRotation,
    /// No loaded interaction yet: the P-wave time step.
    PWave,
}

impl fmt::Display for Constraint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::ElasticTranslation => "contact stiffness, translation (sqrt(m/k))",
            Self::ElasticRotation => "contact stiffness, rotation (sqrt(I/k_rot))",
            Self::ViscousTranslation => "lubrication, translation (m/c_n)",
            Self::ViscousRotation => "tangential lubrication, rotation (I/c_rot)",
            Self::PWave => "P-wave time step (no loaded contact yet)",
        })
    }
}

/// YADE's default `Scene.dt`, the step 0 of a run whose dt is left to the time stepper.
pub const YADE_DEFAULT_DT: f64 = 1e-8;

/// `Shop::PWaveTimeStep`: min over spheres of r / √(E/ρ), each sphere with its own material's
/// Young's modulus E (`young`, per sphere) and ρ recomputed from its mass.
pub fn pwave_time_step(young: &[f64], radius: &[f64], mass: &[f64]) -> f64 {
    radius
        .iter()
        .zip(mass)
        .zip(young)
        .map(|((r, m), e)| {
            let density = m / ((4. / 3.) * std::f64::consts::PI * r.powf(3.));
            r / (e / density).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

fn no_max_dt() -> f64 {
    f64::MAX
}

/// The stepper's state between updates.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct StiffnessTimeStepper {
    /// `timestepSafetyCoefficient`.
    pub safety: f64,
    /// `viscEl`.
    pub visc_el: bool,
    /// `timeStepUpdateInterval`.
    pub every: u64,
    default_dt: f64,
    /// `maxDt`: the largest dt set (`f64::MAX`, YADE's default: no bound).
    #[serde(default = "no_max_dt")]
    pub max_dt: f64,
    previous_dt: f64,
    computed_once: bool,
    /// The constraint that set the last dt.
    pub binding: Constraint,
}

impl StiffnessTimeStepper {
    /// A stepper whose fallback dt is `default_dt`.
    pub fn new(safety: f64, visc_el: bool, every: u64, default_dt: f64) -> Self {
        Self {
            safety,
            visc_el,
            every,
            default_dt,
            max_dt: f64::MAX,
            previous_dt: f64::MAX,
            computed_once: false,
            binding: Constraint::PWave,
        }
    }

    /// The same stepper with YADE's `maxDt` bound.
    pub fn with_max_dt(mut self, max_dt: f64) -> Self {
        self.max_dt = max_dt;
        self
    }

    /// Run at the end of step `iter` (YADE's `isActivated` rule), setting `sim.dt` for the next.
    pub fn after_step(&mut self, sim: &mut Simulation, iter: u64) {
        if self.computed_once && !iter.is_multiple_of(self.every) && iter >= 2 {
            return;
        }
        match self.compute(sim) {
            Some((dt, c)) => {
                // YADE: previousDt = min(min(newDt, maxDt), 1.05 previousDt).
                self.previous_dt = dt.min(self.max_dt).min(1.05 * self.previous_dt);
                sim.dt = self.previous_dt;
                self.binding = c;
                self.computed_once = true;
            }
            None if !self.computed_once => {
                sim.dt = self.default_dt;
                self.binding = Constraint::PWave;
            }
            None => {}
        }
    }

    /// The smallest per-body limit and which constraint gave it; `None` without loaded contacts.
    pub fn compute(&self, sim: &Simulation) -> Option<(f64, Constraint)> {
        let n = sim.particles.len();
        let mut k = vec![Vec3::zeros(); n];
        let mut kr = vec![Vec3::zeros(); n];
        let mut c = vec![Vec3::zeros(); n];
        let mut cr = vec![Vec3::zeros(); n];
        for (it, obs) in sim.live_pairs() {
            if crate::vec3::norm_squared(&obs.normal_force) == 0. {
                continue;
            }
            let nrm = it.normal.unwrap_or_else(Vec3::zeros);
            let n2 = Vec3::new(nrm.x * nrm.x, nrm.y * nrm.y, nrm.z * nrm.z);
            let perp = Vec3::new(n2.y + n2.z, n2.x + n2.z, n2.x + n2.y);
            let (kn, ks) = (it.params.kn, it.params.ks);
            let diag = n2 * (kn - ks) + Vec3::repeat(ks);
            let rdiag = perp * ks;
            let (i, j) = (it.i as usize, it.j as usize);
            k[i] += diag;
            k[j] += diag;
            kr[i] += rdiag * sim.particles.radius[i].powi(2);
            kr[j] += rdiag * sim.particles.radius[j].powi(2);
            if self.visc_el {
                let (cn, cs) = (obs.cn, obs.cs);
                let vd = n2 * (cn - cs) + Vec3::repeat(cs);
                let vr = perp * cs;
                c[i] += vd;
                c[j] += vd;
                cr[i] += vr * sim.particles.radius[i].powi(2);
                cr[j] += vr * sim.particles.radius[j].powi(2);
            }
        }
        let inv_or_max = |num: f64, den: f64| if den != 0. { num / den } else { f64::MAX };
        let mut best: Option<(f64, Constraint)> = None;
        let mut offer = |dt: f64, what: Constraint| {
            if best.is_none_or(|(b, _)| dt < b) {
                best = Some((dt, what));
            }
        };
        for b in 0..n {
            // A fixed body sets no limit (YADE asks only its dynamic bodies).
            if k[b] == Vec3::zeros() || sim.particles.blocked_dofs(b).is_fixed() {
                continue;
            }
            let (m, inertia) = (sim.particles.mass[b], sim.particles.inertia[b]);
            let t2 = inv_or_max(m, k[b].max());
            let r2 = [kr[b].x, kr[b].y, kr[b].z]
                .iter()
                .map(|&x| inv_or_max(inertia, x))
                .fold(f64::MAX, f64::min);
            let (dt_el, what_el) = if t2 <= r2 {
                (
                    1.41044 * self.safety * t2.sqrt(),
                    Constraint::ElasticTranslation,
                )
            } else {
                (
                    1.41044 * self.safety * r2.sqrt(),
                    Constraint::ElasticRotation,
                )
            };
            offer(dt_el, what_el);
            if self.visc_el {
                let tv = inv_or_max(m, c[b].max());
                let rv = [cr[b].x, cr[b].y, cr[b].z]
                    .iter()
                    .map(|&x| inv_or_max(inertia, x))
                    .fold(f64::MAX, f64::min);
                let (dt_v, what_v) = if tv <= rv {
                    (2. * self.safety * tv, Constraint::ViscousTranslation)
                } else {
                    (2. * self.safety * rv, Constraint::ViscousRotation)
                };
                offer(dt_v, what_v);
            }
        }
        best
    }
}
