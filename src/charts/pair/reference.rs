//! The continuous model that the resolutions discretise, and its converged solution.
//!
//! With c = 2εa the asperity height, ν = 3ν_n/2 and [·] the asperity contact u < c:
//!
//! ```text
//!   ν u̇/u = kn (un(t) − u) + keps (c − u) [u < c]                 (normal gap, Chèvremont 2020)
//!   Ḟt  = kt V − kt Ft / ν_t(u),   ν_t = πη/2 (−2a + (2a + u) ln((2a + u)/u))   (Maxwell element)
//!   Fn  = kn (un − u),   C_roll = −2Ω ν_n (3a/2 + 63u/500) ln(a/u) [u < a]
//! ```
//!
//! The gap equation is a Riccati equation: in w = a/u it is linear,
//! `ν ẇ = (kn + keps[u < c]) a − (kn un(t) + keps c [u < c]) w`, and w > 0 keeps the gap positive.
//! The tangential element is the frictionless one (μ = 0: the contact spring never holds, the
//! spring and the dashpot are in series in and out of contact), linear in Ft. keps is the
//! stiffness the method really uses: resolutions 1–3 ignore the input keps and use kn.
//!
//! [`solve`] integrates (w, Ft) with the three-stage Radau IIA method (order 5, L-stable, so that
//! the stiff asperity contact of keps = 5·10⁴ costs nothing): both equations are linear in their
//! own unknown, so each stage system is a 3×3 linear solve, no Newton iteration. The step is
//! controlled by step doubling (Richardson estimate below `tol`, relative on w, i.e. on u, and on
//! Ft), and the integration stops exactly at every sample time and at the breakpoints of un(t).
//! The right-hand side is evaluated with the contact status frozen over a step; a step whose end
//! crosses u = c is cut back to the crossing, located by the Illinois method on the step length,
//! and the status switches there.

// Index loops over the stages read more plainly than zipped iterators here.
#![allow(clippy::needless_range_loop)]

use super::{Method, Motion};
use crate::law::{PairParams, Resolution};

/// The continuous pair model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousModel {
    /// Mean radius a.
    pub a: f64,
    /// ν_n = π η a².
    pub nun: f64,
    /// Normal stiffness.
    pub kn: f64,
    /// Asperity stiffness the method uses.
    pub keps: f64,
    /// Asperity height c = 2εa.
    pub contact_gap: f64,
    /// Tangential stiffness.
    pub kt: f64,
    /// Viscosity.
    pub eta: f64,
}

impl ContinuousModel {
    /// The model a method discretises (keps = kn for resolutions 1–3, as they use it).
    pub fn for_method(m: &Method) -> Self {
        let p = m.params();
        Self::new(&p, m.resolution)
    }

    /// The model of pair parameters `p` as resolution `r` uses them.
    pub fn new(p: &PairParams, r: Resolution) -> Self {
        Self {
            a: p.a,
            nun: p.nun,
            kn: p.kn,
            keps: if r == Resolution::Exact { p.keps } else { p.kn },
            contact_gap: 2.0 * p.eps * p.a,
            kt: p.ks,
            eta: p.eta,
        }
    }

    /// The gap at rest for an undeformed gap un (u = un out of contact), or NaN where there is
    /// none (un so negative that the asperities cannot hold: keps c + kn un ≤ 0).
    pub fn equilibrium_gap(&self, un: f64) -> f64 {
        if un >= self.contact_gap {
            return un;
        }
        let u = (self.kn * un + self.keps * self.contact_gap) / (self.kn + self.keps);
        if u > 0.0 {
            u
        } else {
            f64::NAN
        }
    }

    /// The undeformed gap that holds the gap u at rest.
    pub fn undeformed_gap_at_rest(&self, u: f64) -> f64 {
        if u >= self.contact_gap {
            u
        } else {
            ((self.kn + self.keps) * u - self.keps * self.contact_gap) / self.kn
        }
    }

    /// The relaxation time of the gap at rest at gap u: 3ν_n/(2 k u), k = kn, or kn + keps in
    /// asperity contact.
    pub fn relaxation_time(&self, u: f64) -> f64 {
        let k = if u < self.contact_gap {
            self.kn + self.keps
        } else {
            self.kn
        };
        1.5 * self.nun / (k * u)
    }

