//! The normal direction: the gap u obeys the lubricated-contact ODE of Chèvremont et al. (2020),
//!
//! ```text
//!   (3/2) ν_n u̇ / u = k (un − u)            (no asperity contact, u ≥ 2εa)
//!   (3/2) ν_n u̇ / u = k (un − u) + k_ε (2εa − u)   (asperity contact, u < 2εa)
//! ```
//!
//! where un is the undeformed gap (centre distance minus radii) and ue = un − u the elastic
//! deflection. The normal force on body 1 is k (un − u) n. YADE offers four ways to integrate it
//! over a step (`Law2_ScGeom_ImplicitLubricationPhys::resolution`); each is ported below from
//! `pkg/dem/Lubrication.cpp`, keeping its control flow (sub-stepping, fallbacks, contact switches)
//! and its order of floating-point operations.

use super::{
    formulas, LawEvents, LubricationLaw, LubricationState, PairParams, Resolution, ScGeom,
};
use crate::error::LawError;

/// One pair's normal step: what every resolution reads and never writes.
pub(super) struct NormalStep<'a> {
    /// The law's settings.
    pub(super) law: &'a LubricationLaw,
    /// The pair's parameters.
    pub(super) p: &'a PairParams,
    /// Its geometry and relative motion (u̇n is `geom.normal_velocity`).
    pub(super) geom: &'a ScGeom,
    /// Time step \[s\].
    pub(super) dt: f64,
    /// The interaction was created this step (it starts from its current gap).
    pub(super) is_new: bool,
}

/// The history of the resolution-0 integration that sub-steps update in place.
#[derive(Debug, Clone, Copy)]
struct ExactMemory {
    /// k u (un_eff − u) at the end of the last (sub-)step.
    prev_dot_u: f64,
    /// un at the end of the last (sub-)step.
    un_prev: f64,
    /// u at the end of the last (sub-)step.
    u_prev: f64,
}

/// Constant coefficients of one resolution-0 integration.
struct ExactCoefficients {
    /// 3/2 ν_n [N·s].
    nu: f64,
    /// kn [N/m].
    k: f64,
    /// Asperity stiffness [N/m].
    keps: f64,
    /// Asperity height 2εa [m].
    eps: f64,
    /// θ of the θ-method.
    theta: f64,
    /// Deepest sub-stepping level.
    max_sub_steps: i32,
}

/// One (sub-)step of the resolution-0 integration.
#[derive(Debug, Clone, Copy)]
struct SubStep {
    /// Its length \[s\].
    dt: f64,
    /// The contact status it assumes.
    with_contact: bool,
    /// Its sub-stepping depth; beyond `max_sub_steps`, backward Euler.
    depth: i32,
    /// Redone once with the other contact status: keep the result whatever its status.
    forced: bool,
}

impl NormalStep<'_> {
    /// Resolution 0: mirrors `normalForce_trapezoidal`.
    pub(super) fn exact(
        &self,
        s: &mut LubricationState,
        events: &mut LawEvents,
    ) -> Result<(), LawError> {
        let (p, geom, dt, is_new) = (self.p, self.geom, self.dt, self.is_new);
        let undot = geom.normal_velocity;
        let a = geom.mean_radius();
        let un = -geom.penetration_depth;
        if is_new {
            s.prev_un = un - undot * dt;
            s.prev_dot_u = undot * (p.nun * 3. / 2.);
            s.u = s.prev_un;
        }
        let coeffs = ExactCoefficients {
            nu: p.nun * 3. / 2.,
            k: p.kn,
            keps: p.keps,
            eps: 2. * p.eps * a,
            theta: self.law.theta,
            max_sub_steps: self.law.max_sub_steps,
        };
        let mut mem = ExactMemory {
            prev_dot_u: s.prev_dot_u,
            un_prev: s.prev_un,
            u_prev: s.u,
        };
        let with_contact = s.u < 2. * p.eps * a;
        // A new interaction starts with backward Euler (depth beyond the sub-stepping range).
        let depth = if is_new { coeffs.max_sub_steps + 1 } else { 0 };
        let sub = SubStep {
            dt,
            with_contact,
            depth,
            forced: false,
        };
        let force = coeffs.integrate(&mut mem, un, sub, events)?;
        s.prev_dot_u = mem.prev_dot_u;
        s.prev_un = mem.un_prev;
        s.u = mem.u_prev;

        s.normal_force = geom.normal * force;
        s.contact = s.u < 2. * p.eps * a;
        let fc = if s.contact {
            formulas::asperity_force(p.keps, s.u, 2. * p.eps * a)
        } else {
            0.
        };
        s.normal_contact_force = geom.normal * fc;
        s.normal_lubrication_force = s.normal_force - s.normal_contact_force;
        s.ue = un - s.u;
        Ok(())
    }
}

