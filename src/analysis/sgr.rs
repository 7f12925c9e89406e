//! Soft granular rheology, the μ(J, p*) rheology of the paper (Sec. VII, Eqs. (6)–(10)).
//!
//! * Eq. (6): φ(J, p*)/φc(p*) = 1 − aφ J^bφ
//! * Eq. (7): μ(J, p*)/μc(p*) = 1 + aμ J^bμ
//! * Eq. (8): φc(p*)/φc(0) = 1 + cφ p*^dφ
//! * Eq. (9): μc(p*)/μc(0) = 1 − cμ p*^dμ
//!
//! with J = η₀γ̇/p = 1/η_p and p* = p/E = η_p γ̇*. φc(0) is held fixed (from the critical
//! scaling fit, or given). The φ law is fitted to φ by unweighted least squares (φ is a control
//! variable without an SEM); the μ law to μ weighted by its SEM. Errors are delete-one-state-
//! point jackknife estimates. The asymptotic exponents (Sec. VII): y ≈ 1/dφ,
//! zν ≈ 1/dφ + 1/bφ, α ≈ 1/bφ, y/zν ≈ bφ/(bφ + dφ).
//!
//! Prediction, Eq. (10): Eqs. (6) and (8) with J = 1/η_p and p* = η_p γ̇* give one equation for
//! η_p at given (φ, γ̇*),
//! h(η) = (1 + cφ (η γ̇*)^dφ)(1 − aφ η^−bφ) − φ/φc(0) = 0,
//! solved by Brent's method on ln η. For η ≤ aφ^(1/bφ) the second factor is ≤ 0 so h < 0; above
//! it both factors are positive and increasing, so the root is unique and is bracketed by
//! [aφ^(1/bφ), η_hi] with η_hi found by doubling. Then η_τ = μ(J, p*) η_p.

use nalgebra::DMatrix;

use super::error::{AnalysisError, Result};
use super::flowcurves::{distinct, Column, FlowCurves, Selection};
use super::jackknife;
use super::lsq::{self, Options, Problem};
use super::roots;

/// The fitted parameters, in the order of [`SgrParams::fitted`] (also the JSON keys).
pub const FITTED: [&str; 9] = [
    "a_phi", "b_phi", "c_phi", "d_phi", "mu_c0", "a_mu", "b_mu", "c_mu", "d_mu",
];

/// The derived critical exponents, in the order of [`SgrParams::derived`].
pub const DERIVED: [&str; 4] = ["y", "znu", "alpha", "y_over_znu"];

/// Parameters of Eqs. (6)–(9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SgrParams {
    /// φc(0), the rigid-limit jamming point (held fixed).
    pub phi_c0: f64,
    /// aφ of Eq. (6).
    pub a_phi: f64,
    /// bφ of Eq. (6).
    pub b_phi: f64,
    /// cφ of Eq. (8).
    pub c_phi: f64,
    /// dφ of Eq. (8).
    pub d_phi: f64,
    /// μc(0) of Eq. (9).
    pub mu_c0: f64,
    /// aμ of Eq. (7).
    pub a_mu: f64,
    /// bμ of Eq. (7).
    pub b_mu: f64,
    /// cμ of Eq. (9).
    pub c_mu: f64,
    /// dμ of Eq. (9).
    pub d_mu: f64,
}

impl SgrParams {
    /// The paper's coarse-range fit (Sec. VII) with φc(0) = 0.6404.
    pub fn paper_coarse() -> Self {
        Self {
            phi_c0: 0.6404,
            a_phi: 0.404,
            b_phi: 0.36,
            c_phi: 2.79,
            d_phi: 0.79,
            mu_c0: 0.083,
            a_mu: 50.5,
            b_mu: 0.447,
            c_mu: 1.662,
            d_mu: 0.655,
        }
    }