    /// Tangential lubrication coefficient ν_t(u).
    pub fn tangential_viscosity(&self, u: f64) -> f64 {
        let a = self.a;
        std::f64::consts::PI * self.eta / 2.0
            * (-2.0 * a + (2.0 * a + u) * ((2.0 * a + u) / u).ln())
    }

    /// ν_n (3a/2 + 63u/500) ln(a/u) for u < a, else 0: the roll torque per unit of relative
    /// angular velocity.
    pub fn roll_torque_coefficient(&self, u: f64) -> f64 {
        if u < self.a {
            self.nun * (1.5 * self.a + 63.0 / 500.0 * u) * (self.a / u).ln()
        } else {
            0.0
        }
    }

    /// The coefficients (α, β) of the gap equation `ẇ = α − β(t) w` for w = a/u, with the
    /// contact status frozen: α = (kn + keps) a/ν, β = (kn un + keps c)/ν (keps only in contact).
    fn gap_coefficients(&self, un: f64, contact: bool) -> (f64, f64) {
        let nu = 1.5 * self.nun;
        let (ke, k) = if contact {
            (
                self.kn + self.keps,
                self.kn * un + self.keps * self.contact_gap,
            )
        } else {
            (self.kn, self.kn * un)
        };
        (ke * self.a / nu, k / nu)
    }
}

/// The converged solution sampled at `t_k = k T/N`, k = 0..=N.
#[derive(Debug, Clone)]
pub struct Reference {
    /// Gap u.
    pub u: Vec<f64>,
    /// Normal force kn (un − u).
    pub normal: Vec<f64>,
    /// Tangential force.
    pub shear: Vec<f64>,
    /// Torque on body 1 about z.
    pub torque: Vec<f64>,
    /// Largest |normal force| over every accepted step.
    pub max_normal: f64,
    /// Largest |tangential force|.
    pub max_shear: f64,
    /// Largest |torque|.
    pub max_torque: f64,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Contact switches located.
    pub switches: usize,
}

/// Why a reference could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// The start has no gap at rest.
    #[error("no gap at rest for the initial undeformed gap {un0:e}")]
    NoEquilibrium {
        /// The initial undeformed gap.
        un0: f64,
    },
    /// The step size fell below round-off (a singular solution).
    #[error("step size underflow at t = {t:e}")]
    StepUnderflow {
        /// Where.
        t: f64,
    },
    /// Too many steps.
    #[error("more than {max} steps")]
    TooManySteps {
        /// The cap.
        max: usize,
    },
}

/// Radau IIA, three stages (order 5, L-stable, stiffly accurate).
struct Radau {
    c: [f64; 3],
    a: [[f64; 3]; 3],
}

impl Radau {
    fn new() -> Self {
        let r6 = 6f64.sqrt();
        Self {
            c: [(4.0 - r6) / 10.0, (4.0 + r6) / 10.0, 1.0],
            a: [
                [
                    (88.0 - 7.0 * r6) / 360.0,
                    (296.0 - 169.0 * r6) / 1800.0,
                    (-2.0 + 3.0 * r6) / 225.0,
                ],
                [
                    (296.0 + 169.0 * r6) / 1800.0,
                    (88.0 + 7.0 * r6) / 360.0,
                    (-2.0 - 3.0 * r6) / 225.0,
                ],
                [(16.0 - r6) / 36.0, (16.0 + r6) / 36.0, 1.0 / 9.0],
            ],
        }
    }

    /// Stage values of `y' = α_j − β_j y` (α, β given at the three stage times) from y0 over h:
    /// the linear system `(I + h A diag β) Y = y0 + h A α`.
    fn stages(&self, y0: f64, h: f64, alpha: [f64; 3], beta: [f64; 3]) -> [f64; 3] {
        let mut m = [[0.0f64; 4]; 3];
        for i in 0..3 {
            let mut rhs = y0;
            for j in 0..3 {
                m[i][j] = h * self.a[i][j] * beta[j] + if i == j { 1.0 } else { 0.0 };
                rhs += h * self.a[i][j] * alpha[j];
            }
            m[i][3] = rhs;
        }
        solve3(m)
    }
}