impl ExactCoefficients {
    /// Mirrors `trapz_integrate_u`: one θ-method step of the gap, a quadratic in u solved in
    /// closed form. Without a positive root it halves the step (down to `max_sub_steps` levels),
    /// then falls back to backward Euler; when the contact status of the result differs from
    /// the assumed one it redoes the step once with the other status. Returns k (un − u).
    fn integrate(
        &self,
        m: &mut ExactMemory,
        un_curr: f64,
        sub: SubStep,
        events: &mut LawEvents,
    ) -> Result<f64, LawError> {
        let (k, keps, eps, nu, theta) = (self.k, self.keps, self.eps, self.nu, self.theta);
        let SubStep {
            dt,
            with_contact,
            depth,
            forced,
        } = sub;
        let (keff, un_eff) = formulas::effective_spring(k, keps, eps, un_curr, with_contact);
        let w = nu / (dt * keff);
        // u² + b u + c = 0
        let (b, cc) = if depth <= self.max_sub_steps {
            formulas::theta_quadratic(w, theta, keff, un_eff, m.prev_dot_u, m.u_prev)
        } else {
            (nu / dt / keff - un_eff, -w * m.u_prev) // backward Euler
        };
        let mut rr = [0.0f64, 0.0];
        let delta = b * b - 4. * cc;
        if delta >= 0. {
            // (−b + √Δ)/2 loses all its digits when |c| ≪ Δ: use the first-order root −c/b.
            rr = if formulas::first_order_regime(cc, delta) {
                formulas::first_order_roots(b, cc)
            } else {
                formulas::quadratic_roots(b, delta)
            };
        }
        if delta < 0. || rr[0] < 0. {
            let deeper = SubStep {
                depth: depth + 1,
                forced: false,
                ..sub
            };
            if depth < self.max_sub_steps {
                let un_mid = m.un_prev + 0.5 * (un_curr - m.un_prev);
                let half = SubStep {
                    dt: dt / 2.,
                    ..deeper
                };
                self.integrate(m, un_mid, half, events)?;
                return self.integrate(m, un_curr, half, events);
            }
            events.min_sub_step += 1;
            if depth > self.max_sub_steps {
                // Backward Euler itself failed; YADE recurses here without end.
                return Err(LawError::NoPositiveRoot { u_prev: m.u_prev });
            }
            return self.integrate(m, un_curr, deeper, events);
        }
        if rr[0] == 0. {
            events.null_gap += 1;
        }
        let u = if formulas::first_root_kept(rr, m.u_prev) {
            rr[0]
        } else {
            events.second_root += 1;
            rr[1]
        };
        let has_contact = u < eps;
        if with_contact != has_contact && !forced {
            // Redo with the other status, once (`forced` avoids ping-pong when u ≈ 2εa).
            let other = SubStep {
                with_contact: has_contact,
                forced: true,
                ..sub
            };
            return self.integrate(m, un_curr, other, events);
        }
        m.prev_dot_u = formulas::dot_u_memory(keff, u, un_eff);
        m.un_prev = un_curr;
        m.u_prev = u;
        Ok(formulas::spring_force(k, un_curr, u))
    }
}

