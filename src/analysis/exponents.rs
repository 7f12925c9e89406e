//! Local rate exponents R = d ln 𝒫 / d ln γ̇* at constant φ (paper Sec. VI).
//!
//! For each φ, ln 𝒫 (𝒫 = τ* = η_τ γ̇* or p* = η_p γ̇*) is fitted by a third-order polynomial in
//! u − uᵢ, u = ln γ̇*, over a window of neighbouring rates centred on each rate uᵢ; the
//! zeroth-order term of the derivative, i.e. the linear coefficient, is R at uᵢ. With the
//! default window (all rates of the flow curve) this is one cubic per flow curve, differentiated
//! at each rate. Regimes: R → 1 Newtonian, 0.25 ≲ R ≲ 0.75 shear thinning, R → 0 yield stress.

use nalgebra::DMatrix;

use super::error::{AnalysisError, Result};
use super::flowcurves::{distinct, Column, FlowCurves};
use super::lsq;

/// Order of the polynomial (Sec. VI: third).
pub const ORDER: usize = 3;
/// Lower bound of the shear-thinning band.
pub const THINNING_LOW: f64 = 0.25;
/// Upper bound of the shear-thinning band.
pub const THINNING_HIGH: f64 = 0.75;

/// A flow regime read from R.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// R > 0.75: towards a rate-independent viscosity.
    Newtonian,
    /// 0.25 ≤ R ≤ 0.75.
    ShearThinning,
    /// R < 0.25: towards a yield stress.
    YieldStress,
}

impl Regime {
    /// The regime of exponent `r`.
    pub fn of(r: f64) -> Self {
        if r > THINNING_HIGH {
            Regime::Newtonian
        } else if r < THINNING_LOW {
            Regime::YieldStress
        } else {
            Regime::ShearThinning
        }
    }

    /// A short name.
    pub fn name(self) -> &'static str {
        match self {
            Regime::Newtonian => "newtonian",
            Regime::ShearThinning => "shear_thinning",
            Regime::YieldStress => "yield_stress",
        }
    }
}

/// R at one state point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentPoint {
    /// φ.
    pub phi: f64,
    /// γ̇*.
    pub gdot_star: f64,
    /// R_τ.
    pub r_tau: f64,
    /// R_p.
    pub r_p: f64,
}

/// R at each rate of one flow curve: ln 𝒫 against ln γ̇* (rates ascending), cubic fits over
/// `window` neighbouring rates (≥ 4; `None` = all) centred on each rate as far as the ends allow.
pub fn local_exponents(ln_g: &[f64], ln_q: &[f64], window: Option<usize>) -> Vec<f64> {
    let n = ln_g.len();
    let w = window.unwrap_or(n).clamp(ORDER + 1, n);
    (0..n)
        .map(|i| {
            let start = i.saturating_sub(w / 2).min(n - w);
            let idx: Vec<usize> = (start..start + w).collect();
            let a = DMatrix::from_fn(idx.len(), ORDER + 1, |r, k| {
                (ln_g[idx[r]] - ln_g[i]).powi(k as i32)
            });
            let y: Vec<f64> = idx.iter().map(|&k| ln_q[k]).collect();
            lsq::linear(&a, &y, &vec![1.0; idx.len()])[1]
        })
        .collect()
}

/// R_τ and R_p over the (φ, γ̇*) plane. Each φ needs 4 or more distinct rates.
pub fn exponent_map(curves: &FlowCurves, window: Option<usize>) -> Result<Vec<ExponentPoint>> {
    let cols = [Column::Phi, Column::GdotStar, Column::EtaTau, Column::EtaP];
    curves.require(&cols, &cols)?;
    if let Some(w) = window {
        if w < ORDER + 1 {
            return Err(AnalysisError::Option(format!(
                "--window {w}: a cubic needs at least {} rates",
                ORDER + 1
            )));
        }
    }
    let mut out = Vec::new();
    for phi in curves.distinct(Column::Phi) {
        let mut pts: Vec<_> = curves
            .points
            .iter()
            .filter(|p| (p.phi - phi).abs() <= 1e-12 * phi.abs())
            .collect();
        pts.sort_by(|a, b| a.gdot_star.partial_cmp(&b.gdot_star).unwrap());
        let rates = distinct(pts.iter().map(|p| p.gdot_star));
        if rates.len() != pts.len() {
            return Err(AnalysisError::Input(format!(
                "{}: phi = {phi} has repeated gdot_star values; one row per state point",
                curves.source
            )));
        }
        if pts.len() < ORDER + 1 {
            return Err(AnalysisError::Degenerate(format!(
                "rate exponents: the flow curve at phi = {phi} has {} rates; a cubic fit needs \
                 at least {}",
                pts.len(),
                ORDER + 1
            )));
        }
        let ln_g: Vec<f64> = pts.iter().map(|p| p.gdot_star.ln()).collect();
        let ln_tau: Vec<f64> = pts.iter().map(|p| (p.eta_tau * p.gdot_star).ln()).collect();
        let ln_p: Vec<f64> = pts.iter().map(|p| (p.eta_p * p.gdot_star).ln()).collect();
        let rt = local_exponents(&ln_g, &ln_tau, window);
        let rp = local_exponents(&ln_g, &ln_p, window);
        for (k, p) in pts.iter().enumerate() {
            out.push(ExponentPoint {
                phi,
                gdot_star: p.gdot_star,
                r_tau: rt[k],
                r_p: rp[k],
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_a_cubic_in_log_log() {
        // ln q = 1 + 0.5u + 0.02u² − 0.001u³ ⇒ R = 0.5 + 0.04u − 0.003u²
        let ln_g: Vec<f64> = (0..9).map(|k| -20.0 + 1.5 * k as f64).collect();
        let ln_q: Vec<f64> = ln_g
            .iter()
            .map(|u| 1.0 + 0.5 * u + 0.02 * u * u - 0.001 * u * u * u)
            .collect();
        for w in [None, Some(4), Some(5)] {
            let r = local_exponents(&ln_g, &ln_q, w);
            for (u, got) in ln_g.iter().zip(&r) {
                let want = 0.5 + 0.04 * u - 0.003 * u * u;
                assert!((got - want).abs() < 1e-9, "{w:?} {u} {got} {want}");
            }
        }
    }

    #[test]
    fn herschel_bulkley_flow_curve_goes_from_yield_to_thinning() {
        // τ = τy + k γ̇^n ⇒ R = n k γ̇^n / τ: → 0 at low rate, → n at high rate.
        let ln_g: Vec<f64> = (0..25)
            .map(|k| (-9.0 + 0.25 * k as f64) * 10f64.ln())
            .collect();
        let ln_q: Vec<f64> = ln_g
            .iter()
            .map(|u| (1e-3 + 0.5 * (0.5 * u).exp()).ln())
            .collect();
        let r = local_exponents(&ln_g, &ln_q, Some(5));
        for (u, got) in ln_g.iter().zip(&r) {
            let g = u.exp();
            let want = 0.5 * 0.5 * g.powf(0.5) / (1e-3 + 0.5 * g.powf(0.5));
            assert!((got - want).abs() < 0.01, "{g:e} {got} {want}");
        }
        assert_eq!(Regime::of(r[0]), Regime::YieldStress);
        assert_eq!(Regime::of(0.5), Regime::ShearThinning);
        assert_eq!(Regime::of(0.98), Regime::Newtonian);
    }
}
