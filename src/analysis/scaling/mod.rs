//! Critical scaling of the shear stress and pressure near jamming (paper Sec. V, Eq. (5)).
//!
//! For 𝒫 ∈ {τ*, p*} (τ* = τ/E = η_τ γ̇*, p* = p/E = η_p γ̇*), the Olsson–Teitel ansatz with
//! corrections to scaling, Eq. (5):
//!
//! 𝒫(Δφ, γ̇*) = γ̇*^(y/zν) [ f_𝒫(x) + γ̇*^(ω/z) g_𝒫(x) ],  x = Δφ / γ̇*^(1/zν),  Δφ = φ − φc,
//!
//! with f_𝒫 = exp(5th-order polynomial), g_τ = exp(3rd-order polynomial) and
//! g_p = exp(1st-order polynomial) (Sec. V: higher orders for g_p are degenerate). τ* and p* are
//! fitted together with shared φc, y/zν, 1/zν and ω/z (y_τ = y_p = y since μ stays finite at
//! φc), residuals (model − data)/SEM, by the bounded least squares of [`super::lsq`]. Errors on
//! all parameters, and on the derived y = (y/zν)/(1/zν) and α = zν − y = (1 − y/zν)/(1/zν),
//! are delete-one-state-point jackknife estimates ([`super::jackknife`]).
//!
//! α follows from the Newtonian branch: for x → −∞, 𝒫 ∝ γ̇* requires f(x) ∝ |x|^−(zν−y), so
//! η ∝ |Δφ|^−α with α = zν − y (the paper's 3.13 from y/zν = 0.270 and 1/zν = 0.233).

use nalgebra::DMatrix;

use super::error::{AnalysisError, Result};
use super::flowcurves::{distinct, Column, FlowCurves, Selection};
use super::jackknife;
use super::lsq::{self, Options, Problem};

mod problem;

pub use problem::{ScalingData, ScalingProblem};

/// Coefficients of f_τ and f_p (5th order).
pub const NF: usize = 6;
/// Coefficients of g_τ (3rd order).
pub const NG_TAU: usize = 4;
/// Coefficients of g_p (1st order).
pub const NG_P: usize = 2;
/// Total number of parameters: φc, y/zν, 1/zν, ω/z and the four polynomials.
pub const N_PARAMS: usize = 4 + NF + NG_TAU + NF + NG_P;
const OFF_F_TAU: usize = 4;
const OFF_G_TAU: usize = OFF_F_TAU + NF;
const OFF_F_P: usize = OFF_G_TAU + NG_TAU;
const OFF_G_P: usize = OFF_F_P + NF;

/// The reported quantities, in the order of [`ScalingFit::values`] (also the JSON keys).
pub const REPORTED: [&str; 7] = [
    "phi_c",
    "y_over_znu",
    "one_over_znu",
    "omega_over_z",
    "y",
    "alpha",
    "chi2_dof",
];

/// The names of all parameters, in the order of [`ScalingParams::to_vec`].
pub fn param_names() -> Vec<String> {
    let mut v: Vec<String> = REPORTED[..4].iter().map(|s| s.to_string()).collect();
    v.extend((0..NF).map(|k| format!("f_tau_{k}")));
    v.extend((0..NG_TAU).map(|k| format!("g_tau_{k}")));
    v.extend((0..NF).map(|k| format!("f_p_{k}")));
    v.extend((0..NG_P).map(|k| format!("g_p_{k}")));
    v
}

/// The parameters of Eq. (5) for τ* and p*.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingParams {
    /// Jamming point φc.
    pub phi_c: f64,
    /// y/zν.
    pub y_over_znu: f64,
    /// 1/zν.
    pub one_over_znu: f64,
    /// ω/z.
    pub omega_over_z: f64,
    /// ln f_τ(x) = Σ f_tau\[k\] xᵏ.
    pub f_tau: [f64; NF],
    /// ln g_τ(x) = Σ g_tau\[k\] xᵏ.
    pub g_tau: [f64; NG_TAU],
    /// ln f_p(x) = Σ f_p\[k\] xᵏ.
    pub f_p: [f64; NF],
    /// ln g_p(x) = Σ g_p\[k\] xᵏ.
    pub g_p: [f64; NG_P],
}

fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ck| acc * x + ck)
}

fn dpoly(c: &[f64], x: f64) -> f64 {
    c.iter()
        .enumerate()
        .skip(1)
        .rev()
        .fold(0.0, |acc, (k, &ck)| acc * x + k as f64 * ck)
}

/// Which stress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// τ* = τ/E.
    Tau,
    /// p* = p/E.
    P,
}

impl ScalingParams {
    /// All parameters as one vector (see [`param_names`]).
    pub fn to_vec(&self) -> Vec<f64> {
        let mut v = vec![
            self.phi_c,
            self.y_over_znu,
            self.one_over_znu,
            self.omega_over_z,
        ];
        v.extend_from_slice(&self.f_tau);
        v.extend_from_slice(&self.g_tau);
        v.extend_from_slice(&self.f_p);
        v.extend_from_slice(&self.g_p);
        v
    }

    /// From a vector laid out as [`ScalingParams::to_vec`].
    pub fn from_slice(t: &[f64]) -> Self {
        let mut s = Self {
            phi_c: t[0],
            y_over_znu: t[1],
            one_over_znu: t[2],
            omega_over_z: t[3],
            f_tau: [0.0; NF],
            g_tau: [0.0; NG_TAU],
            f_p: [0.0; NF],
            g_p: [0.0; NG_P],
        };
        s.f_tau.copy_from_slice(&t[OFF_F_TAU..OFF_G_TAU]);
        s.g_tau.copy_from_slice(&t[OFF_G_TAU..OFF_F_P]);
        s.f_p.copy_from_slice(&t[OFF_F_P..OFF_G_P]);
        s.g_p.copy_from_slice(&t[OFF_G_P..N_PARAMS]);
        s
    }

    /// Yield-stress exponent y = (y/zν)/(1/zν).
    pub fn y(&self) -> f64 {
        self.y_over_znu / self.one_over_znu
    }

    /// Viscosity-divergence exponent α = zν − y = (1 − y/zν)/(1/zν).
    pub fn alpha(&self) -> f64 {
        (1.0 - self.y_over_znu) / self.one_over_znu
    }

    /// The scaling variable x = (φ − φc)/γ̇*^(1/zν).
    pub fn x(&self, phi: f64, gdot_star: f64) -> f64 {
        (phi - self.phi_c) * gdot_star.powf(-self.one_over_znu)
    }

    fn coefs(&self, q: Quantity) -> (&[f64], &[f64]) {
        match q {
            Quantity::Tau => (&self.f_tau, &self.g_tau),
            Quantity::P => (&self.f_p, &self.g_p),
        }
    }

    /// The leading scaling function f_𝒫(x).
    pub fn f(&self, q: Quantity, x: f64) -> f64 {
        poly(self.coefs(q).0, x).exp()
    }

    /// The correction scaling function g_𝒫(x).
    pub fn g(&self, q: Quantity, x: f64) -> f64 {
        poly(self.coefs(q).1, x).exp()
    }

    /// 𝒫(φ, γ̇*) of Eq. (5): τ* or p*.
    pub fn eval(&self, q: Quantity, phi: f64, gdot_star: f64) -> f64 {
        let x = self.x(phi, gdot_star);
        gdot_star.powf(self.y_over_znu)
            * (self.f(q, x) + gdot_star.powf(self.omega_over_z) * self.g(q, x))
    }
}

/// Settings of a critical-scaling fit.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScalingOptions {
    /// Which state points enter (φ range, γ̇*_max).
    pub selection: Selection,
    /// Parameters held fixed, by name (see [`param_names`]).
    pub fixed: Vec<(String, f64)>,
    /// Starting point (all parameters); `None` tries a small grid of starts and keeps the best.
    pub start: Option<Vec<f64>>,
    /// Jackknife blocks: `None` leave-one-state-point-out, `Some(0)` no jackknife.
    pub jackknife_blocks: Option<usize>,
    /// Solver settings.
    pub lsq: Options,
}