/// Gaussian elimination with partial pivoting of a 3×3 system given as an augmented matrix.
fn solve3(mut m: [[f64; 4]; 3]) -> [f64; 3] {
    for col in 0..3 {
        let piv = (col..3)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .expect("non-empty range");
        m.swap(col, piv);
        for row in col + 1..3 {
            let f = m[row][col] / m[col][col];
            for k in col..4 {
                m[row][k] -= f * m[col][k];
            }
        }
    }
    let mut x = [0.0f64; 3];
    for i in (0..3).rev() {
        let mut s = m[i][3];
        for k in i + 1..3 {
            s -= m[i][k] * x[k];
        }
        x[i] = s / m[i][i];
    }
    x
}

struct Stepper<'a> {
    model: &'a ContinuousModel,
    motion: &'a Motion,
    radau: Radau,
}

impl Stepper<'_> {
    /// One Radau step of (w, Ft) from t over h with the contact status frozen.
    fn single(&self, t: f64, y: [f64; 2], h: f64, contact: bool) -> [f64; 2] {
        let mut alpha = [0.0; 3];
        let mut beta = [0.0; 3];
        for i in 0..3 {
            let un = self.motion.gap.un(t + self.radau.c[i] * h);
            (alpha[i], beta[i]) = self.model.gap_coefficients(un, contact);
        }
        let w = self.radau.stages(y[0], h, alpha, beta);
        let f = if self.motion.slide_speed != 0.0 || y[1] != 0.0 {
            let kt = self.model.kt;
            let mut af = [0.0; 3];
            let mut bf = [0.0; 3];
            for i in 0..3 {
                af[i] = kt * self.motion.slide_speed;
                bf[i] = kt / self.model.tangential_viscosity(self.model.a / w[i]);
            }
            self.radau.stages(y[1], h, af, bf)[2]
        } else {
            0.0
        };
        [w[2], f]
    }

    /// Two half steps (the solution kept) and one full step (for the error estimate).
    fn double(&self, t: f64, y: [f64; 2], h: f64, contact: bool) -> ([f64; 2], [f64; 2]) {
        let half = self.single(t, y, 0.5 * h, contact);
        let two = self.single(t + 0.5 * h, half, 0.5 * h, contact);
        let one = self.single(t, y, h, contact);
        (two, one)
    }
}