impl NormalStep<'_> {
    /// Resolution 3: mirrors `normalForce_trpz_adim` (with ν_n > 0: [`LubricationLaw`]'s
    /// normal step runs resolution 0 without a fluid, as YADE does).
    pub(super) fn exact_adim(&self, s: &mut LubricationState) {
        let (p, geom, dt) = (self.p, self.geom, self.dt);
        let a = geom.mean_radius();
        let pd = geom.penetration_depth;
        if self.is_new {
            s.u = -pd;
        }
        let uprim = integrate_gap_exact_adim(
            self.law.theta,
            (-pd / a, 2. * p.eps),
            dt * a * p.kn / (p.nun * 3. / 2.),
            (s.u / a, s.contact),
            &mut s.prev_dot_u,
        );
        s.u = a * uprim;
        s.contact = uprim < 2. * p.eps;
        s.normal_force = geom.normal * (p.kn * (-pd - s.u));
        s.normal_contact_force = if s.contact {
            geom.normal * (-p.kn * (2. * a * p.eps - s.u))
        } else {
            crate::vec3::Vec3::zeros()
        };
        s.normal_lubrication_force = geom.normal * (p.kn * a * s.prev_dot_u);
        s.ue = -pd - s.u;
    }

    /// Resolutions 1 and 2: mirrors `normalForce_AdimExp`, solving for δ = ln(u/a) (with
    /// ν_n > 0, as resolution 3).
    pub(super) fn log_gap(
        &self,
        s: &mut LubricationState,
        events: &mut LawEvents,
    ) -> Result<(), LawError> {
        let (law, p, geom, dt) = (self.law, self.p, self.geom, self.dt);
        let a = geom.mean_radius();
        let pd = geom.penetration_depth;
        if self.is_new {
            s.u = -pd;
            if s.u < 0. {
                events.negative_start += 1;
            }
            s.delta = (s.u / a).ln();
        }
        let un = -pd / a;
        let dt_adim = dt * a * p.kn / (p.nun * 3. / 2.);
        let problem = LogGapProblem {
            theta: law.theta,
            max_iter: law.max_iter,
            max_sub_steps: law.max_sub_steps,
            solution_tol: law.solution_tol,
            eps: 2. * p.eps,
            alpha: 1.,
            undot: (3. / 2. * p.nun) / p.kn / (a * a) * geom.normal_velocity,
        };
        let d = if law.resolution == Resolution::Dichotomy {
            problem.dichotomy(un, &mut s.prev_dot_u, dt_adim, s.delta, events)?
        } else {
            problem.newton(un, &mut s.prev_dot_u, (dt_adim, s.delta), 0, events)
        };
        let ed = d.exp();
        s.contact = ed < 2. * p.eps;
        s.normal_force = geom.normal * (p.kn * (-pd - a * ed));
        s.normal_contact_force = if s.contact {
            geom.normal * (-p.kn * a * (2. * p.eps - ed))
        } else {
            crate::vec3::Vec3::zeros()
        };
        s.normal_lubrication_force = geom.normal * (p.kn * a * s.prev_dot_u);
        s.delta = d;
        s.u = a * d.exp();
        s.ue = -pd - s.u;
        Ok(())
    }
}

/// Mirrors `trapz_integrate_u_adim`: the θ-method in dimensionless form (lengths over a,
/// time over 3ν_n/(2 a kn)), predicting the instant `dtc` at which the gap crosses the
/// asperity height and integrating the rest of the step with the other contact status.
/// `(u_n, eps)`: the undeformed gap and the asperity height; `(prev_u, in_contact)`: the gap
/// and the contact status at the start of the step.
fn integrate_gap_exact_adim(
    theta: f64,
    (u_n, eps): (f64, f64),
    dt: f64,
    (prev_u, in_contact): (f64, bool),
    prev_dot_u: &mut f64,
) -> f64 {
    let dtc = (prev_u - eps) / (theta * eps * (eps - u_n) + (1. - theta) * *prev_dot_u * prev_u);
    let (mut u_, mut c, mut dt_) = (prev_u, in_contact, dt);
    if dtc > 0. && dt > dtc {
        c = !c;
        u_ = eps;
        dt_ = dt - dtc;
    }
    let a = if c { 1. } else { 0. };
    let b = theta * (u_n + a * eps) - 1. / dt_;
    let ac = 4. * theta * (1. + a) * ((1. - theta) * *prev_dot_u * prev_u + u_ / dt_);
    let u = (b + (b * b + ac).sqrt()) / (2. * theta * (1. + a));
    *prev_dot_u = -(1. + a) * u + a * eps + u_n;
    u
}

/// The dimensionless θ-step in δ = ln(u/a) of resolutions 1 and 2: what stays fixed while
/// Newton–Raphson or the dichotomy iterates.
struct LogGapProblem {
    /// θ of the θ-method.
    theta: f64,
    /// Iteration cap.
    max_iter: i32,
    /// Deepest sub-stepping level (Newton–Raphson).
    max_sub_steps: i32,
    /// Residual tolerance.
    solution_tol: f64,
    /// Asperity height 2ε (over a).
    eps: f64,
    /// Weight of the asperity stiffness in contact (1: keps = kn).
    alpha: f64,
    /// Dimensionless normal velocity, for the sub-steps' interpolation of un.
    undot: f64,
}

