//! The paper's compress-then-shear protocol (`docs/protocol.md`) and the steady-state summary
//! of a flow-curve point.
//!
//! At the end of every step the controller measures φ′ and sets the next velocity gradient, as a
//! YADE `PyRunner` setting `O.cell.velGrad` would: isotropic compression closing a fixed fraction
//! of the remaining density gap per step, with a shear rate ramped up in proportion to the
//! density reached; then, once |φ − φ′| < tolerance, simple shear until the post-compression
//! strain budget is spent.

use serde::{Deserialize, Serialize};

use crate::config::scene::ProtocolSpec;
use crate::engine::integrator::Integrator;
use crate::engine::simulation::Simulation;
use crate::engine::stress::phi;
use crate::stats::{autocorrelation_estimate, StatsError, SteadyState};
use crate::vec3::Mat3;

/// Phase of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// Isotropic compression with a shear ramp.
    Compression,
    /// Simple shear at the target density.
    Shear,
}

/// The protocol's state between steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// The protocol.
    pub spec: ProtocolSpec,
    /// Roughness (for φ).
    pub eps: f64,
    /// Current phase.
    pub phase: Phase,
    /// Step at which compression stopped.
    pub switch_step: Option<u64>,
    /// Time at the end of that step \[s\].
    pub switch_time: f64,
    /// Post-compression strain at the end of the last step.
    pub strain: f64,
    /// φ at the end of the last step.
    pub phi: f64,
    /// The integrator of the shear phase, kept here while the compression runs with another
    /// ([`Controller::start`]: the coupled integrator's compression is YADE's leapfrog's).
    pub shear_integrator: Option<Integrator>,
}

/// What the controller says after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Next {
    /// Keep going.
    Continue,
    /// The strain budget is spent: the run is complete.
    Done,
}

impl Controller {
    /// A controller at the start of the protocol.
    pub fn new(spec: ProtocolSpec, eps: f64) -> Self {
        Self {
            spec,
            eps,
            phase: Phase::Compression,
            switch_step: None,
            switch_time: 0.0,
            strain: 0.0,
            phi: 0.0,
            shear_integrator: None,
        }
    }

    /// Before the first step: with the coupled integrator, the compression runs with YADE's
    /// leapfrog at the leapfrog's dt (the first dt), and the shear with the coupled one from the
    /// switch on, its dt growing from there by at most 1.5 per step to its accuracy bound.
    /// The compression closes a fixed fraction of the density gap per step
    /// (`compression_gain`), so its step count (about 10⁴) is the same for every integrator
    /// while its physical duration, and with it the state it leaves (how far the shear ramp
    /// has sheared it, how many contacts it has), is set by dt: with the leapfrog's dt it is
    /// the paper's protocol exactly, and the coupled run starts its shear from the state YADE's
    /// would. (With the implicit integrator's dt, 59 times larger at St = 7·10⁻⁴ and
    /// γ̇* = 10⁻³, the compression left about 440 contacts instead of about 20, and the steady
    /// means of a strain-3 point differed from the leapfrog's by 2.5–4.5 replica errors.)
    pub fn start(&mut self, sim: &mut Simulation) {
        if sim.integrator == Integrator::Coupled && self.phase == Phase::Compression {
            self.shear_integrator = Some(Integrator::Coupled);
            sim.integrator = Integrator::Leapfrog;
        }
    }

    /// The steps the whole protocol is expected to take from `sim`'s state (for a progress
    /// bar): the compression closes the fraction `compression_gain` of the density gap per
    /// step until it is below `switch_tolerance`, so it needs about
    /// ln(gap / tolerance) / −ln(1 − gain) more steps; the shear needs strain / (γ̇ dt), dt
    /// being the shear's (the coupled integrator's is strain_per_step / γ̇).
    pub fn expected_steps(&self, sim: &Simulation) -> u64 {
        let s = &self.spec;
        let compression = match self.phase {
            Phase::Compression => {
                let phi_now = phi(&sim.cell, &sim.particles, self.eps);
                let gap = (s.phi - phi_now).abs().max(s.switch_tolerance);
                ((gap / s.switch_tolerance).ln() / -(1.0 - s.compression_gain).ln()).ceil()
            }
            Phase::Shear => 0.0,
        };
        let dt = match self.shear_integrator.unwrap_or(sim.integrator) {
            Integrator::Coupled => sim.coupled.flow_dt(s.gdot),
            _ => sim.dt,
        };
        let shear = ((s.strain - self.strain).max(0.0) / (s.gdot * dt)).ceil();
        sim.iter + (compression + shear) as u64
    }

