//! Bounded nonlinear least squares: a Levenberg–Marquardt solver with box constraints.
//!
//! Minimises ½‖r(θ)‖² for θ in a box lo ≤ θ ≤ hi. A parameter with lo = hi is fixed and takes
//! no part in the step (this is how `--fix name=value` works).
//!
//! Each iteration (Moré 1978; Madsen, Nielsen & Tingleff 2004):
//! 1. variables scaled by D = running maximum of the Jacobian column norms, J̃ = J D⁻¹;
//! 2. variables at a bound whose gradient points out of the box are held (active set);
//! 3. the step solves (J̃ᵀJ̃ + λI) δ̃ = −J̃ᵀr through the SVD of J̃ (no normal equations, so the
//!    ill-conditioning of polynomial bases costs no accuracy); retries with a larger λ reuse it;
//! 4. the trial point is projected onto the box and accepted when the gain ratio ρ (actual over
//!    predicted reduction of the projected step) exceeds 10⁻⁴; λ is updated by Nielsen's rule.
//!
//! Convergence as MINPACK: `ftol` on the relative reduction of the cost, `xtol` on the scaled
//! step, `gtol` on the cosine between r and the Jacobian columns of the free variables.

use nalgebra::{DMatrix, DVector};

/// A least-squares problem: m residuals of n parameters.
pub trait Problem {
    /// Number of residuals m.
    fn residual_count(&self) -> usize;
    /// r(θ) into `r` (length m). Non-finite values reject a trial step.
    fn residuals(&self, theta: &[f64], r: &mut [f64]);
    /// The m×n Jacobian ∂r/∂θ into `jac`. The default is central differences.
    fn jacobian(&self, theta: &[f64], jac: &mut DMatrix<f64>) {
        let m = self.residual_count();
        let mut rp = vec![0.0; m];
        let mut rm = vec![0.0; m];
        let mut t = theta.to_vec();
        for k in 0..theta.len() {
            let h = 1e-6 * theta[k].abs().max(1e-3);
            t[k] = theta[k] + h;
            self.residuals(&t, &mut rp);
            t[k] = theta[k] - h;
            self.residuals(&t, &mut rm);
            t[k] = theta[k];
            for i in 0..m {
                jac[(i, k)] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Relative reduction of the cost below which the fit has converged.
    pub ftol: f64,
    /// Relative (scaled) step below which the fit has converged.
    pub xtol: f64,
    /// Largest cosine between r and a free Jacobian column at convergence.
    pub gtol: f64,
    /// Largest number of Jacobian evaluations.
    pub max_iter: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            ftol: 1e-13,
            xtol: 1e-13,
            gtol: 1e-12,
            max_iter: 2000,
        }
    }
}

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The gradient criterion `gtol` was met.
    Gradient,
    /// The cost criterion `ftol` was met.
    Cost,
    /// The step criterion `xtol` was met.
    Step,
    /// No free parameter: nothing to do.
    NoFreeParameter,
    /// `max_iter` Jacobians were evaluated.
    MaxIterations,
    /// λ grew without finding a reducing step (a kink, or a minimum at machine precision).
    Stalled,
}

impl Termination {
    /// Whether this counts as a converged fit.
    pub fn converged(self) -> bool {
        !matches!(self, Termination::MaxIterations)
    }
}

/// The outcome of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The optimum θ (all parameters, fixed ones included).
    pub theta: Vec<f64>,
    /// The residuals at the optimum.
    pub residuals: Vec<f64>,
    /// χ² = ‖r‖².
    pub chi2: f64,
    /// Free parameters (lo < hi).
    pub free: Vec<usize>,
    /// Jacobian evaluations.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: Termination,
    /// Standard errors from (JᵀJ)⁻¹ over the free parameters (0 for fixed ones); the
    /// curvature estimate, valid when the residuals are standardised (r = (model − data)/σ).
    pub curvature_errors: Vec<f64>,
}

impl Solution {
    /// Degrees of freedom: residuals minus free parameters.
    pub fn dof(&self) -> usize {
        self.residuals.len().saturating_sub(self.free.len())
    }
}

/// Errors of [`minimize`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LsqError {
    /// Bounds or start are malformed.
    #[error("{0}")]
    Setup(String),
    /// The residuals are not finite at the start.
    #[error("residuals are not finite at the starting point")]
    NonFiniteStart,
}

fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// Minimise ½‖r(θ)‖² over lo ≤ θ ≤ hi from `theta0` (projected into the box).
pub fn minimize(
    problem: &dyn Problem,
    theta0: &[f64],
    lo: &[f64],
    hi: &[f64],
    opts: &Options,
) -> Result<Solution, LsqError> {
    let n = theta0.len();
    if lo.len() != n || hi.len() != n {
        return Err(LsqError::Setup(format!(
            "bounds have {} and {} entries for {n} parameters",
            lo.len(),
            hi.len()
        )));
    }
    for k in 0..n {
        if lo[k].is_nan() || hi[k].is_nan() || lo[k] > hi[k] || !theta0[k].is_finite() {
            return Err(LsqError::Setup(format!(
                "parameter {k}: bounds [{}, {}], start {}",
                lo[k], hi[k], theta0[k]
            )));
        }
    }
    let m = problem.residual_count();
    let free: Vec<usize> = (0..n).filter(|&k| lo[k] < hi[k]).collect();
    let mut theta: Vec<f64> = (0..n).map(|k| theta0[k].clamp(lo[k], hi[k])).collect();
    let mut r = vec![0.0; m];
    problem.residuals(&theta, &mut r);
    if r.iter().any(|x| !x.is_finite()) {
        return Err(LsqError::NonFiniteStart);
    }
    let mut chi2 = sum_sq(&r);
    let nf = free.len();
    let mut jac = DMatrix::<f64>::zeros(m, n);
    let mut scale = vec![0.0f64; nf];
    let mut lambda = -1.0f64;
    let mut nu = 2.0;
    let mut iterations = 0;
    let mut r_trial = vec![0.0; m];
    let mut next_newton = 10;
    let termination;
    if nf == 0 {
        termination = Termination::NoFreeParameter;
    } else {
        'outer: loop {
            if iterations >= opts.max_iter {
                termination = Termination::MaxIterations;
                break;
            }
            iterations += 1;
            problem.jacobian(&theta, &mut jac);
            // Scaling and gradient over the free variables.
            let mut grad = vec![0.0; nf];
            let rnorm = chi2.sqrt();
            for (a, &k) in free.iter().enumerate() {
                let col = jac.column(k);
                let cn = col.norm();
                scale[a] = scale[a].max(cn);
                if scale[a] == 0.0 {
                    scale[a] = 1.0;
                }
                grad[a] = col.iter().zip(&r).map(|(j, ri)| j * ri).sum();
            }
            // Active set: at a bound with the descent direction pointing outwards.
            let active: Vec<usize> = (0..nf)
                .filter(|&a| {
                    let k = free[a];
                    (theta[k] <= lo[k] && grad[a] > 0.0) || (theta[k] >= hi[k] && grad[a] < 0.0)
                })
                .collect();
            let step_vars: Vec<usize> = (0..nf).filter(|a| !active.contains(a)).collect();
            let gproj = step_vars
                .iter()
                .map(|&a| {
                    let cn = jac.column(free[a]).norm();
                    if cn > 0.0 && rnorm > 0.0 {
                        (grad[a] / (cn * rnorm)).abs()
                    } else {
                        0.0
                    }
                })
                .fold(0.0, f64::max);
            if gproj <= opts.gtol || rnorm == 0.0 || step_vars.is_empty() {
                termination = Termination::Gradient;
                break;
            }
            // Scaled Jacobian of the stepping variables and its SVD.
            let ns = step_vars.len();
            let mut js = DMatrix::<f64>::zeros(m, ns);
            for (b, &a) in step_vars.iter().enumerate() {
                let k = free[a];
                for i in 0..m {
                    js[(i, b)] = jac[(i, k)] / scale[a];
                }
            }
            let svd = js.clone().svd(true, true);
            let u = svd.u.as_ref().expect("u computed");
            let vt = svd.v_t.as_ref().expect("v computed");
            let s = &svd.singular_values;
            let rv = DVector::from_column_slice(&r);
            let utr = u.transpose() * &rv;
            if lambda < 0.0 {
                let smax = s.iter().cloned().fold(0.0, f64::max);
                lambda = 1e-3 * smax * smax;
            }
            loop {
                // δ̃ = −V diag(s/(s²+λ)) Uᵀr
                let mut coef = DVector::<f64>::zeros(s.len());
                for i in 0..s.len() {
                    let si = s[i];
                    coef[i] = if si > 0.0 {
                        -si * utr[i] / (si * si + lambda)
                    } else {
                        0.0
                    };
                }
                let dscaled = vt.transpose() * coef;
                let mut trial = theta.clone();
                for (b, &a) in step_vars.iter().enumerate() {
                    let k = free[a];
                    trial[k] = (theta[k] + dscaled[b] / scale[a]).clamp(lo[k], hi[k]);
                }
                // The projected step, scaled, and its predicted reduction.
                let mut dproj = DVector::<f64>::zeros(ns);
                let mut dnorm2 = 0.0;
                let mut xnorm2 = 0.0;
                for (b, &a) in step_vars.iter().enumerate() {
                    let k = free[a];
                    dproj[b] = (trial[k] - theta[k]) * scale[a];
                    dnorm2 += dproj[b] * dproj[b];
                    xnorm2 += (theta[k] * scale[a]).powi(2);
                }
                let lin = &rv + &js * &dproj;
                let predicted = chi2 - lin.norm_squared();
                problem.residuals(&trial, &mut r_trial);
                let ok = r_trial.iter().all(|x| x.is_finite());
                let chi2_trial = if ok { sum_sq(&r_trial) } else { f64::INFINITY };
                let actual = chi2 - chi2_trial;
                let rho = if predicted > 0.0 {
                    actual / predicted
                } else {
                    -1.0
                };
                if ok && rho > 1e-4 {
                    let small_step = dnorm2.sqrt() <= opts.xtol * (xnorm2.sqrt() + opts.xtol);
                    let small_gain = actual <= opts.ftol * chi2 && predicted <= opts.ftol * chi2;
                    theta = trial;
                    std::mem::swap(&mut r, &mut r_trial);
                    chi2 = chi2_trial;
                    lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                    nu = 2.0;
                    if small_gain {
                        termination = Termination::Cost;
                        break 'outer;
                    }
                    if small_step {
                        termination = Termination::Step;
                        break 'outer;
                    }
                    // Slow progress along a curved valley: try Newton on the full Hessian.
                    if actual < 1e-7 * chi2 && iterations >= next_newton {
                        next_newton = iterations + 10;
                        if newton_steps(problem, &mut theta, &mut r, &mut chi2, (lo, hi), &free, 4)
                        {
                            lambda *= 0.1;
                        }
                    }
                    break;
                }
                // Rejected: also stop when the step has become negligible.
                if dnorm2.sqrt() <= opts.xtol * (xnorm2.sqrt() + opts.xtol) {
                    termination = Termination::Step;
                    break 'outer;
                }
                lambda *= nu;
                nu *= 2.0;
                if !lambda.is_finite() || lambda > 1e300 {
                    termination = Termination::Stalled;
                    break 'outer;
                }
            }
        }
    }
    // Newton polish: for a problem with sizeable residuals Gauss–Newton converges only linearly
    // (or not at all) along flat directions; finish on the full Hessian.
    if nf > 0 && termination.converged() {
        newton_steps(problem, &mut theta, &mut r, &mut chi2, (lo, hi), &free, 6);
    }
    // Curvature errors from the Jacobian at the optimum.
    let mut curvature_errors = vec![0.0; n];
    if nf > 0 {
        problem.jacobian(&theta, &mut jac);
        let mut jf = DMatrix::<f64>::zeros(m, nf);
        for (a, &k) in free.iter().enumerate() {
            jf.set_column(a, &jac.column(k));
        }
        let svd = jf.svd(false, true);
        let vt = svd.v_t.as_ref().expect("v computed");
        let s = &svd.singular_values;
        let smax = s.iter().cloned().fold(0.0, f64::max);
        for (a, &k) in free.iter().enumerate() {
            let mut var = 0.0;
            for i in 0..s.len() {
                if s[i] > 1e-14 * smax {
                    var += (vt[(i, a)] / s[i]).powi(2);
                } else {
                    var = f64::INFINITY;
                }
            }
            curvature_errors[k] = var.sqrt();
        }
    }
    Ok(Solution {
        theta,
        residuals: r,
        chi2,
        free,
        iterations,
        termination,
        curvature_errors,
    })
}

