//! The rheological observables of a stress tensor (shear stress, pressure, viscosities,
//! friction coefficient), contact numbers, and the cut of a series after a strain.

use super::*;

/// The shear stress τ = (σxy + σyx)/2.
pub fn shear_stress(s: &Tensor) -> f64 {
    0.5 * (s[1] + s[3])
}

/// The pressure p = −(σxx + σyy + σzz)/3.
pub fn pressure(s: &Tensor) -> f64 {
    -(s[0] + s[4] + s[8]) / 3.0
}

/// The component-wise sum of two tensors (e.g. normal + shear contact stress).
pub fn add_tensors(a: &Tensor, b: &Tensor) -> Tensor {
    std::array::from_fn(|i| a[i] + b[i])
}

/// The sample-by-sample sum of two tensor series of equal length.
pub fn add_tensor_series(a: &[Tensor], b: &[Tensor]) -> Result<Vec<Tensor>, StatsError> {
    if a.len() != b.len() {
        return Err(StatsError::LengthMismatch {
            left: a.len(),
            right: b.len(),
        });
    }
    Ok(a.iter().zip(b).map(|(x, y)| add_tensors(x, y)).collect())
}

/// The rheological observables of one stress sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rheology {
    /// τ = (σxy + σyx)/2.
    pub tau: f64,
    /// p = −tr σ / 3.
    pub p: f64,
    /// η_τ = τ / (η₀ γ̇).
    pub eta_tau: f64,
    /// η_p = p / (η₀ γ̇).
    pub eta_p: f64,
    /// μ = η_τ / η_p = τ / p (infinite or NaN where p = 0).
    pub mu: f64,
}

fn viscous_scale(shear_rate: f64, eta0: f64) -> Result<f64, StatsError> {
    let scale = eta0 * shear_rate;
    if scale.is_finite() && scale != 0.0 {
        Ok(scale)
    } else {
        Err(StatsError::BadScale { shear_rate, eta0 })
    }
}

fn rheology_scaled(s: &Tensor, scale: f64) -> Rheology {
    let tau = shear_stress(s);
    let p = pressure(s);
    Rheology {
        tau,
        p,
        eta_tau: tau / scale,
        eta_p: p / scale,
        mu: tau / p,
    }
}

/// τ, p, η_τ, η_p and μ of one stress sample at shear rate γ̇ with solvent viscosity η₀. Fails
/// when η₀γ̇ is zero or not finite.
pub fn rheology(s: &Tensor, shear_rate: f64, eta0: f64) -> Result<Rheology, StatsError> {
    Ok(rheology_scaled(s, viscous_scale(shear_rate, eta0)?))
}

/// Time series of the rheological observables, one entry per stress sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RheologySeries {
    /// τ = (σxy + σyx)/2.
    pub tau: Vec<f64>,
    /// p = −tr σ / 3.
    pub p: Vec<f64>,
    /// η_τ = τ / (η₀ γ̇).
    pub eta_tau: Vec<f64>,
    /// η_p = p / (η₀ γ̇).
    pub eta_p: Vec<f64>,
    /// μ = τ / p.
    pub mu: Vec<f64>,
}

/// [`rheology`] for every sample of a stress series (steady shear: one γ̇ and η₀ for all).
pub fn rheology_series(
    stress: &[Tensor],
    shear_rate: f64,
    eta0: f64,
) -> Result<RheologySeries, StatsError> {
    let scale = viscous_scale(shear_rate, eta0)?;
    let n = stress.len();
    let mut out = RheologySeries {
        tau: Vec::with_capacity(n),
        p: Vec::with_capacity(n),
        eta_tau: Vec::with_capacity(n),
        eta_p: Vec::with_capacity(n),
        mu: Vec::with_capacity(n),
    };
    for s in stress {
        let r = rheology_scaled(s, scale);
        out.tau.push(r.tau);
        out.p.push(r.p);
        out.eta_tau.push(r.eta_tau);
        out.eta_p.push(r.eta_p);
        out.mu.push(r.mu);
    }
    Ok(out)
}

/// The contact number Z = 2 N_c / N: contacts per particle, each contact shared by two.
pub fn contact_number(contacts: usize, particles: usize) -> Result<f64, StatsError> {
    if particles == 0 {
        return Err(StatsError::NoParticles);
    }
    Ok(2.0 * contacts as f64 / particles as f64)
}

/// [`contact_number`] for every sample of a contact-count series.
pub fn contact_number_series(contacts: &[usize], particles: usize) -> Result<Vec<f64>, StatsError> {
    contacts
        .iter()
        .map(|&c| contact_number(c, particles))
        .collect()
}

/// The tail of `x` from the first sample whose accumulated strain is at least `start` (e.g. the
/// steady part after the transient: the paper averages over the last 7.5 strains). `strain` runs
/// alongside `x` and must not decrease; empty when no sample reaches `start`.
pub fn after_strain<'a>(x: &'a [f64], strain: &[f64], start: f64) -> Result<&'a [f64], StatsError> {
    if x.len() != strain.len() {
        return Err(StatsError::LengthMismatch {
            left: x.len(),
            right: strain.len(),
        });
    }
    let first = strain.partition_point(|&s| s < start);
    Ok(&x[first..])
}