    fn compression_gradient(&self, phi_now: f64, dt: f64) -> Mat3 {
        let s = &self.spec;
        let next = phi_now + s.compression_gain * (s.phi - phi_now);
        // Python's math.cbrt (yade_scripts/rheology.py) is the C library's.
        let rate = (crate::vec3::libm_cbrt(phi_now / next) - 1.0) / dt;
        let ramp = s.gdot * (phi_now - s.phi_init).abs() / (s.phi - s.phi_init);
        // Built entry by entry, as rheology.py's Matrix3: the off-diagonal zeros are +0.
        Mat3::new(rate, ramp, 0.0, 0.0, rate, 0.0, 0.0, 0.0, rate)
    }

    fn shear_gradient(&self) -> Mat3 {
        let mut l = Mat3::zeros();
        l[(0, 1)] = self.spec.gdot;
        l
    }

    /// Run at the end of step `step` (`sim.time` = its end): set the next velocity gradient,
    /// switch phase when the density is reached, and say whether the run is complete.
    pub fn after_step(&mut self, sim: &mut Simulation, step: u64) -> Next {
        // The end of the step: its start plus the dt it ran with (the coupled integrator has
        // already chosen the next step's dt, so not `time + sim.dt`).
        let end = sim.time;
        self.phi = phi(&sim.cell, &sim.particles, self.eps);
        match self.phase {
            Phase::Compression => {
                if (self.spec.phi - self.phi).abs() < self.spec.switch_tolerance {
                    self.phase = Phase::Shear;
                    self.switch_step = Some(step);
                    self.switch_time = end;
                    self.strain = 0.0;
                    sim.cell.next_vel_grad = Some(self.shear_gradient());
                    if let Some(integrator) = self.shear_integrator.take() {
                        sim.integrator = integrator;
                    }
                } else {
                    sim.cell.next_vel_grad = Some(self.compression_gradient(self.phi, sim.dt));
                }
                Next::Continue
            }
            Phase::Shear => {
                self.strain = self.spec.gdot * (end - self.switch_time);
                if self.strain >= self.spec.strain {
                    Next::Done
                } else {
                    Next::Continue
                }
            }
        }
    }
}

/// One recorded sample of the rheology.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Post-compression strain.
    pub strain: f64,
    /// Whether it belongs to the shear phase.
    pub shear: bool,
    /// Volume fraction.
    pub phi: f64,
    /// Total interparticle stress (nc + sc + nl + sl), row-major.
    pub sigma: [f64; 9],
    /// Its contact part (nc + sc).
    pub sigma_contact: [f64; 9],
    /// Number of asperity contacts.
    pub contacts: usize,
}

/// A steady-state estimate of one run (steady.json, and each replica's in summary.json).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Mean.
    pub mean: f64,
    /// Standard error of the mean.
    pub sem: f64,
    /// Integrated autocorrelation time \[samples\].
    pub tau_int: f64,
    /// Effective number of independent samples.
    pub n_eff: f64,
    /// Whether the series is long enough for the estimator.
    pub reliable: bool,
}

impl From<SteadyState> for Estimate {
    fn from(s: SteadyState) -> Self {
        Self {
            mean: s.mean,
            sem: s.sem,
            tau_int: s.tau_int,
            n_eff: s.n_eff,
            reliable: s.reliable,
        }
    }
}