    /// The nine fitted values in [`FITTED`] order.
    pub fn fitted(&self) -> [f64; 9] {
        [
            self.a_phi, self.b_phi, self.c_phi, self.d_phi, self.mu_c0, self.a_mu, self.b_mu,
            self.c_mu, self.d_mu,
        ]
    }

    /// From φc(0) and the nine values in [`FITTED`] order.
    pub fn from_fitted(phi_c0: f64, v: &[f64]) -> Self {
        Self {
            phi_c0,
            a_phi: v[0],
            b_phi: v[1],
            c_phi: v[2],
            d_phi: v[3],
            mu_c0: v[4],
            a_mu: v[5],
            b_mu: v[6],
            c_mu: v[7],
            d_mu: v[8],
        }
    }

    /// y ≈ 1/dφ, zν ≈ 1/dφ + 1/bφ, α ≈ 1/bφ, y/zν ≈ bφ/(bφ + dφ) (Sec. VII).
    pub fn derived(&self) -> [f64; 4] {
        [
            1.0 / self.d_phi,
            1.0 / self.d_phi + 1.0 / self.b_phi,
            1.0 / self.b_phi,
            self.b_phi / (self.b_phi + self.d_phi),
        ]
    }

    /// φc(p*) of Eq. (8).
    pub fn phi_c(&self, p_star: f64) -> f64 {
        self.phi_c0 * (1.0 + self.c_phi * p_star.powf(self.d_phi))
    }

    /// μc(p*) of Eq. (9).
    pub fn mu_c(&self, p_star: f64) -> f64 {
        self.mu_c0 * (1.0 - self.c_mu * p_star.powf(self.d_mu))
    }

    /// φ(J, p*) of Eqs. (6) and (8).
    pub fn phi(&self, j: f64, p_star: f64) -> f64 {
        self.phi_c(p_star) * (1.0 - self.a_phi * j.powf(self.b_phi))
    }

    /// μ(J, p*) of Eqs. (7) and (9).
    pub fn mu(&self, j: f64, p_star: f64) -> f64 {
        self.mu_c(p_star) * (1.0 + self.a_mu * j.powf(self.b_mu))
    }

    /// η_p at (φ, γ̇*) from Eq. (10), by a bracketed root search.
    pub fn eta_p(&self, phi: f64, gdot_star: f64) -> Result<f64> {
        let fail = |reason: String| AnalysisError::NoRoot {
            phi,
            gdot_star,
            reason,
        };
        if !(phi.is_finite() && phi > 0.0) {
            return Err(fail("phi must be finite and > 0".into()));
        }
        if !(gdot_star.is_finite() && gdot_star >= 0.0) {
            return Err(fail("gdot_star must be finite and >= 0".into()));
        }
        if !(self.a_phi > 0.0 && self.b_phi > 0.0 && self.phi_c0 > 0.0) {
            return Err(fail(format!(
                "needs a_phi > 0, b_phi > 0, phi_c0 > 0 (a_phi = {}, b_phi = {}, phi_c0 = {})",
                self.a_phi, self.b_phi, self.phi_c0
            )));
        }
        let target = phi / self.phi_c0;
        // h in u = ln η.
        let h = |u: f64| {
            let eta = u.exp();
            (1.0 + self.c_phi * (eta * gdot_star).powf(self.d_phi))
                * (1.0 - self.a_phi * eta.powf(-self.b_phi))
                - target
        };
        let u_lo = self.a_phi.ln() / self.b_phi;
        let mut u_hi = u_lo + 1.0;
        let mut tries = 0;
        while h(u_hi) <= 0.0 {
            u_hi = u_lo + 2.0 * (u_hi - u_lo);
            tries += 1;
            if tries > 12 || u_hi > 700.0 {
                return Err(fail(format!(
                    "phi/phi_c(0) = {target} is not reached for any eta_p up to {:e} (with \
                     gdot_star = 0 or c_phi <= 0 the relation has no root for phi >= phi_c(0))",
                    u_hi.min(700.0).exp()
                )));
            }
        }
        let u = roots::brent(h, u_lo, u_hi, 1e-13).map_err(|e| fail(e.to_string()))?;
        Ok(u.exp())
    }