/// Integrate the continuous model along `motion` from rest in equilibrium, sampled at N + 1
/// instants `k T/N`, with the estimated error of each step below `tol`.
pub fn solve(
    model: &ContinuousModel,
    motion: &Motion,
    n: usize,
    tol: f64,
) -> Result<Reference, ReferenceError> {
    const MAX_STEPS: usize = 20_000_000;
    let un0 = motion.gap.un(0.0);
    let u0 = model.equilibrium_gap(un0);
    if !u0.is_finite() {
        return Err(ReferenceError::NoEquilibrium { un0 });
    }
    let a = model.a;
    let wc = a / model.contact_gap;
    let f_scale = (model.tangential_viscosity(u0) * motion.slide_speed.abs()).max(1e-300);
    let st = Stepper {
        model,
        motion,
        radau: Radau::new(),
    };
    // Richardson: the two half steps are 2⁵ − 1 = 31 times closer to the solution than they
    // are to the full step.
    let error_norm = |two: [f64; 2], one: [f64; 2]| -> f64 {
        let e0 = (two[0] - one[0]) / (31.0 * tol * two[0].abs());
        let e1 = (two[1] - one[1]) / (31.0 * tol * two[1].abs().max(f_scale));
        let e = e0.abs().max(e1.abs());
        if e.is_finite() {
            e
        } else {
            f64::INFINITY
        }
    };
    let mut out = Reference {
        u: Vec::with_capacity(n + 1),
        normal: Vec::with_capacity(n + 1),
        shear: Vec::with_capacity(n + 1),
        torque: Vec::with_capacity(n + 1),
        max_normal: 0.0,
        max_shear: 0.0,
        max_torque: 0.0,
        accepted: 0,
        rejected: 0,
        switches: 0,
    };
    let record_max = |out: &mut Reference, t: f64, y: [f64; 2]| {
        let u = a / y[0];
        let fnorm = model.kn * (motion.gap.un(t) - u);
        let tq = 2.0 * motion.spin * model.roll_torque_coefficient(u);
        out.max_normal = out.max_normal.max(fnorm.abs());
        out.max_shear = out.max_shear.max(y[1].abs());
        out.max_torque = out.max_torque.max(tq.abs());
    };
    let push = |out: &mut Reference, t: f64, y: [f64; 2]| {
        let u = a / y[0];
        out.u.push(u);
        out.normal.push(model.kn * (motion.gap.un(t) - u));
        out.shear.push(y[1]);
        out.torque
            .push(-2.0 * motion.spin * model.roll_torque_coefficient(u));
    };
    let mut y = [a / u0, 0.0];
    let mut t = 0.0;
    let mut contact = u0 < model.contact_gap;
    push(&mut out, t, y);
    record_max(&mut out, t, y);
    let mut h = (1e-2 * model.relaxation_time(u0)).min(motion.duration / n as f64);
    let mut breaks = motion.gap.breakpoints();
    breaks.retain(|&b| b > 0.0 && b < motion.duration);
    let mut flips = 0;
    for k in 1..=n {
        let t_end = motion.duration * k as f64 / n as f64;
        while t < t_end {
            // Stop at a breakpoint of un(t) inside this interval.
            let stop = breaks
                .iter()
                .copied()
                .filter(|&b| b > t && b < t_end)
                .fold(t_end, f64::min);
            let mut last = false;
            let mut hh = h;
            if t + hh >= stop || (stop - t - hh) < 1e-12 * hh {
                hh = stop - t;
                last = true;
            }
            let (two, one) = st.double(t, y, hh, contact);
            let err = error_norm(two, one);
            if err > 1.0 {
                out.rejected += 1;
                h = hh * (0.9 * err.powf(-1.0 / 6.0)).clamp(0.1, 0.9);
                if h < 1e-14 * t.abs().max(motion.duration) {
                    return Err(ReferenceError::StepUnderflow { t });
                }
                continue;
            }
            if out.accepted + out.rejected > MAX_STEPS {
                return Err(ReferenceError::TooManySteps { max: MAX_STEPS });
            }
            // Did the gap cross the asperity height within the step?
            let g0 = y[0] - wc;
            let g1 = two[0] - wc;
            let crossed = (contact && g1 < 0.0) || (!contact && g1 > 0.0);
            if crossed && g0 != 0.0 {
                let (hc, yc) = locate_crossing(&st, t, y, hh, contact, wc, (g0, g1));
                out.accepted += 1;
                out.switches += 1;
                t += hc;
                y = [wc, yc[1]];
                record_max(&mut out, t, y);
                // The side the solution moves to: both sides share ẇ on the surface.
                let (al, be) = model.gap_coefficients(motion.gap.un(t), contact);
                let dw = al - be * y[0];
                contact = if dw != 0.0 { dw > 0.0 } else { !contact };
                continue;
            }
            if crossed && flips < 2 {
                // Starting on the surface and leaving on the other side than predicted.
                contact = !contact;
                flips += 1;
                continue;
            }
            flips = 0;
            out.accepted += 1;
            t = if last { stop } else { t + hh };
            y = two;
            record_max(&mut out, t, y);
            let grow = if err > 0.0 {
                (0.9 * err.powf(-1.0 / 6.0)).clamp(0.2, 5.0)
            } else {
                5.0
            };
            // Keep the step the error allows, not the shortened one that hit a stop.
            h = if last { h.max(hh * grow) } else { hh * grow };
        }
        push(&mut out, t, y);
    }
    Ok(out)
}