impl LogGapProblem {
    /// Mirrors `NRAdimExp_integrate_u`: Newton–Raphson on δ, sub-stepping (halving dt and
    /// interpolating un linearly with the normal velocity) when `max_iter` is reached.
    /// `(dt, prev_d)`: the (sub-)step and δ at its start.
    fn newton(
        &self,
        un: f64,
        prev_dot_u: &mut f64,
        (dt, prev_d): (f64, f64),
        depth: i32,
        events: &mut LawEvents,
    ) -> f64 {
        let (theta, eps, alpha) = (self.theta, self.eps, self.alpha);
        let mut d = prev_d;
        let mut a = 0.;
        let mut i = 0;
        while i < self.max_iter {
            a = if d.exp() < eps { alpha } else { 0. };
            let ratio = (dt
                * (theta * (-(1. + a) * d.exp() + a * eps + un)
                    + (1. - theta) * (prev_d - d).exp() * *prev_dot_u)
                - 1.
                + (prev_d - d).exp())
                / (dt * theta * (-2. * (1. + a) * d.exp() + a * eps + un) - 1.);
            let f = theta * d.exp() * (-(1. + a) * d.exp() + a * eps + un)
                + (1. - theta) * prev_d.exp() * *prev_dot_u
                - 1. / dt * (d.exp() - prev_d.exp());
            d -= ratio;
            if f.abs() < self.solution_tol {
                break;
            }
            i += 1;
        }
        if i < self.max_iter || depth > self.max_sub_steps {
            if depth > self.max_sub_steps {
                events.max_substepping += 1;
            }
            *prev_dot_u = -(1. + a) * d.exp() + a * eps + un;
            return d;
        }
        let un_mid = un - self.undot * dt / 2.;
        let d_mid = self.newton(un_mid, prev_dot_u, (dt / 2., prev_d), depth + 1, events);
        self.newton(un, prev_dot_u, (dt / 2., d_mid), depth + 1, events)
    }

    /// The residual of the θ-method in δ (YADE's `ObjF`).
    fn residual(&self, un: f64, prev_dot_u: f64, (dt, prev_d): (f64, f64), d: f64) -> f64 {
        let (theta, eps, alpha) = (self.theta, self.eps, self.alpha);
        let a = if d.exp() < eps { alpha } else { 0. };
        theta * (-(1. + a) * d.exp() + a * eps + un)
            + (1. - theta) * prev_dot_u * (prev_d - d).exp()
            - 1. / dt * (1. - (prev_d - d).exp())
    }

    /// Mirrors `DichoAdimExp_integrate_u`: bracket the root by shifting a unit window in δ, then
    /// bisect until |residual| < `solution_tol` or `max_iter` halvings.
    fn dichotomy(
        &self,
        un: f64,
        prev_dot_u: &mut f64,
        dt: f64,
        prev_d: f64,
        events: &mut LawEvents,
    ) -> Result<f64, LawError> {
        let obj = |d: f64| self.residual(un, *prev_dot_u, (dt, prev_d), d);
        let (mut d_left, mut d_right) = (prev_d - 1., prev_d + 1.);
        let (mut f_left, mut f_right) = (obj(d_left), obj(d_right));
        let mut inc = if f_left < 0. { 1. } else { -1. };
        inc = if f_left < f_right { inc } else { -inc };
        while f_left * f_right >= 0. && f_left.is_finite() && f_right.is_finite() {
            d_left += inc;
            d_right += inc;
            f_left = obj(d_left);
            f_right = obj(d_right);
        }
        // YADE then resets the window and searches the other way, but without re-evaluating the
        // residuals, which are still not finite: the second search never runs and it throws.
        if !f_left.is_finite() || !f_right.is_finite() {
            return Err(LawError::DichotomyBracket { prev_delta: prev_d });
        }
        let mut d = 0.;
        let mut i = 0;
        while i < self.max_iter {
            d = (d_left + d_right) / 2.;
            let f = obj(d);
            if f.abs() < self.solution_tol {
                break;
            }
            if f * f_left < 0. {
                f_right = f;
                d_right = d;
            } else {
                f_left = f;
                d_left = d;
            }
            i += 1;
        }
        if i == self.max_iter {
            events.max_iter += 1;
        }
        let _ = f_right;
        let (eps, alpha) = (self.eps, self.alpha);
        let a = if d.exp() < eps { alpha } else { 0. };
        *prev_dot_u = -(1. + a) * d.exp() + a * eps + un;
        Ok(d)
    }
}
