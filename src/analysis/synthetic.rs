//! Synthetic flow curves with noise of known size, for validation and the committed examples.
//!
//! * [`paper_scaling_params`]: Eq. (5) with the paper's φc = 0.6404, y/zν = 0.270, 1/zν = 0.233,
//!   ω/z = 0.31 (Sec. V). The paper does not publish its scaling functions; the polynomial
//!   coefficients here were chosen (by a fit to a smooth Newtonian-to-yield crossover,
//!   f ~ |x|^−α for x → −∞ and f ~ x^y for x → +∞, over the x range of the fine grid) so that
//!   the flow curves look like the paper's: μc ≈ 0.05–0.1 at jamming, a shear correction of a few
//!   to 25 % for γ̇* ≤ 3×10⁻⁶ and a pressure correction ten times weaker.
//! * [`SgrParams::paper_coarse`]: Eqs. (6)–(9) with the paper's coarse-range parameters.
//!
//! Noise: each viscosity is multiplied by (1 + ε N(0, 1)) with ε its relative SEM, and the SEM
//! written is ε times the noiseless value, so χ²/DOF of a correct fit is 1 on average. μ, p* and
//! J are computed from the noisy viscosities. The RNG is ChaCha8 seeded by [`Noise::seed`].

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::error::Result;
use super::flowcurves::{FlowCurves, FlowPoint};
use super::scaling::{Quantity, ScalingParams};
use super::sgr::SgrParams;

/// Eq. (5) with the paper's exponents and this crate's scaling functions (see module docs).
pub fn paper_scaling_params() -> ScalingParams {
    ScalingParams {
        phi_c: 0.6404,
        y_over_znu: 0.270,
        one_over_znu: 0.233,
        omega_over_z: 0.31,
        f_tau: [-3.0007, 2.7906, -2.0985, -1.7278, 1.8542, 1.4266],
        g_tau: [-0.2926, 2.2325, -0.5, 0.3],
        f_p: [-0.6981, 3.5906, -2.4985, -1.7278, 1.8542, 1.4266],
        g_p: [-0.0050, 3.2315],
    }
}

/// Relative noise and seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Relative SEM of η_τ.
    pub rel_tau: f64,
    /// Relative SEM of η_p.
    pub rel_p: f64,
    /// RNG seed.
    pub seed: u64,
}

/// The rates of the paper's campaigns: 10⁻⁹ to 10⁻³, two per decade (13 values).
pub fn paper_rates() -> Vec<f64> {
    (0..13).map(|k| 10f64.powf(-9.0 + 0.5 * k as f64)).collect()
}

/// The fine φ grid, 0.634 to 0.645 by 0.001 (12 values; Sec. III).
pub fn fine_phis() -> Vec<f64> {
    (0..12).map(|k| ((634 + k) as f64) * 1e-3).collect()
}

/// The coarse φ grid, 0.40 to 0.84 by 0.02 (23 values; Sec. III).
pub fn coarse_phis() -> Vec<f64> {
    (0..23).map(|k| ((40 + 2 * k) as f64) * 1e-2).collect()
}

fn point(
    phi: f64,
    g: f64,
    eta_tau: f64,
    eta_p: f64,
    noise: &Noise,
    rng: &mut ChaCha8Rng,
) -> FlowPoint {
    let n = Normal::new(0.0, 1.0).expect("unit normal");
    let et = eta_tau * (1.0 + noise.rel_tau * n.sample(rng));
    let ep = eta_p * (1.0 + noise.rel_p * n.sample(rng));
    let mu = et / ep;
    FlowPoint {
        phi,
        gdot_star: g,
        eta_tau: et,
        eta_tau_sem: noise.rel_tau * eta_tau,
        eta_p: ep,
        eta_p_sem: noise.rel_p * eta_p,
        mu,
        mu_sem: mu * (noise.rel_tau.powi(2) + noise.rel_p.powi(2)).sqrt(),
        z: f64::NAN,
        p_star: ep * g,
        j: 1.0 / ep,
    }
}

/// Flow curves from Eq. (5) on the grid `phis` × `rates`.
pub fn scaling_curves(
    params: &ScalingParams,
    phis: &[f64],
    rates: &[f64],
    noise: &Noise,
) -> FlowCurves {
    let mut rng = ChaCha8Rng::seed_from_u64(noise.seed);
    let mut pts = Vec::new();
    for &phi in phis {
        for &g in rates {
            let tau = params.eval(Quantity::Tau, phi, g);
            let p = params.eval(Quantity::P, phi, g);
            pts.push(point(phi, g, tau / g, p / g, noise, &mut rng));
        }
    }
    FlowCurves::from_points(
        format!("synthetic critical scaling (seed {})", noise.seed),
        pts,
    )
}

/// Flow curves from the SGR prediction, Eq. (10), on the grid `phis` × `rates`.
pub fn sgr_curves(
    params: &SgrParams,
    phis: &[f64],
    rates: &[f64],
    noise: &Noise,
) -> Result<FlowCurves> {
    let mut rng = ChaCha8Rng::seed_from_u64(noise.seed);
    let mut pts = Vec::new();
    for &phi in phis {
        for &g in rates {
            let pr = params.predict(phi, g)?;
            pts.push(point(phi, g, pr.eta_tau, pr.eta_p, noise, &mut rng));
        }
    }
    Ok(FlowCurves::from_points(
        format!("synthetic SGR (seed {})", noise.seed),
        pts,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_are_the_papers_ranges() {
        let r = paper_rates();
        assert_eq!(r.len(), 13);
        assert!((r[0] - 1e-9).abs() < 1e-21 && (r[12] - 1e-3).abs() < 1e-15);
        assert!((r[7] - 3.162e-6).abs() < 1e-9);
        assert_eq!(fine_phis()[0], 0.634);
        assert!((fine_phis()[11] - 0.645).abs() < 1e-15);
        assert!((coarse_phis()[22] - 0.84).abs() < 1e-15);
    }

    #[test]
    fn same_seed_same_data_and_noise_has_the_stated_size() {
        let p = paper_scaling_params();
        let noise = Noise {
            rel_tau: 0.02,
            rel_p: 0.01,
            seed: 7,
        };
        let a = scaling_curves(&p, &fine_phis(), &paper_rates(), &noise);
        let b = scaling_curves(&p, &fine_phis(), &paper_rates(), &noise);
        let eta = |c: &FlowCurves| -> Vec<(f64, f64)> {
            c.points.iter().map(|q| (q.eta_tau, q.eta_p)).collect()
        };
        assert_eq!(eta(&a), eta(&b));
        // standardised deviations have unit variance (156 draws: 3σ band ≈ ±0.34)
        let z: Vec<f64> = a
            .points
            .iter()
            .map(|q| {
                let truth = p.eval(Quantity::P, q.phi, q.gdot_star) / q.gdot_star;
                (q.eta_p - truth) / q.eta_p_sem
            })
            .collect();
        let var = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
        assert!((var - 1.0).abs() < 0.34, "{var}");
    }

    #[test]
    fn synthetic_curves_are_physical() {
        // Stresses rise with φ and γ̇*; μ at jamming of order 0.1, as in the paper.
        let p = paper_scaling_params();
        for &g in &paper_rates() {
            let mut last = 0.0;
            for &phi in &fine_phis() {
                let v = p.eval(Quantity::P, phi, g);
                assert!(v > last);
                last = v;
            }
        }
        let mu = p.eval(Quantity::Tau, 0.6404, 1e-8) / p.eval(Quantity::P, 0.6404, 1e-8);
        assert!(mu > 0.05 && mu < 0.15, "{mu}");
    }
}