/// The step length hc ∈ (0, h) after which w = a/c, by the Illinois method on the doubled
/// Radau step (`(g0, g1)`: the crossing function w − a/c at the two ends of the step); returns
/// it with the solution there.
fn locate_crossing(
    st: &Stepper,
    t: f64,
    y: [f64; 2],
    h: f64,
    contact: bool,
    wc: f64,
    (g0, g1): (f64, f64),
) -> (f64, [f64; 2]) {
    let (mut lo, mut hi) = (0.0, h);
    let (mut glo, mut ghi) = (g0, g1);
    let mut side = 0i32;
    let mut best = (h, st.double(t, y, h, contact).0);
    for _ in 0..100 {
        let m = (lo * ghi - hi * glo) / (ghi - glo);
        let m = if m > lo && m < hi { m } else { 0.5 * (lo + hi) };
        let ym = st.double(t, y, m, contact).0;
        let gm = ym[0] - wc;
        best = (m, ym);
        if gm == 0.0 || (hi - lo) < 1e-15 * h || gm.abs() < 1e-15 * wc {
            break;
        }
        if (gm < 0.0) == (glo < 0.0) {
            lo = m;
            glo = gm;
            if side == -1 {
                ghi /= 2.0;
            }
            side = -1;
        } else {
            hi = m;
            ghi = gm;
            if side == 1 {
                glo /= 2.0;
            }
            side = 1;
        }
    }
    best
}