    /// The prediction at (φ, γ̇*): (η_p, η_τ, μ) with η_τ = μ(J, p*) η_p.
    pub fn predict(&self, phi: f64, gdot_star: f64) -> Result<Prediction> {
        let eta_p = self.eta_p(phi, gdot_star)?;
        let j = 1.0 / eta_p;
        let p_star = eta_p * gdot_star;
        let mu = self.mu(j, p_star);
        Ok(Prediction {
            phi,
            gdot_star,
            eta_p,
            eta_tau: mu * eta_p,
            mu,
            j,
            p_star,
        })
    }
}

/// An SGR prediction at one state point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// φ.
    pub phi: f64,
    /// γ̇*.
    pub gdot_star: f64,
    /// Predicted η_p (root of Eq. (10)).
    pub eta_p: f64,
    /// Predicted η_τ = μ η_p.
    pub eta_tau: f64,
    /// Predicted μ(J, p*).
    pub mu: f64,
    /// J = 1/η_p.
    pub j: f64,
    /// p* = η_p γ̇*.
    pub p_star: f64,
}

/// The data an SGR fit reads.
#[derive(Debug, Clone, PartialEq)]
pub struct SgrData {
    /// φ.
    pub phi: Vec<f64>,
    /// J.
    pub j: Vec<f64>,
    /// p*.
    pub p_star: Vec<f64>,
    /// μ.
    pub mu: Vec<f64>,
    /// SEM of μ.
    pub mu_sem: Vec<f64>,
    /// γ̇* (for checks only).
    pub gdot: Vec<f64>,
}

impl SgrData {
    /// From flow curves (columns phi, j, p_star, mu, mu_sem, gdot_star; all finite, > 0).
    pub fn from_curves(fc: &FlowCurves) -> Result<Self> {
        let cols = [
            Column::Phi,
            Column::GdotStar,
            Column::J,
            Column::PStar,
            Column::Mu,
            Column::MuSem,
        ];
        fc.require(&cols, &cols)?;
        let p = &fc.points;
        Ok(Self {
            phi: p.iter().map(|q| q.phi).collect(),
            j: p.iter().map(|q| q.j).collect(),
            p_star: p.iter().map(|q| q.p_star).collect(),
            mu: p.iter().map(|q| q.mu).collect(),
            mu_sem: p.iter().map(|q| q.mu_sem).collect(),
            gdot: p.iter().map(|q| q.gdot_star).collect(),
        })
    }

    /// Number of state points.
    pub fn len(&self) -> usize {
        self.phi.len()
    }

    /// Whether there is no state point.
    pub fn is_empty(&self) -> bool {
        self.phi.is_empty()
    }

    /// The state points with these indices.
    pub fn subset(&self, idx: &[usize]) -> Self {
        let pick = |v: &Vec<f64>| idx.iter().map(|&i| v[i]).collect();
        Self {
            phi: pick(&self.phi),
            j: pick(&self.j),
            p_star: pick(&self.p_star),
            mu: pick(&self.mu),
            mu_sem: pick(&self.mu_sem),
            gdot: pick(&self.gdot),
        }
    }
}

/// Residuals of Eqs. (6)+(8): φ_model − φ; parameters (aφ, bφ, cφ, dφ).
pub struct PhiProblem<'a> {
    /// Data.
    pub data: &'a SgrData,
    /// φc(0).
    pub phi_c0: f64,
}