/// Newton steps on g = Jᵀr with the Hessian of ½χ² from central differences of g (it holds the
/// Σ rᵢ∇²rᵢ that Gauss–Newton neglects, so it converges quadratically along curved, flat valleys
/// where LM crawls). Variables at a bound are held. Each step is backtracked (1, ½, … 1/64) and
/// kept when χ² falls, or stays within rounding while |g| falls. Returns whether θ moved.
fn newton_steps(
    problem: &dyn Problem,
    theta: &mut Vec<f64>,
    r: &mut [f64],
    chi2: &mut f64,
    (lo, hi): (&[f64], &[f64]),
    free: &[usize],
    max_steps: usize,
) -> bool {
    let m = problem.residual_count();
    let n = theta.len();
    let inner: Vec<usize> = free
        .iter()
        .copied()
        .filter(|&k| theta[k] > lo[k] && theta[k] < hi[k])
        .collect();
    if inner.is_empty() {
        return false;
    }
    let mut jac = DMatrix::<f64>::zeros(m, n);
    let mut rr = vec![0.0; m];
    let mut gradient = |t: &[f64], rr: &mut Vec<f64>| -> DVector<f64> {
        problem.residuals(t, rr);
        problem.jacobian(t, &mut jac);
        DVector::from_iterator(
            inner.len(),
            inner.iter().map(|&k| {
                jac.column(k)
                    .iter()
                    .zip(rr.iter())
                    .map(|(a, b)| a * b)
                    .sum()
            }),
        )
    };
    let mut moved = false;
    let mut g = gradient(theta, &mut rr);
    for _ in 0..max_steps {
        let ni = inner.len();
        let mut h = DMatrix::<f64>::zeros(ni, ni);
        let mut t = theta.clone();
        for (b, &k) in inner.iter().enumerate() {
            let step = 1e-5 * theta[k].abs().max(1e-2);
            t[k] = theta[k] + step;
            let gp = gradient(&t, &mut rr);
            t[k] = theta[k] - step;
            let gm = gradient(&t, &mut rr);
            t[k] = theta[k];
            h.set_column(b, &((gp - gm) / (2.0 * step)));
        }
        let h = (&h + h.transpose()) * 0.5;
        let Some(chol) = h.cholesky() else {
            break;
        };
        let d = chol.solve(&(-&g));
        let mut accepted = false;
        let mut tiny = false;
        let mut alpha = 1.0;
        for _ in 0..7 {
            let mut trial = theta.clone();
            for (b, &k) in inner.iter().enumerate() {
                trial[k] = (theta[k] + alpha * d[b]).clamp(lo[k], hi[k]);
            }
            let g_trial = gradient(&trial, &mut rr);
            let chi2_trial = sum_sq(&rr);
            if chi2_trial.is_finite()
                && (chi2_trial < *chi2
                    || (chi2_trial <= *chi2 * (1.0 + 1e-13) && g_trial.norm() < g.norm()))
            {
                let rel = inner
                    .iter()
                    .map(|&k| (trial[k] - theta[k]).abs() / theta[k].abs().max(1e-300))
                    .fold(0.0, f64::max);
                *theta = trial;
                r.copy_from_slice(&rr);
                *chi2 = chi2_trial;
                g = g_trial;
                accepted = true;
                moved = true;
                tiny = rel < 1e-11;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted || tiny {
            break;
        }
    }
    moved
}

/// Weighted linear least squares: the c minimising Σ wᵢ²(Σₖ cₖ Aᵢₖ − yᵢ)², via SVD.
pub fn linear(a: &DMatrix<f64>, y: &[f64], w: &[f64]) -> Vec<f64> {
    let m = a.nrows();
    let mut aw = a.clone();
    let mut yw = DVector::<f64>::zeros(m);
    for i in 0..m {
        for k in 0..a.ncols() {
            aw[(i, k)] *= w[i];
        }
        yw[i] = y[i] * w[i];
    }
    let svd = aw.svd(true, true);
    let x = svd.solve(&yw, 1e-14).expect("u and v computed");
    x.iter().cloned().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares: r = (10(y − x²), 1 − x); minimum at (1, 1).
    struct Rosenbrock;
    impl Problem for Rosenbrock {
        fn residual_count(&self) -> usize {
            2
        }
        fn residuals(&self, t: &[f64], r: &mut [f64]) {
            r[0] = 10.0 * (t[1] - t[0] * t[0]);
            r[1] = 1.0 - t[0];
        }
    }

    #[test]
    fn rosenbrock_from_the_classic_start() {
        let inf = f64::INFINITY;
        let s = minimize(
            &Rosenbrock,
            &[-1.2, 1.0],
            &[-inf, -inf],
            &[inf, inf],
            &Options::default(),
        )
        .unwrap();
        assert!((s.theta[0] - 1.0).abs() < 1e-10, "{:?}", s);
        assert!((s.theta[1] - 1.0).abs() < 1e-10);
        assert!(s.chi2 < 1e-20);
    }

    #[test]
    fn bound_active_at_the_optimum() {
        // Unconstrained minimum (1, 1); with x ≤ 0.5 the minimum is x = 0.5, y = 0.25 (r₀ = 0).
        let inf = f64::INFINITY;
        let s = minimize(
            &Rosenbrock,
            &[-1.2, 1.0],
            &[-inf, -inf],
            &[0.5, inf],
            &Options::default(),
        )
        .unwrap();
        assert!((s.theta[0] - 0.5).abs() < 1e-12, "{:?}", s);
        assert!((s.theta[1] - 0.25).abs() < 1e-9);
        assert!((s.chi2 - 0.25).abs() < 1e-12);
    }

    #[test]
    fn fixed_parameter_stays_put() {
        // y fixed at 2: r₀ = 10(2 − x²), r₁ = 1 − x; minimise over x only.
        let inf = f64::INFINITY;
        let s = minimize(
            &Rosenbrock,
            &[1.0, 2.0],
            &[-inf, 2.0],
            &[inf, 2.0],
            &Options::default(),
        )
        .unwrap();
        assert_eq!(s.theta[1], 2.0);
        assert_eq!(s.free, vec![0]);
        // d/dx [100(2 − x²)² + (1 − x)²] = 0 ⇒ 400x³ − 798x − 2 = 0 near x = √2.
        let x = s.theta[0];
        assert!((400.0 * x.powi(3) - 798.0 * x - 2.0).abs() < 1e-8, "{x}");
    }

    /// A straight line y = a + b t with σ = 0.1: LM reproduces the normal-equation solution and
    /// its textbook covariance.
    struct Line {
        t: Vec<f64>,
        y: Vec<f64>,
    }
    impl Problem for Line {
        fn residual_count(&self) -> usize {
            self.t.len()
        }
        fn residuals(&self, p: &[f64], r: &mut [f64]) {
            for i in 0..self.t.len() {
                r[i] = (p[0] + p[1] * self.t[i] - self.y[i]) / 0.1;
            }
        }
        // Analytic: a finite-difference Jacobian (error ~1e-8) would shift the fixed point of
        // Jᵀr = 0 by ~1e-10.
        fn jacobian(&self, _p: &[f64], jac: &mut DMatrix<f64>) {
            for i in 0..self.t.len() {
                jac[(i, 0)] = 10.0;
                jac[(i, 1)] = self.t[i] * 10.0;
            }
        }
    }

    #[test]
    fn linear_problem_matches_closed_form_and_covariance() {
        let t: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, x)| 1.0 + 2.0 * x + if i % 2 == 0 { 0.05 } else { -0.05 })
            .collect();
        let n = t.len() as f64;
        let (st, sy) = (t.iter().sum::<f64>(), y.iter().sum::<f64>());
        let stt: f64 = t.iter().map(|x| x * x).sum();
        let sty: f64 = t.iter().zip(&y).map(|(a, b)| a * b).sum();
        let det = n * stt - st * st;
        let b = (n * sty - st * sy) / det;
        let a = (sy - b * st) / n;
        let inf = f64::INFINITY;
        let s = minimize(
            &Line { t, y },
            &[0.0, 0.0],
            &[-inf, -inf],
            &[inf, inf],
            &Options::default(),
        )
        .unwrap();
        assert!(
            (s.theta[0] - a).abs() < 1e-12 && (s.theta[1] - b).abs() < 1e-12,
            "{:?} vs {a} {b}",
            s
        );
        // var(b) = σ² n / det, var(a) = σ² Σt² / det
        let sb = (0.01 * n / det).sqrt();
        let sa = (0.01 * stt / det).sqrt();
        assert!((s.curvature_errors[1] / sb - 1.0).abs() < 1e-9);
        assert!((s.curvature_errors[0] / sa - 1.0).abs() < 1e-9);
        assert_eq!(s.dof(), 8);
    }

    #[test]
    fn nonfinite_start_is_an_error() {
        struct Bad;
        impl Problem for Bad {
            fn residual_count(&self) -> usize {
                1
            }
            fn residuals(&self, t: &[f64], r: &mut [f64]) {
                r[0] = t[0].ln();
            }
        }
        let e = minimize(&Bad, &[-1.0], &[-10.0], &[10.0], &Options::default()).unwrap_err();
        assert_eq!(e, LsqError::NonFiniteStart);
    }

    #[test]
    fn weighted_linear_least_squares() {
        // Exact cubic recovered whatever the weights.
        let xs: Vec<f64> = (0..8).map(|i| i as f64 * 0.5 - 2.0).collect();
        let a = DMatrix::from_fn(8, 4, |i, k| xs[i].powi(k as i32));
        let y: Vec<f64> = xs
            .iter()
            .map(|x| 1.0 - 2.0 * x + 0.5 * x * x + 0.25 * x * x * x)
            .collect();
        let w: Vec<f64> = (0..8).map(|i| 1.0 + i as f64).collect();
        let c = linear(&a, &y, &w);
        for (got, want) in c.iter().zip([1.0, -2.0, 0.5, 0.25]) {
            assert!((got - want).abs() < 1e-12, "{c:?}");
        }
    }
}