/// The reference of a method's model on a motion.
pub fn for_method(
    m: &Method,
    motion: &Motion,
    n: usize,
    tol: f64,
) -> Result<Reference, ReferenceError> {
    solve(&ContinuousModel::for_method(m), motion, n, tol)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::charts::pair::{paper_pair, GapProgram, Motion, Observed};

    const OBS: Observed = Observed {
        normal: true,
        shear: true,
        torque: false,
    };

    fn motion(duration: f64, gap: GapProgram, slide_speed: f64) -> Motion {
        Motion {
            name: "test".into(),
            title: String::new(),
            duration,
            gap,
            slide_speed,
            spin: 0.0,
            observed: OBS,
        }
    }

    /// ∫ f over [a, b] by 5-point Gauss–Legendre on `panels` panels.
    fn gauss(f: &dyn Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
        const X: [f64; 5] = [
            0.0,
            -0.538_469_310_105_683_1,
            0.538_469_310_105_683_1,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let h = (b - a) / panels as f64;
        let mut s = 0.0;
        for p in 0..panels {
            let m = a + (p as f64 + 0.5) * h;
            for k in 0..5 {
                s += W[k] * f(m + 0.5 * h * X[k]) * 0.5 * h;
            }
        }
        s
    }

    #[test]
    fn squeeze_matches_the_integrating_factor_solution() {
        // Out of contact ν ẇ = kn a − kn un(t) w, so w = e^{−φ}(w₀ + (kn a/ν) ∫ e^{φ}),
        // φ(t) = (kn/ν) ∫₀ᵗ un, in closed form for the sine.
        let model = ContinuousModel::new(&paper_pair(1.0), Resolution::Exact);
        let (mean, amp) = (0.01, -0.005);
        let period = 4.0 * model.relaxation_time(mean);
        let m = motion(
            2.0 * period,
            GapProgram::Sine {
                mean,
                amplitude: amp,
                period,
            },
            0.0,
        );
        let n = 64;
        let r = solve(&model, &m, n, 1e-12).unwrap();
        assert_eq!(r.switches, 0);
        let nu = 1.5 * model.nun;
        let w_pi = 2.0 * std::f64::consts::PI / period;
        let phi = |t: f64| model.kn / nu * (mean * t + amp / w_pi * (1.0 - (w_pi * t).cos()));
        let mut integral = 0.0;
        let mut worst: f64 = 0.0;
        for k in 1..=n {
            let (t0, t1) = (
                m.duration * (k - 1) as f64 / n as f64,
                m.duration * k as f64 / n as f64,
            );
            integral += gauss(&|s| phi(s).exp(), t0, t1, 40);
            let w = (-phi(t1)).exp() * (model.a / mean + model.kn * model.a / nu * integral);
            worst = worst.max((r.u[k] - model.a / w).abs() / r.u[k]);
        }
        assert!(worst < 1e-10, "largest relative gap error {worst:e}");
    }

    #[test]
    fn a_contact_switch_is_located_and_the_solution_matches_the_piecewise_closed_form() {
        // un ramps from 0.01 to 0 in 10 time units (the gap hardly moves), then is held: out of
        // contact w grows linearly, ν ẇ = kn a, until w = a/c at t_c; then in contact
        // ν ẇ = (kn + keps) a − keps c w relaxes exponentially to (kn + keps) a/(keps c).
        let model = ContinuousModel::new(&paper_pair(1.0), Resolution::Exact);
        let (u0, ramp) = (0.01, 10.0);
        let m = motion(
            6000.0,
            GapProgram::Ramp {
                from: u0,
                to: 0.0,
                ramp,
            },
            0.0,
        );
        let n = 60;
        let r = solve(&model, &m, n, 1e-12).unwrap();
        assert_eq!(r.switches, 1);
        let nu = 1.5 * model.nun;
        let (a, c, kn, ke) = (model.a, model.contact_gap, model.kn, model.keps);
        let phi = |t: f64| kn / nu * (u0 * t - u0 / ramp * t * t / 2.0);
        let w_ramp =
            (-phi(ramp)).exp() * (a / u0 + kn * a / nu * gauss(&|s| phi(s).exp(), 0.0, ramp, 200));
        let t_c = ramp + (a / c - w_ramp) * nu / (kn * a);
        let w_inf = (kn + ke) * a / (ke * c);
        let exact = |t: f64| {
            if t <= t_c {
                w_ramp + kn * a / nu * (t - ramp)
            } else {
                w_inf + (a / c - w_inf) * (-(ke * c / nu) * (t - t_c)).exp()
            }
        };
        let mut worst: f64 = 0.0;
        for k in 1..=n {
            let t = m.duration * k as f64 / n as f64;
            if t >= ramp {
                worst = worst.max((r.u[k] * exact(t) / a - 1.0).abs());
            }
        }
        assert!(t_c > 1000.0 && t_c < 5000.0, "t_c = {t_c}");
        assert!(worst < 1e-9, "largest relative gap error {worst:e}");
    }

    #[test]
    fn the_maxwell_element_at_a_fixed_gap_matches_its_closed_form() {
        let model = ContinuousModel::new(&paper_pair(1.0), Resolution::Exact);
        let u = model.equilibrium_gap(0.0);
        let nut = model.tangential_viscosity(u);
        let v = 1e-3;
        let m = motion(
            8.0 * nut / model.kt,
            GapProgram::Ramp {
                from: 0.0,
                to: 0.0,
                ramp: 0.0,
            },
            v,
        );
        let n = 50;
        let r = solve(&model, &m, n, 1e-12).unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..=n {
            let t = m.duration * k as f64 / n as f64;
            let f = nut * v * (1.0 - (-model.kt * t / nut).exp());
            worst = worst.max((r.shear[k] - f).abs() / (nut * v));
            assert!((r.u[k] / u - 1.0).abs() < 1e-14, "the gap stays at rest");
        }
        assert!(worst < 1e-10, "largest relative shear error {worst:e}");
    }

    #[test]
    fn stiff_asperities_cost_few_steps_and_end_at_rest() {
        // keps = 5e4: relaxation in contact is 5e4 times faster than the motion; an explicit
        // integrator would need ~10⁸ steps here.
        let model = ContinuousModel::new(&paper_pair(5e4), Resolution::Exact);
        let m = motion(
            1e5,
            GapProgram::Ramp {
                from: 0.02,
                to: 0.0,
                ramp: 5e4,
            },
            0.0,
        );
        let r = solve(&model, &m, 100, 1e-12).unwrap();
        assert!(r.accepted + r.rejected < 20_000, "{} steps", r.accepted);
        assert_eq!(r.switches, 1);
        let u_rest = model.equilibrium_gap(0.0);
        assert!((r.u[100] / u_rest - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rest_gaps_and_undeformed_gaps_are_inverse() {
        for keps in [1.0, 5e4] {
            let model = ContinuousModel::new(&paper_pair(keps), Resolution::Exact);
            for u in [1.9e-3, 1e-3, 0.01, 0.5] {
                let un = model.undeformed_gap_at_rest(u);
                assert!(
                    (model.equilibrium_gap(un) / u - 1.0).abs() < 1e-10,
                    "{keps} {u}"
                );
            }
        }
        // Resolutions 1-3 use kn for the asperities whatever keps says.
        let m = ContinuousModel::new(&paper_pair(5e4), Resolution::ExactAdim);
        assert_eq!(m.keps, m.kn);
        assert!(ContinuousModel::new(&paper_pair(1.0), Resolution::Exact)
            .equilibrium_gap(-0.01)
            .is_nan());
    }
}