/// The steady-state rheology of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyRheology {
    /// Samples averaged.
    pub samples: usize,
    /// Strain window [from, to].
    pub window: [f64; 2],
    /// Measured φ.
    pub phi: Estimate,
    /// Shear stress τ = (σxy + σyx)/2.
    pub tau: Estimate,
    /// Pressure p = −tr σ / 3.
    pub p: Estimate,
    /// η_τ = τ / (η₀ γ̇).
    pub eta_tau: Estimate,
    /// η_p = p / (η₀ γ̇).
    pub eta_p: Estimate,
    /// μ = τ / p.
    pub mu: Estimate,
    /// Contact number Z = 2 N_c / N.
    pub z: Estimate,
    /// Contact part of η_τ.
    pub eta_tau_contact: Estimate,
    /// Lubrication part of η_τ.
    pub eta_tau_lubrication: Estimate,
    /// Contact part of η_p.
    pub eta_p_contact: Estimate,
    /// Lubrication part of η_p.
    pub eta_p_lubrication: Estimate,
}

fn shear(s: &[f64; 9]) -> f64 {
    0.5 * (s[1] + s[3])
}

fn pressure(s: &[f64; 9]) -> f64 {
    -(s[0] + s[4] + s[8]) / 3.0
}

/// Steady-state means and errors over the samples with strain in the last `average_strain`.
pub fn steady_rheology(
    samples: &[Sample],
    spec: &ProtocolSpec,
    n: usize,
    eta0: f64,
) -> Result<SteadyRheology, StatsError> {
    let from = spec.strain - spec.average_strain;
    let window: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.shear && s.strain >= from)
        .collect();
    let scale = 1.0 / (eta0 * spec.gdot);
    let series = |f: &dyn Fn(&Sample) -> f64| -> Result<Estimate, StatsError> {
        let x: Vec<f64> = window.iter().map(|s| f(s)).collect();
        autocorrelation_estimate(&x).map(Estimate::from)
    };
    let lub = |s: &Sample| std::array::from_fn::<f64, 9, _>(|k| s.sigma[k] - s.sigma_contact[k]);
    Ok(SteadyRheology {
        samples: window.len(),
        window: [from, spec.strain],
        phi: series(&|s| s.phi)?,
        tau: series(&|s| shear(&s.sigma))?,
        p: series(&|s| pressure(&s.sigma))?,
        eta_tau: series(&|s| shear(&s.sigma) * scale)?,
        eta_p: series(&|s| pressure(&s.sigma) * scale)?,
        mu: series(&|s| shear(&s.sigma) / pressure(&s.sigma))?,
        z: series(&|s| 2.0 * s.contacts as f64 / n as f64)?,
        eta_tau_contact: series(&|s| shear(&s.sigma_contact) * scale)?,
        eta_tau_lubrication: series(&|s| shear(&lub(s)) * scale)?,
        eta_p_contact: series(&|s| pressure(&s.sigma_contact) * scale)?,
        eta_p_lubrication: series(&|s| pressure(&lub(s)) * scale)?,
    })
}

/// Samples read back from a protocol run's `timeseries.csv` (rheodem's or YADE's
/// `yade_scripts/rheology.py`, same columns).
pub fn samples_from_timeseries(t: &crate::drive::compare::Table) -> Result<Vec<Sample>, String> {
    let col = |name: &str| {
        t.column(name)
            .ok_or_else(|| format!("timeseries has no column `{name}`"))
    };
    let axes = ["xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"];
    let part = |p: &str| -> Result<Vec<Vec<f64>>, String> {
        axes.iter().map(|a| col(&format!("{p}_{a}"))).collect()
    };
    let (nc, sc, nl, sl) = (part("nc")?, part("sc")?, part("nl")?, part("sl")?);
    let (strain, phase, phi, contacts) =
        (col("strain")?, col("phase")?, col("phi")?, col("contacts")?);
    Ok((0..t.rows.len())
        .map(|k| {
            let mut sigma = [0.0; 9];
            let mut sigma_contact = [0.0; 9];
            for a in 0..9 {
                sigma_contact[a] = nc[a][k] + sc[a][k];
                sigma[a] = nc[a][k] + sc[a][k] + nl[a][k] + sl[a][k];
            }
            Sample {
                strain: strain[k],
                shear: phase[k] == 1.0,
                phi: phi[k],
                sigma,
                sigma_contact,
                contacts: contacts[k] as usize,
            }
        })
        .collect())
}