/// The result of a critical-scaling fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingFit {
    /// Best-fit parameters.
    pub params: ScalingParams,
    /// [`REPORTED`] values: φc, y/zν, 1/zν, ω/z, y, α, χ²/DOF.
    pub values: [f64; 7],
    /// Their jackknife errors (NaN without jackknife; 0 for fixed parameters).
    pub errors: [f64; 7],
    /// Jackknife errors of all parameters, as [`ScalingParams::to_vec`].
    pub param_errors: Vec<f64>,
    /// Curvature errors √diag((JᵀJ)⁻¹) of all parameters (0 when fixed).
    pub curvature_errors: Vec<f64>,
    /// χ² at the optimum.
    pub chi2: f64,
    /// Degrees of freedom 2N − free parameters.
    pub dof: usize,
    /// State points used.
    pub n_points: usize,
    /// Jackknife blocks used (0: none).
    pub blocks: usize,
    /// Largest γ̇* among the points used.
    pub gdot_max: f64,
    /// Names of the fixed parameters.
    pub fixed: Vec<String>,
    /// The start the optimum was reached from.
    pub start: Vec<f64>,
    /// Jacobian evaluations of the main fit.
    pub iterations: usize,
    /// Smallest and largest x = Δφ/γ̇*^(1/zν) of the fitted points (where f and g are known).
    pub x_range: (f64, f64),
}

/// Bounds: φc within [0.3, 1], 0 ≤ y/zν ≤ 1, 10⁻³ ≤ 1/zν ≤ 2, 0 ≤ ω/z ≤ 3; coefficients free.
fn bounds() -> (Vec<f64>, Vec<f64>) {
    let mut lo = vec![f64::NEG_INFINITY; N_PARAMS];
    let mut hi = vec![f64::INFINITY; N_PARAMS];
    (lo[0], hi[0]) = (0.3, 1.0);
    (lo[1], hi[1]) = (0.0, 1.0);
    (lo[2], hi[2]) = (1e-3, 2.0);
    (lo[3], hi[3]) = (0.0, 3.0);
    (lo, hi)
}

/// Resolve `fixed` names into indices.
fn fixed_indices(fixed: &[(String, f64)]) -> Result<Vec<(usize, f64)>> {
    let names = param_names();
    fixed
        .iter()
        .map(|(name, v)| {
            let k = names.iter().position(|n| n == name).ok_or_else(|| {
                AnalysisError::Option(format!(
                    "--fix {name}: unknown scaling parameter (known: {})",
                    names.join(", ")
                ))
            })?;
            if !v.is_finite() {
                return Err(AnalysisError::Option(format!(
                    "--fix {name}={v}: not finite"
                )));
            }
            Ok((k, *v))
        })
        .collect()
}

/// Starting polynomial coefficients for given φc and exponents: f from a linear fit of
/// ln(𝒫/γ̇*^(y/zν)) on powers of x; g as f truncated, lowered to 10 % of f at the largest rate.
pub fn initial_guess(data: &ScalingData, phi_c: f64, a: f64, b: f64, w: f64) -> Vec<f64> {
    let n = data.len();
    let x: Vec<f64> = (0..n)
        .map(|i| (data.phi[i] - phi_c) * data.gdot[i].powf(-b))
        .collect();
    let vander = DMatrix::from_fn(n, NF, |i, k| x[i].powi(k as i32));
    let ln_gmax = data.gdot.iter().cloned().fold(f64::MIN, f64::max).ln();
    let mut t = vec![0.0; N_PARAMS];
    t[..4].copy_from_slice(&[phi_c, a, b, w]);
    for (vals, sems, off_f, off_g, ng) in [
        (&data.tau, &data.tau_sem, OFF_F_TAU, OFF_G_TAU, NG_TAU),
        (&data.p, &data.p_sem, OFF_F_P, OFF_G_P, NG_P),
    ] {
        let y: Vec<f64> = (0..n)
            .map(|i| vals[i].ln() - a * data.gdot[i].ln())
            .collect();
        let wts: Vec<f64> = (0..n).map(|i| vals[i] / sems[i]).collect();
        let c = lsq::linear(&vander, &y, &wts);
        t[off_f..off_f + NF].copy_from_slice(&c);
        t[off_g..off_g + ng].copy_from_slice(&c[..ng]);
        t[off_g] += (0.1f64).ln() - w * ln_gmax;
    }
    t
}