impl Problem for PhiProblem<'_> {
    fn residual_count(&self) -> usize {
        self.data.len()
    }
    fn residuals(&self, t: &[f64], r: &mut [f64]) {
        let d = self.data;
        for i in 0..d.len() {
            let s = 1.0 + t[2] * d.p_star[i].powf(t[3]);
            let q = 1.0 - t[0] * d.j[i].powf(t[1]);
            r[i] = self.phi_c0 * s * q - d.phi[i];
        }
    }
    fn jacobian(&self, t: &[f64], jac: &mut DMatrix<f64>) {
        let d = self.data;
        for i in 0..d.len() {
            let pd = d.p_star[i].powf(t[3]);
            let jb = d.j[i].powf(t[1]);
            let s = 1.0 + t[2] * pd;
            let q = 1.0 - t[0] * jb;
            jac[(i, 0)] = -self.phi_c0 * s * jb;
            jac[(i, 1)] = -self.phi_c0 * s * t[0] * jb * d.j[i].ln();
            jac[(i, 2)] = self.phi_c0 * q * pd;
            jac[(i, 3)] = self.phi_c0 * q * t[2] * pd * d.p_star[i].ln();
        }
    }
}

/// Residuals of Eqs. (7)+(9): (μ_model − μ)/SEM; parameters (μc(0), aμ, bμ, cμ, dμ).
pub struct MuProblem<'a> {
    /// Data.
    pub data: &'a SgrData,
}

impl Problem for MuProblem<'_> {
    fn residual_count(&self) -> usize {
        self.data.len()
    }
    fn residuals(&self, t: &[f64], r: &mut [f64]) {
        let d = self.data;
        for i in 0..d.len() {
            let tt = 1.0 - t[3] * d.p_star[i].powf(t[4]);
            let u = 1.0 + t[1] * d.j[i].powf(t[2]);
            r[i] = (t[0] * tt * u - d.mu[i]) / d.mu_sem[i];
        }
    }
    fn jacobian(&self, t: &[f64], jac: &mut DMatrix<f64>) {
        let d = self.data;
        for i in 0..d.len() {
            let pd = d.p_star[i].powf(t[4]);
            let jb = d.j[i].powf(t[2]);
            let tt = 1.0 - t[3] * pd;
            let u = 1.0 + t[1] * jb;
            let w = 1.0 / d.mu_sem[i];
            jac[(i, 0)] = tt * u * w;
            jac[(i, 1)] = t[0] * tt * jb * w;
            jac[(i, 2)] = t[0] * tt * t[1] * jb * d.j[i].ln() * w;
            jac[(i, 3)] = -t[0] * u * pd * w;
            jac[(i, 4)] = -t[0] * u * t[3] * pd * d.p_star[i].ln() * w;
        }
    }
}

/// Settings of an SGR fit.
#[derive(Debug, Clone, PartialEq)]
pub struct SgrOptions {
    /// φc(0), held fixed.
    pub phi_c0: f64,
    /// Which state points enter.
    pub selection: Selection,
    /// Parameters held fixed, by [`FITTED`] name.
    pub fixed: Vec<(String, f64)>,
    /// Starting values in [`FITTED`] order (default: the paper's coarse fit).
    pub start: Option<[f64; 9]>,
    /// Jackknife blocks: `None` leave-one-out, `Some(0)` none.
    pub jackknife_blocks: Option<usize>,
    /// Solver settings.
    pub lsq: Options,
}

impl SgrOptions {
    /// Defaults with this φc(0).
    pub fn new(phi_c0: f64) -> Self {
        Self {
            phi_c0,
            selection: Selection::default(),
            fixed: Vec::new(),
            start: None,
            jackknife_blocks: None,
            lsq: Options::default(),
        }
    }
}

/// The result of an SGR fit.
#[derive(Debug, Clone, PartialEq)]
pub struct SgrFit {
    /// Best-fit parameters.
    pub params: SgrParams,
    /// Jackknife errors of the [`FITTED`] values (0 when fixed; NaN without jackknife).
    pub errors: [f64; 9],
    /// Curvature errors of the [`FITTED`] values; for the unweighted φ law scaled by the rms
    /// residual.
    pub curvature_errors: [f64; 9],
    /// The [`DERIVED`] exponents.
    pub derived: [f64; 4],
    /// Their jackknife errors.
    pub derived_errors: [f64; 4],
    /// Root-mean-square residual of the φ law.
    pub phi_rms: f64,
    /// χ²/DOF of the μ law.
    pub mu_chi2_dof: f64,
    /// State points used.
    pub n_points: usize,
    /// Jackknife blocks used (0: none).
    pub blocks: usize,
    /// Names of the fixed parameters.
    pub fixed: Vec<String>,
}

