//! Bracketed scalar root finding: Brent's method (Brent 1973, ch. 4), which keeps a sign-change
//! bracket at every step and so always converges, with inverse quadratic interpolation for
//! speed.

/// Why no root was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RootError {
    /// f(a) and f(b) have the same sign (or one is not finite).
    #[error("no sign change on [{a:e}, {b:e}]: f = {fa:e}, {fb:e}")]
    NoBracket {
        /// Left end.
        a: f64,
        /// Right end.
        b: f64,
        /// f(a).
        fa: f64,
        /// f(b).
        fb: f64,
    },
    /// The bracket did not shrink to the tolerance within the iteration budget.
    #[error("no convergence to {xtol:e} in {iterations} iterations: bracket [{a:e}, {b:e}]")]
    NoConvergence {
        /// One end of the last bracket (the best estimate).
        a: f64,
        /// The other end.
        b: f64,
        /// The tolerance asked for.
        xtol: f64,
        /// Iterations made.
        iterations: usize,
    },
    /// f became non-finite inside the bracket.
    #[error("f is not finite at {x:e}")]
    NonFinite {
        /// Where.
        x: f64,
    },
}

/// A root of `f` in [a, b] to within `xtol` (absolute), given f(a)·f(b) ≤ 0.
pub fn brent(f: impl Fn(f64) -> f64, a: f64, b: f64, xtol: f64) -> Result<f64, RootError> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if !(fa.is_finite() && fb.is_finite()) || fa * fb > 0.0 {
        return Err(RootError::NoBracket { a, b, fa, fb });
    }
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    const ITERATIONS: usize = 200;
    for _ in 0..ITERATIONS {
        if fb * fc > 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if !fb.is_finite() {
            return Err(RootError::NonFinite { x: b });
        }
    }
    Err(RootError::NoConvergence {
        a: b,
        b: c,
        xtol,
        iterations: ITERATIONS,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_known_roots() {
        let r = brent(|x| x * x - 2.0, 0.0, 2.0, 1e-15).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-14);
        let r = brent(|x| x.cos() - x, 0.0, 1.0, 1e-15).unwrap();
        assert!((r - 0.739_085_133_215_160_6).abs() < 1e-14);
        // A steep, nearly flat-then-vertical function still converges (bisection fallback).
        let r = brent(|x| (x - 0.3).powi(9), -1.0, 2.0, 1e-12).unwrap();
        assert!((r - 0.3).abs() <= 1e-12 + 4.0 * f64::EPSILON, "{r}");
        let r = brent(|x| (20.0 * (x - 0.3)).tanh(), -1.0, 2.0, 1e-14).unwrap();
        assert!((r - 0.3).abs() < 1e-13);
    }

    #[test]
    fn no_sign_change_is_an_error() {
        let e = brent(|x| x * x + 1.0, -1.0, 1.0, 1e-12).unwrap_err();
        assert!(matches!(e, RootError::NoBracket { .. }));
    }
}