/// Checks that the data can determine the fit.
fn check_data(data: &ScalingData, n_free: usize) -> Result<()> {
    let rates = distinct(data.gdot.iter().cloned());
    if rates.len() < 3 {
        return Err(AnalysisError::Degenerate(format!(
            "critical scaling needs flow curves at 3 or more distinct gdot_star to separate the \
             exponents; found {} ({})",
            rates.len(),
            rates
                .iter()
                .map(|r| format!("{r:e}"))
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let phis = distinct(data.phi.iter().cloned());
    if phis.len() < 3 {
        return Err(AnalysisError::Degenerate(format!(
            "critical scaling needs 3 or more distinct phi; found {}",
            phis.len()
        )));
    }
    let need = (n_free + 2).div_ceil(2);
    if data.len() < need {
        return Err(AnalysisError::Degenerate(format!(
            "critical scaling has {n_free} free parameters and needs at least {need} state points \
             (2 residuals each, 2 degrees of freedom left); found {}",
            data.len()
        )));
    }
    Ok(())
}

fn bracket_check(data: &ScalingData, phi_c: f64, what: &str) -> Result<()> {
    let lo = data.phi.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = data.phi.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if phi_c <= lo || phi_c >= hi {
        return Err(AnalysisError::Degenerate(format!(
            "all state points lie on one side of the {what} phi_c = {phi_c}: the data's phi \
             range [{lo}, {hi}] must bracket the jamming point"
        )));
    }
    Ok(())
}

/// One least-squares fit from `start`; returns the solution.
fn solve(
    data: &ScalingData,
    start: &[f64],
    lo: &[f64],
    hi: &[f64],
    opts: &Options,
) -> Result<lsq::Solution> {
    let prob = ScalingProblem::new(data);
    let s = lsq::minimize(&prob, start, lo, hi, opts)
        .map_err(|e| AnalysisError::NotConverged(format!("critical scaling: {e}")))?;
    if !s.termination.converged() {
        return Err(AnalysisError::NotConverged(format!(
            "critical scaling: {:?} after {} iterations (chi2 = {:e})",
            s.termination, s.iterations, s.chi2
        )));
    }
    // A solver that stopped where it started, or on a χ² that is not a number, found no
    // minimum: with the low-rate points of φ = 0.63 in, the starting guesses' f(x) overflowed
    // at the data's far x (χ² ~ 10⁷⁴ to ∞), and the step and gradient tests, scaled by that
    // χ², stopped every start after one iteration without moving it.
    if s.theta == start || !s.chi2.is_finite() {
        let what = if s.theta == start {
            "the fit did not move from its starting guess"
        } else {
            "the fit ended on a chi2 that is not finite"
        };
        return Err(AnalysisError::NotConverged(format!(
            "critical scaling: {what} ({:?} after {} iteration(s), chi2 = {:e})",
            s.termination, s.iterations, s.chi2
        )));
    }
    Ok(s)
}

/// The reported values of a parameter vector with its χ²/DOF.
fn reported(t: &[f64], chi2_dof: f64) -> [f64; 7] {
    let p = ScalingParams::from_slice(t);
    [
        p.phi_c,
        p.y_over_znu,
        p.one_over_znu,
        p.omega_over_z,
        p.y(),
        p.alpha(),
        chi2_dof,
    ]
}

/// Fit Eq. (5) to the flow curves (τ* and p* together), with jackknife errors.
pub fn fit(curves: &FlowCurves, opts: &ScalingOptions) -> Result<ScalingFit> {
    let sel = curves.select(&opts.selection);
    if sel.points.is_empty() {
        return Err(AnalysisError::Degenerate(format!(
            "{}: no state point inside the selected phi/gdot_star range",
            curves.source
        )));
    }
    let data = ScalingData::from_curves(&sel)?;
    fit_data(&data, opts)
}

/// [`fit`] on prepared data.
pub fn fit_data(data: &ScalingData, opts: &ScalingOptions) -> Result<ScalingFit> {
    let (mut lo, mut hi) = bounds();
    let fixed = fixed_indices(&opts.fixed)?;
    for &(k, v) in &fixed {
        lo[k] = v;
        hi[k] = v;
    }
    let n_free = N_PARAMS - fixed.len();
    check_data(data, n_free)?;
    if let Some(&(_, v)) = fixed.iter().find(|(k, _)| *k == 0) {
        bracket_check(data, v, "fixed")?;
    }
    let starts: Vec<Vec<f64>> = match &opts.start {
        Some(s) if s.len() == N_PARAMS => vec![s.clone()],
        Some(s) => {
            return Err(AnalysisError::Option(format!(
                "scaling start has {} values, expected {N_PARAMS}",
                s.len()
            )))
        }
        None => {
            let lo_phi = data.phi.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi_phi = data.phi.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let fixed_val = |k: usize| fixed.iter().find(|(i, _)| *i == k).map(|(_, v)| *v);
            let mut v = Vec::new();
            for q in [0.5, 0.35, 0.65] {
                for (a, b) in [(0.27, 0.23), (0.35, 0.3), (0.2, 0.18)] {
                    let pc = fixed_val(0).unwrap_or(lo_phi + q * (hi_phi - lo_phi));
                    let a = fixed_val(1).unwrap_or(a);
                    let b = fixed_val(2).unwrap_or(b);
                    let w = fixed_val(3).unwrap_or(0.3);
                    let mut t = initial_guess(data, pc, a, b, w);
                    for &(k, val) in &fixed {
                        t[k] = val;
                    }
                    v.push(t);
                }
            }
            v
        }
    };
    let mut best: Option<(lsq::Solution, Vec<f64>)> = None;
    let mut last_err = None;
    for s in &starts {
        match solve(data, s, &lo, &hi, &opts.lsq) {
            Ok(sol) => {
                if best.as_ref().is_none_or(|(b, _)| sol.chi2 < b.chi2) {
                    best = Some((sol, s.clone()));
                }
            }
            Err(e) => last_err = Some(e),
        }
    }
    let (sol, start) = best.ok_or_else(|| last_err.expect("at least one start"))?;
    bracket_check(data, sol.theta[0], "fitted")?;
    let dof = sol.dof();
    let chi2_dof = sol.chi2 / dof as f64;
    let values = reported(&sol.theta, chi2_dof);
    let n = data.len();
    let blocks = match opts.jackknife_blocks {
        None => n,
        Some(k) => k.min(n),
    };
    let (errors, param_errors) = if blocks >= 2 {
        let mut est = Vec::with_capacity(blocks);
        for k in 0..blocks {
            let sub = data.subset(&jackknife::kept(n, blocks, k));
            let s = solve(&sub, &sol.theta, &lo, &hi, &opts.lsq)?;
            let mut row = s.theta.clone();
            row.extend_from_slice(&reported(&s.theta, s.chi2 / s.dof() as f64)[4..]);
            est.push(row);
        }
        let e = jackknife::errors(&est);
        let pe = e[..N_PARAMS].to_vec();
        let mut r = [0.0; 7];
        r[..4].copy_from_slice(&pe[..4]);
        r[4..].copy_from_slice(&e[N_PARAMS..]);
        (r, pe)
    } else {
        ([f64::NAN; 7], vec![f64::NAN; N_PARAMS])
    };
    let names = param_names();
    let params = ScalingParams::from_slice(&sol.theta);
    let xs = (0..n).map(|i| params.x(data.phi[i], data.gdot[i]));
    let x_range = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    Ok(ScalingFit {
        params,
        x_range,
        values,
        errors,
        param_errors,
        curvature_errors: sol.curvature_errors.clone(),
        chi2: sol.chi2,
        dof,
        n_points: n,
        blocks: if blocks >= 2 { blocks } else { 0 },
        gdot_max: data.gdot.iter().cloned().fold(f64::MIN, f64::max),
        fixed: fixed.iter().map(|(k, _)| names[*k].clone()).collect(),
        start,
        iterations: sol.iterations,
    })
}

/// One row of the γ̇*_max scan (paper Sec. V).
#[derive(Debug, Clone, PartialEq)]
pub struct ScanRow {
    /// The largest rate kept.
    pub gdot_max: f64,
    /// State points used.
    pub n_points: usize,
    /// χ²/DOF of the fit.
    pub chi2_dof: f64,
    /// The [`REPORTED`] values of that fit.
    pub values: [f64; 7],
}

/// Fit with every distinct γ̇* of the selection as γ̇*_max in turn (no jackknife), skipping
/// cut-offs that leave too few rates or points.
pub fn scan(curves: &FlowCurves, opts: &ScalingOptions) -> Result<Vec<ScanRow>> {
    let sel = curves.select(&opts.selection);
    let data = ScalingData::from_curves(&sel)?;
    let rates = distinct(data.gdot.iter().cloned());
    let mut rows = Vec::new();
    for &gmax in &rates {
        let idx: Vec<usize> = (0..data.len())
            .filter(|&i| data.gdot[i] <= gmax * (1.0 + 1e-12))
            .collect();
        let sub = data.subset(&idx);
        let mut o = opts.clone();
        o.jackknife_blocks = Some(0);
        match fit_data(&sub, &o) {
            Ok(f) => rows.push(ScanRow {
                gdot_max: gmax,
                n_points: f.n_points,
                chi2_dof: f.values[6],
                values: f.values,
            }),
            Err(AnalysisError::Degenerate(_)) => continue,
            Err(e) => return Err(e),
        }
    }
    if rows.is_empty() {
        return Err(AnalysisError::Degenerate(
            "gdot_star_max scan: no cut-off leaves enough rates and points for a fit".into(),
        ));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_params() -> ScalingParams {
        ScalingParams {
            phi_c: 0.64,
            y_over_znu: 0.27,
            one_over_znu: 0.233,
            omega_over_z: 0.31,
            f_tau: [-3.0, 2.0, -0.5, 0.3, 0.1, -0.05],
            g_tau: [0.5, 1.0, -0.4, 0.2],
            f_p: [-0.7, 3.0, -0.8, 0.2, 0.05, -0.02],
            g_p: [0.3, 0.5],
        }
    }

    #[test]
    fn derived_exponents_match_the_papers_numbers() {
        // Sec. V: y/zν = 0.270, 1/zν = 0.233 → y = 1.16, α = 3.13.
        let p = sample_params();
        assert!((p.y() - 1.159).abs() < 1e-3);
        assert!((p.alpha() - 3.133).abs() < 1e-3);
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        let p = sample_params();
        let mut data = ScalingData {
            phi: vec![],
            gdot: vec![],
            tau: vec![],
            tau_sem: vec![],
            p: vec![],
            p_sem: vec![],
        };
        for (i, phi) in [0.635, 0.639, 0.642].iter().enumerate() {
            for g in [1e-8, 1e-7, 1e-6] {
                data.phi.push(*phi);
                data.gdot.push(g);
                let t = p.eval(Quantity::Tau, *phi, g) * (1.0 + 0.01 * i as f64);
                let pp = p.eval(Quantity::P, *phi, g);
                data.tau.push(t);
                data.tau_sem.push(0.01 * t);
                data.p.push(pp);
                data.p_sem.push(0.01 * pp);
            }
        }
        let prob = ScalingProblem::new(&data);
        let theta = p.to_vec();
        let m = prob.residual_count();
        let mut ja = DMatrix::zeros(m, N_PARAMS);
        prob.jacobian(&theta, &mut ja);
        struct Fd<'a>(&'a ScalingProblem<'a>);
        impl Problem for Fd<'_> {
            fn residual_count(&self) -> usize {
                self.0.residual_count()
            }
            fn residuals(&self, t: &[f64], r: &mut [f64]) {
                self.0.residuals(t, r)
            }
        }
        let mut jf = DMatrix::zeros(m, N_PARAMS);
        Fd(&prob).jacobian(&theta, &mut jf);
        for k in 0..N_PARAMS {
            let scale = ja.column(k).amax().max(1e-12);
            let diff = (ja.column(k) - jf.column(k)).amax();
            assert!(diff / scale < 1e-6, "column {k}: {diff} vs {scale}");
        }
        // Residuals vanish for the τ* of the first φ (i = 0) and all p*.
        let mut r = vec![0.0; m];
        prob.residuals(&theta, &mut r);
        assert!(r[..3].iter().all(|x| x.abs() < 1e-9));
        assert!(r[9..].iter().all(|x| x.abs() < 1e-9));
    }

    #[test]
    fn unknown_fixed_name_is_an_option_error() {
        let e = fixed_indices(&[("phi_x".into(), 0.6)]).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("--fix phi_x: unknown scaling parameter"));
        assert_eq!(e.exit_code(), 2);
    }
}