fn phi_bounds() -> ([f64; 4], [f64; 4]) {
    ([1e-6, 1e-3, 0.0, 1e-3], [10.0, 5.0, 1e3, 5.0])
}

fn mu_bounds() -> ([f64; 5], [f64; 5]) {
    ([1e-6, 0.0, 1e-3, 0.0, 1e-3], [10.0, 1e5, 5.0, 1e4, 5.0])
}

struct Bounds {
    lo: [f64; 9],
    hi: [f64; 9],
}

fn solve_both(
    data: &SgrData,
    phi_c0: f64,
    start: &[f64; 9],
    b: &Bounds,
    o: &Options,
) -> Result<(lsq::Solution, lsq::Solution)> {
    let conv = |s: lsq::Solution, what: &str| {
        if s.termination.converged() {
            Ok(s)
        } else {
            Err(AnalysisError::NotConverged(format!(
                "SGR {what} law: {:?} after {} iterations",
                s.termination, s.iterations
            )))
        }
    };
    let err =
        |e: lsq::LsqError, what: &str| AnalysisError::NotConverged(format!("SGR {what} law: {e}"));
    let pp = PhiProblem { data, phi_c0 };
    let sp =
        lsq::minimize(&pp, &start[..4], &b.lo[..4], &b.hi[..4], o).map_err(|e| err(e, "phi"))?;
    let mp = MuProblem { data };
    let sm =
        lsq::minimize(&mp, &start[4..], &b.lo[4..], &b.hi[4..], o).map_err(|e| err(e, "mu"))?;
    Ok((conv(sp, "phi")?, conv(sm, "mu")?))
}

fn check(data: &SgrData, n_free_phi: usize, n_free_mu: usize) -> Result<()> {
    let rates = distinct(data.gdot.iter().cloned());
    if rates.len() < 2 {
        return Err(AnalysisError::Degenerate(format!(
            "SGR fit needs flow curves at 2 or more distinct gdot_star; found {}: at one rate \
             p* = gdot_star/J, so the J and p* dependences cannot be separated",
            rates.len()
        )));
    }
    let need = n_free_phi.max(n_free_mu) + 2;
    if data.len() < need {
        return Err(AnalysisError::Degenerate(format!(
            "SGR fit needs at least {need} state points for {} + {} free parameters; found {}",
            n_free_phi,
            n_free_mu,
            data.len()
        )));
    }
    Ok(())
}

/// Fit Eqs. (6)–(9) with φc(0) fixed, with jackknife errors.
pub fn fit(curves: &FlowCurves, opts: &SgrOptions) -> Result<SgrFit> {
    if !(opts.phi_c0.is_finite() && opts.phi_c0 > 0.0 && opts.phi_c0 < 1.0) {
        return Err(AnalysisError::Option(format!(
            "phi_c0 = {} must lie in (0, 1)",
            opts.phi_c0
        )));
    }
    let sel = curves.select(&opts.selection);
    if sel.points.is_empty() {
        return Err(AnalysisError::Degenerate(format!(
            "{}: no state point inside the selected phi/gdot_star range",
            curves.source
        )));
    }
    let data = SgrData::from_curves(&sel)?;
    fit_data(&data, opts)
}

/// [`fit`] on prepared data.
pub fn fit_data(data: &SgrData, opts: &SgrOptions) -> Result<SgrFit> {
    let (plo, phi_hi) = phi_bounds();
    let (mlo, mhi) = mu_bounds();
    let mut b = Bounds {
        lo: [0.0; 9],
        hi: [0.0; 9],
    };
    b.lo[..4].copy_from_slice(&plo);
    b.lo[4..].copy_from_slice(&mlo);
    b.hi[..4].copy_from_slice(&phi_hi);
    b.hi[4..].copy_from_slice(&mhi);
    let mut start = opts
        .start
        .unwrap_or_else(|| SgrParams::paper_coarse().fitted());
    let mut fixed = Vec::new();
    for (name, v) in &opts.fixed {
        let k = FITTED.iter().position(|n| n == name).ok_or_else(|| {
            AnalysisError::Option(format!(
                "--fix {name}: unknown SGR parameter (known: phi_c0, {})",
                FITTED.join(", ")
            ))
        })?;
        if !v.is_finite() {
            return Err(AnalysisError::Option(format!(
                "--fix {name}={v}: not finite"
            )));
        }
        b.lo[k] = *v;
        b.hi[k] = *v;
        start[k] = *v;
        fixed.push(name.clone());
    }
    let nfp = (0..4).filter(|&k| b.lo[k] < b.hi[k]).count();
    let nfm = (4..9).filter(|&k| b.lo[k] < b.hi[k]).count();
    check(data, nfp, nfm)?;
    let (sp, sm) = solve_both(data, opts.phi_c0, &start, &b, &opts.lsq)?;
    let mut best = [0.0; 9];
    best[..4].copy_from_slice(&sp.theta);
    best[4..].copy_from_slice(&sm.theta);
    let params = SgrParams::from_fitted(opts.phi_c0, &best);
    let n = data.len();
    let phi_rms = (sp.chi2 / n as f64).sqrt();
    let phi_scale = (sp.chi2 / sp.dof().max(1) as f64).sqrt();
    let mut curvature_errors = [0.0; 9];
    for k in 0..4 {
        curvature_errors[k] = sp.curvature_errors[k] * phi_scale;
    }
    curvature_errors[4..].copy_from_slice(&sm.curvature_errors);
    let blocks = match opts.jackknife_blocks {
        None => n,
        Some(k) => k.min(n),
    };
    let (errors, derived_errors) = if blocks >= 2 {
        let mut est = Vec::with_capacity(blocks);
        for k in 0..blocks {
            let sub = data.subset(&jackknife::kept(n, blocks, k));
            let (a, m) = solve_both(&sub, opts.phi_c0, &best, &b, &opts.lsq)?;
            let mut row = a.theta.clone();
            row.extend_from_slice(&m.theta);
            let d = SgrParams::from_fitted(opts.phi_c0, &row).derived();
            row.extend_from_slice(&d);
            est.push(row);
        }
        let e = jackknife::errors(&est);
        let mut er = [0.0; 9];
        er.copy_from_slice(&e[..9]);
        let mut de = [0.0; 4];
        de.copy_from_slice(&e[9..]);
        (er, de)
    } else {
        ([f64::NAN; 9], [f64::NAN; 4])
    };
    Ok(SgrFit {
        params,
        errors,
        curvature_errors,
        derived: params.derived(),
        derived_errors,
        phi_rms,
        mu_chi2_dof: sm.chi2 / sm.dof().max(1) as f64,
        n_points: n,
        blocks: if blocks >= 2 { blocks } else { 0 },
        fixed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_exponents_reproduce_the_papers_numbers() {
        // Sec. VII (coarse): y ≈ 1.266, zν ≈ 4.04, α ≈ 2.78, y/zν ≈ 0.313.
        let d = SgrParams::paper_coarse().derived();
        assert!((d[0] - 1.266).abs() < 1e-3);
        assert!((d[1] - 4.04).abs() < 5e-3);
        assert!((d[2] - 2.78).abs() < 5e-3);
        assert!((d[3] - 0.313).abs() < 1e-3);
    }

    #[test]
    fn prediction_satisfies_eq_10_and_the_phi_law() {
        let p = SgrParams::paper_coarse();
        for &phi in &[0.45, 0.6, 0.6404, 0.7, 0.84] {
            for &g in &[1e-9, 1e-6, 1e-3] {
                let pr = p.predict(phi, g).unwrap();
                // Eq. (10) as printed: η_p = [aφ F/(F − φ/φc(0))]^(1/bφ), F = 1 + cφ (η γ̇)^dφ.
                let f = 1.0 + p.c_phi * (pr.eta_p * g).powf(p.d_phi);
                let rhs = (p.a_phi * f / (f - phi / p.phi_c0)).powf(1.0 / p.b_phi);
                assert!((rhs / pr.eta_p - 1.0).abs() < 1e-10, "{phi} {g}");
                // and back through Eqs. (6), (8)
                assert!((p.phi(pr.j, pr.p_star) - phi).abs() < 1e-12);
                assert!((pr.eta_tau - pr.mu * pr.eta_p).abs() <= 1e-12 * pr.eta_tau);
            }
        }
    }

    #[test]
    fn rigid_limit_below_jamming_is_the_hard_sphere_law() {
        // γ̇* → 0: φ/φc(0) = 1 − aφ J^bφ, so η_p = (aφ/(1 − φ/φc0))^(1/bφ).
        let p = SgrParams::paper_coarse();
        let phi = 0.55;
        let eta = p.eta_p(phi, 0.0).unwrap();
        let want = (p.a_phi / (1.0 - phi / p.phi_c0)).powf(1.0 / p.b_phi);
        assert!((eta / want - 1.0).abs() < 1e-10);
    }

    #[test]
    fn no_root_is_a_clear_error() {
        let p = SgrParams::paper_coarse();
        // Rigid limit above jamming: no finite viscosity.
        let e = p.eta_p(0.7, 0.0).unwrap_err();
        assert!(matches!(e, AnalysisError::NoRoot { .. }));
        assert!(e.to_string().contains("no root of Eq. (10)"), "{e}");
        let e = p.eta_p(f64::NAN, 1e-6).unwrap_err();
        assert!(e.to_string().contains("phi must be finite"));
        let mut q = p;
        q.c_phi = 0.0;
        assert!(q.eta_p(0.8, 1e-3).is_err());
    }

    #[test]
    fn analytic_jacobians_match_finite_differences() {
        let p = SgrParams::paper_coarse();
        let mut d = SgrData {
            phi: vec![],
            j: vec![],
            p_star: vec![],
            mu: vec![],
            mu_sem: vec![],
            gdot: vec![],
        };
        for &phi in &[0.5, 0.64, 0.75] {
            for &g in &[1e-8, 1e-5] {
                let pr = p.predict(phi, g).unwrap();
                d.phi.push(phi + 0.001);
                d.j.push(pr.j);
                d.p_star.push(pr.p_star);
                d.mu.push(pr.mu * 1.01);
                d.mu_sem.push(0.01 * pr.mu);
                d.gdot.push(g);
            }
        }
        let f = p.fitted();
        let check = |prob: &dyn Problem, t: &[f64]| {
            struct Fd<'a>(&'a dyn Problem);
            impl Problem for Fd<'_> {
                fn residual_count(&self) -> usize {
                    self.0.residual_count()
                }
                fn residuals(&self, t: &[f64], r: &mut [f64]) {
                    self.0.residuals(t, r)
                }
            }
            let m = prob.residual_count();
            let mut ja = DMatrix::zeros(m, t.len());
            let mut jf = DMatrix::zeros(m, t.len());
            prob.jacobian(t, &mut ja);
            Fd(prob).jacobian(t, &mut jf);
            for k in 0..t.len() {
                let s = ja.column(k).amax();
                assert!((ja.column(k) - jf.column(k)).amax() <= 1e-6 * s, "col {k}");
            }
        };
        check(
            &PhiProblem {
                data: &d,
                phi_c0: p.phi_c0,
            },
            &f[..4],
        );
        check(&MuProblem { data: &d }, &f[4..]);
    }
}
