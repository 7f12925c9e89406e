//! The coupled implicit integrator (`integrator = "coupled"`; not in YADE, opt-in): backward
//! Euler for the velocities and spins of all spheres together, implicit in every pair force.
//!
//! # Why
//! YADE's leapfrog takes the pair forces explicitly, so its step is bounded by the stiffest
//! coupling between spheres: the roll lubrication time t_rot, and the contact stiffness
//! √(m/kn) once that is taken implicitly per sphere ([`crate::engine::self_coupling`]). At the
//! paper's St = 7·10⁻⁴ the suspension is overdamped and, at low γ̇*, quasi-static: nothing
//! physical happens on these time scales, yet a strain-10 flow-curve point takes 10⁴–10⁷ times
//! more steps than its strain needs. Taking the pairs implicitly *between* spheres lets the step
//! follow the accuracy of the flow instead (Ball & Melrose, Physica A 247, 1997, did this for
//! pairwise lubrication; LF-DEM's overdamped contact dynamics takes about 10³ steps per strain).
//!
//! # What one step solves
//! With x, v, ω the bodies' positions, velocities and spins at the start of the step, v*, ω* the
//! velocities without any pair force (the leapfrog's convective and homothetic terms:
//! [`crate::engine::integrator::BodyUpdate::free_motion`]), the step finds v′, ω′ with
//!
//! ```text
//!   R(v′, ω′) = M [(v′, ω′) − (v*, ω*)] − dt (F, T)(x + dt v′, v′, ω′) = 0,      (1)
//! ```
//!
//! (F, T) being what the pair law gives *at the end of the step*: each pair's geometry from the
//! positions x + dt v′ and its relative motion over the step from v′, ω′, the law (its own
//! θ-method or exact solution of the gap ODE for u and ue, its Maxwell element for the
//! tangential force, its roll and twist dashpots) run from the pair's state at the start of the
//! step. Positions then move by dt v′ (as the leapfrog's x ← x + dt v), and the pairs keep that
//! final state: the stresses of the step are those of the forces that moved the spheres.
//!
//! Newton's method solves (1): each iteration evaluates the law at the current guess (from the
//! saved pair states, not committing them), then solves (M + dt K) δ = −R with K the pairs'
//! resistance — the derivatives of their forces with respect to the relative velocities over
//! the step, linearised pair by pair ([`system`], [`pair_jacobian`]) — by a conjugate
//! gradient with a block-Jacobi preconditioner (faer's matrix-free `conjugate_gradient`). The
//! Jacobian leaves out how a pair's normal turns and how its damping changes with the gap; the
//! residual is the law's own, so the converged step solves (1) exactly, and only the rate of
//! convergence depends on what the Jacobian omits. It stops when two tests hold: the last
//! correction moves no sphere by more than `newton_tol` times the asperity height 2εa (the
//! scale of the gaps that carry the stress), and the iterate leaves no sphere a net force (nor
//! a net torque over its radius) above `force_tol` times the mean pair load of a sphere,
//! 2 Σ|f| / N. The first alone is not enough at low rates: through a contact's stiffness over
//! a step of hundreds of t_contact, a tenth of an asperity height is many times the contact
//! forces of a slow flow, whose asperities are barely compressed. Stopping on it, Newton left
//! the spheres of φ = 0.60, γ̇* = 10⁻⁹ (N = 250, St = 7·10⁻⁴) net forces of 3.6 mean pair
//! loads (the median over steps; 5·10⁻³ at 10⁻⁷, where dt is a hundred times smaller), and
//! the viscosity of φ = 0.50 at 10⁻⁹ came out 1.3 times its low-rate plateau; with the force
//! test it is on the plateau (docs/choosing-a-method.md). Each linear solve stops at the
//! relative residual `cg_tol` (0.1), tightened to the reduction that would pass the force test
//! as the iterate nears it, at most to 10⁻² (an inexact Newton method's forcing term): at
//! φ = 0.60, γ̇* = 10⁻⁹ that takes Newton from 6.1 to 2.3 iterations a step for fewer
//! conjugate-gradient iterations in all, a quarter off the step.
//!
//! One nonlinearity is taken into the linear model rather than left to Newton: a pair out of
//! asperity contact that the correction carries past 2εa. Its normal resistance over the step
//! jumps there from the film's to about kn (×10² at dt = 400 t_contact), and quasi-static flow
//! rests many contacts right on their asperities. Such a pair takes the film's slope up to 2εa
//! and the contact's beyond ([`film_kink`]: the contact slope in K, the difference over the
//! film's stretch as a constant force in the right-hand side); the pairs that cross are found
//! by solving, checking which the solution carries past 2εa, and solving again with those
//! (at most three solves an iteration). Measured at φ = 0.60, γ̇* = 10⁻⁹: Newton's iterations
//! per step fell from 7.3 to 2.4. It is also what makes the low rates right: without it the
//! iterates chattered across 2εa and Newton stopped short of the solution, and the viscosity
//! of φ = 0.50 at γ̇* = 10⁻⁸ came out 1.5 times its low-rate plateau; with it, on the plateau.
//! Taking the contact slope for every pair near 2εa instead is wrong (it holds closing pairs apart and Newton, stopping on small corrections, stops there;
//! the contacts of a whole run never formed), hence the piecewise model.
//!
//! # Time step
//! dt adapts to two accuracy criteria, each a bound on what one step may change:
//! * the flow: |L′| dt ≤ `strain_per_step`, |L′| the largest entry of the traceless part of
//!   the velocity gradient (the shear), so a flow-curve point of strain γ takes at least
//!   γ / `strain_per_step` steps. An isotropic rate changes every gap alike and is left to the
//!   gap criterion (the protocol's compression sets its rate per step, ε̇ dt fixed, and would
//!   otherwise shrink dt step after step);
//! * the gaps: the largest relative change of any pair's gap, |Δu| / (u + 2εa), at most
//!   `gap_change`. It bounds how far a pair moves along the 1/u lubrication law in one step
//!   (the law's own sub-stepping resolves the ODE of u within the step, but the relative
//!   velocity it sees is constant over the step).
//!
//! After an accepted step dt is scaled by 0.9 `gap_change` / ρ (ρ the measured gap change),
//! between 0.5 and 1.5, within [`dt_min`, `dt_max`]. A step whose gap change exceeds twice
//! `gap_change`, or whose Newton iteration does not converge in `max_newton` iterations, is
//! redone from its start with half the dt; a dt below `dt_min` ends the run with a message
//! naming the values. A gap change that halving dt does not reduce by a quarter is not a
//! resolution error but a jump of the law's own (a contact switching status, a film draining
//! within the step, at any dt): that step is accepted and counted
//! (`unresolved_gap_changes`), and the next dt is chosen as if the change had been
//! `gap_change`. The run records the range of dt it used ([`CoupledStats`]).
//!
//! # Cost
//! One step costs one law evaluation per Newton iteration plus one (the final state), and one
//! conjugate-gradient solve per iteration. Each CG iteration is one product with the strong
//! pairs' K (gaps below a tenth of a radius: the contacts and near pairs; each pair's
//! resistance once, then each body's sum in its row's order, the same bits for any number of
//! threads); the far pairs, most of the interactions with the paper's max_dist = 2, enter the
//! systems on the block diagonal only (twice their diagonal blocks, an upper bound of their
//! Jacobian, so that Newton's iteration still contracts). The systems are solved by faer's
//! matrix-free conjugate gradient: K is never assembled. A direct sparse factorisation was
//! tried and measured slower: faer's sparse Cholesky of the strong pairs' system (AMD ordering,
//! its symbolic part reused while the strong pairs join the same bodies) at N = 250, φ = 0.60
//! and 0.66, γ̇* = 10⁻⁷ and 10⁻⁹ cost 2–4 times the conjugate gradient's step, because the
//! factor of this periodic 3D network fills in to a quarter to a half of the dense 6N × 6N
//! lower triangle (2.6–5·10⁵ entries for 2.8–4.2·10⁴ in the matrix), even with only the pairs
//! within 10⁻² radii in it.

pub mod system;

use crate::engine::interactions::Interaction;
use crate::engine::self_coupling::PairCoupling;
use crate::law::{LubricationLaw, PairObservables, PairParams, SharedParams};
use crate::vec3::Vec3;
use system::PairJacobian;

/// The coupled integrator's settings (`[coupled]` in a scene or suspension file).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoupledSettings {
    /// Largest |L′| dt per step, L′ the traceless part of the velocity gradient [-].
    pub strain_per_step: f64,
    /// Largest relative change of a pair's gap per step, |Δu| / (u + 2εa) [-].
    pub gap_change: f64,
    /// Newton stops when its last correction moves no sphere by more than this many asperity
    /// heights 2εa [-].
    pub newton_tol: f64,
    /// Newton also stops only when no sphere's net force (nor its net torque over its radius)
    /// exceeds this many times the mean pair load of a sphere, 2 Σ|f| / N over the pairs [-]
    /// (`coupled_step::newton_residual`).
    pub force_tol: f64,
    /// Newton iterations per step before the step is redone with half the dt.
    pub max_newton: u32,
    /// Relative residual of each linear solve [-], tightened toward `force_tol` over the
    /// iterate's force residual as that nears it, at most to 10⁻² (`coupled_step`'s
    /// `linear_tolerance`).
    pub cg_tol: f64,
    /// Conjugate-gradient iterations per linear solve.
    pub max_cg: u32,
    /// Smallest dt \[s\]: below it the run ends.
    pub dt_min: f64,
    /// Largest dt \[s\] (may be infinite: then the flow criterion bounds dt).
    pub dt_max: f64,
}

impl CoupledSettings {
    /// The defaults for a run starting at `dt`: dt may shrink a thousandfold and grow without
    /// other bound than the two accuracy criteria.
    pub fn defaults(dt: f64) -> Self {
        Self {
            strain_per_step: 5e-4,
            gap_change: 0.5,
            newton_tol: 0.1,
            force_tol: 1e-2,
            max_newton: 12,
            cg_tol: 0.1,
            max_cg: 2000,
            dt_min: dt * 1e-3,
            dt_max: f64::INFINITY,
        }
    }
}

impl CoupledSettings {
    /// The dt a shear at rate `gdot` \[1/s\] grows to: the flow bound strain_per_step / γ̇,
    /// or `dt_max` where that is smaller (the gap criterion may keep dt lower still).
    pub fn flow_dt(&self, gdot: f64) -> f64 {
        (self.strain_per_step / gdot).min(self.dt_max)
    }

    /// The coupled step at a fixed `dt` (dt_min = dt_max = dt) with neither accuracy criterion:
    /// how large a step the method survives, for stability maps. A step whose Newton
    /// iteration does not converge then ends the run (dt cannot be halved).
    pub fn fixed(dt: f64) -> Self {
        Self {
            strain_per_step: f64::INFINITY,
            gap_change: f64::INFINITY,
            dt_min: dt,
            dt_max: dt,
            ..Self::defaults(dt)
        }
    }
}

impl Default for CoupledSettings {
    /// The defaults for a first dt of 1 s ([`CoupledSettings::defaults`]).
    fn default() -> Self {
        Self::defaults(1.0)
    }
}

/// What the coupled integrator did so far (kept in checkpoints, written to summary.json).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoupledStats {
    /// Accepted steps.
    pub steps: u64,
    /// Steps redone with a smaller dt.
    pub rejected: u64,
    /// Newton iterations of the accepted steps.
    pub newton_iterations: u64,
    /// Conjugate-gradient iterations of the accepted steps.
    pub cg_iterations: u64,
    /// Smallest dt of an accepted step \[s\].
    pub dt_min_used: f64,
    /// Largest dt of an accepted step \[s\].
    pub dt_max_used: f64,
    /// The gap change ρ of the last accepted step [-].
    pub last_gap_change: f64,
    /// Steps accepted with a gap change above twice `gap_change` because halving dt did not
    /// reduce it (a jump of the law's own, not a resolution error).
    pub unresolved_gap_changes: u64,
}

impl Default for CoupledStats {
    fn default() -> Self {
        Self {
            steps: 0,
            rejected: 0,
            newton_iterations: 0,
            cg_iterations: 0,
            dt_min_used: f64::INFINITY,
            dt_max_used: 0.0,
            last_gap_change: 0.0,
            unresolved_gap_changes: 0,
        }
    }
}

impl CoupledStats {
    /// Count an accepted step of `dt` that took `newton` iterations and `cg` CG iterations.
    pub fn accept(&mut self, dt: f64, newton: u32, cg: u64, gap_change: f64) {
        self.steps += 1;
        self.newton_iterations += newton as u64;
        self.cg_iterations += cg;
        self.dt_min_used = self.dt_min_used.min(dt);
        self.dt_max_used = self.dt_max_used.max(dt);
        self.last_gap_change = gap_change;
    }
}

/// Newton's first guess beyond the free motion: the change the last accepted step made to each
/// body's velocity and spin (from that step's free motion without gravity, where its Newton
/// started before this guess was added), scaled by the ratio of
/// the dts and by a weight w in [0, 1], as if the pair forces changed the velocities at the same
/// rate again. An overdamped suspension's velocities follow its slowly changing force balance,
/// and the first correction
/// from the free motion alone was 0.5–2 asperity heights at φ = 0.66, γ̇* = 10⁻⁷ (N = 250,
/// St = 7·10⁻⁴), so that Newton needed three iterations before its corrections fell below
/// `newton_tol`. Measured on the bench's prepared states: Newton's iterations a step
/// 3.35 → 2.61 there, 1.28 → 1.18 at φ = 0.60, 10⁻⁷; the conjugate-gradient iterations 21 % fewer
/// at φ = 0.60, 10⁻⁹; no change at γ̇* ≥ 10⁻⁵, where one iteration already suffices. Only the
/// first guess changes: the converged step is the same solution of eq. (1). Kept in
/// checkpoints (the next step's guess depends on it, and resume is bitwise).
///
/// Where the steps are a good part of the inertial and contact times (γ̇* = 10⁻³ at the bench's
/// St: dt = 0.5, a few t_contact) successive changes are not alike, and the full extrapolation
/// doubled Newton's iterations there (1.08 → 2.01 a step at φ = 0.60). The weight is therefore
/// learnt from the run: after each step, the least-squares factor by which the prediction
/// (the previous change, scaled to the dt) matched the change that came, clamped to [0, 1]
/// (spins counted times their body's radius, as velocities).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Predictor {
    /// Per body, the last accepted step's change to (velocity, spin) from its free motion
    /// without gravity (empty before the first).
    pub change: Vec<(Vec3, Vec3)>,
    /// That step's dt \[s\].
    pub dt: f64,
    /// How much of the extrapolation the next guess takes [-].
    pub weight: f64,
}

impl Predictor {
    /// Add the scaled last change to `motion` (per body, velocity and spin) for a step of
    /// `dt`, except on the `blocked` unknowns (per body, `[v_x, v_y, v_z, ω_x, ω_y, ω_z]`;
    /// empty for none), which keep their free motion. Nothing before a first step, or when the
    /// number of bodies changed.
    pub fn extrapolate(&self, motion: &mut [(Vec3, Vec3)], dt: f64, blocked: &[[bool; 6]]) {
        if self.change.len() != motion.len() || self.dt.is_nan() || self.dt <= 0. {
            return;
        }
        let ratio = self.weight * dt / self.dt;
        if ratio == 0. {
            return;
        }
        for (b, (m, (dv, dw))) in motion.iter_mut().zip(&self.change).enumerate() {
            for k in 0..3 {
                let held = |k: usize| blocked.get(b).is_some_and(|d| d[k]);
                if !held(k) {
                    m.0[k] += dv[k] * ratio;
                }
                if !held(3 + k) {
                    m.1[k] += dw[k] * ratio;
                }
            }
        }
    }

    /// After an accepted step of `dt` that changed the velocities and spins by `change` (from
    /// its free motion without gravity), for bodies of `radius`: learn the weight (how well
    /// the previous change, scaled to `dt`, predicted this one) and keep this change.
    pub fn record(&mut self, change: Vec<(Vec3, Vec3)>, dt: f64, radius: &[f64]) {
        let (mut along, mut norm) = (0.0, 0.0);
        if self.change.len() == change.len() && self.dt > 0. {
            let ratio = dt / self.dt;
            for (((pv, pw), (cv, cw)), &a) in self.change.iter().zip(&change).zip(radius) {
                let (pv, pw) = (pv * ratio, pw * (ratio * a));
                along += pv.dot(cv) + pw.dot(&(cw * a));
                norm += pv.norm_squared() + pw.norm_squared();
            }
        }
        self.weight = if norm > 0. && along.is_finite() {
            (along / norm).clamp(0., 1.)
        } else {
            0.
        };
        self.change = change;
        self.dt = dt;
    }
}

/// The next dt after an accepted step of `dt` whose largest relative gap change was `rho`,
/// with entries of the traceless velocity gradient up to `vel_grad_max` [1/s].
pub fn next_dt(s: &CoupledSettings, dt: f64, rho: f64, vel_grad_max: f64) -> f64 {
    let factor = if rho > 0. {
        (0.9 * s.gap_change / rho).clamp(0.5, 1.5)
    } else {
        1.5
    };
    let mut next = dt * factor;
    if vel_grad_max > 0. {
        next = next.min(s.strain_per_step / vel_grad_max);
    }
    next.min(s.dt_max).max(s.dt_min)
}

/// d(normal force)/d(relative normal velocity) over a step of `dt` [N·s/m]: the law's normal
/// direction is the lubrication dashpot 3/2 ν_n/u (in the θ-method, a stiffness
/// 3/(2θ dt) ν_n/u over the step) in parallel with the asperity spring (in asperity contact),
/// the two in series with the surface spring kn (module `law::normal`, eq. of Chèvremont et
/// al. 2020). The derivative of k (un − u) with respect to un is then
/// kn (k_asp + k_lub) / (kn + k_asp + k_lub), times dt for a velocity.
pub fn normal_resistance(
    law: &LubricationLaw,
    p: &PairParams,
    u: f64,
    contact: bool,
    dt: f64,
) -> f64 {
    let k_asperity = if contact { p.keps } else { 0. };
    let k_lub = if p.eta > 0. && u > 0. {
        1.5 * p.nun / u / (law.theta * dt)
    } else {
        0.
    };
    let parallel = k_asperity + k_lub;
    let stiffness = if parallel.is_finite() {
        p.kn * parallel / (p.kn + parallel)
    } else {
        p.kn
    };
    if stiffness.is_finite() && stiffness > 0. {
        dt * stiffness
    } else {
        0.
    }
}

/// Where a pair out of asperity contact meets its asperities: the undeformed-gap closing
/// `d_un` \[m\] that brings its film gap u down to 2εa, and its normal resistance beyond
/// (`c_contact`, the asperity-contact branch of [`normal_resistance`]). `None` in asperity
/// contact, or without a film (nothing then delays the contact).
///
/// The law's normal force is continuous at u = 2εa but the step's normal resistance is not: it
/// jumps from the film's, kn k_lub/(kn + k_lub) with k_lub = 3/2 ν_n/(u θ dt), to about kn
/// (×10² at dt = 400 t_contact). Quasi-static flow rests many contacts on their asperities,
/// and a Newton step that takes each pair's slope on the side its iterate is on pushes a
/// closing film pair through 2εa with a force change ~10² times too small (measured at
/// φ = 0.60, γ̇* = 10⁻⁹: ~95 of ~520 contacts crossing at every iterate, Newton converging
/// linearly). The coupled step therefore models such a pair piecewise: the film's slope up to
/// 2εa, the contact's beyond (`Simulation::coupled_attempt`). On the film branch u follows un
/// through the series spring, Δu = Δun kn/(kn + k_lub), hence d_un = (u − 2εa)(kn + k_lub)/kn.
pub fn film_kink(
    law: &LubricationLaw,
    p: &PairParams,
    u: f64,
    contact: bool,
    dt: f64,
) -> Option<Kink> {
    if contact || !(p.eta > 0. && u > 0.) {
        return None;
    }
    let k_lub = 1.5 * p.nun / u / (law.theta * dt);
    let d_un = (u - 2. * p.eps * p.a).max(0.) * (p.kn + k_lub) / p.kn;
    let c_contact = normal_resistance(law, p, u, true, dt);
    (d_un.is_finite() && c_contact.is_finite()).then_some(Kink { d_un, c_contact })
}

/// A film pair's asperity contact ahead ([`film_kink`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kink {
    /// Closing of the undeformed gap that reaches the asperities \[m\].
    pub d_un: f64,
    /// Normal resistance in asperity contact [N·s/m].
    pub c_contact: f64,
}

/// One interaction's linearised response over the step after the law has run on it (its
/// state holds the end-of-step gap and flags, `obs` its damping coefficients), with its
/// asperity contact ahead when it is on the film branch ([`film_kink`]); `None` for an ended
/// interaction or one without a normal yet.
pub fn pair_jacobian(
    law: &LubricationLaw,
    shared: &SharedParams,
    (it, obs): (&Interaction, &PairObservables),
    radii: (f64, f64),
    dt: f64,
) -> Option<(PairJacobian, Option<Kink>)> {
    if it.ended {
        return None;
    }
    let normal = it.normal?;
    let p = PairParams::of_pair(&it.params, radii.0, radii.1, shared);
    let c = PairCoupling::of(law, shared, it, obs, radii, dt);
    let c_normal = normal_resistance(law, &p, it.state.u, it.state.contact, dt);
    let kink = film_kink(law, &p, it.state.u, it.state.contact, dt);
    let jac = PairJacobian {
        i: it.i,
        j: it.j,
        normal,
        arms: radii,
        c_normal,
        c_shear: c.c_shear,
        c_roll: c.c_roll,
        c_twist: c.c_twist,
    };
    Some((jac, kink))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The next dt follows the measured gap change, within the flow bound and [dt_min, dt_max].
    #[test]
    fn next_dt_follows_the_gap_change_within_its_bounds() {
        let s = CoupledSettings::defaults(1.0);
        assert_eq!(next_dt(&s, 1.0, 0.0, 0.0), 1.5);
        assert_eq!(next_dt(&s, 1.0, 10.0, 0.0), 0.5);
        assert!((next_dt(&s, 1.0, 0.45, 0.0) - 1.0).abs() < 1e-12);
        // |L| dt ≤ strain_per_step.
        assert_eq!(next_dt(&s, 1.0, 0.0, 1e-2), 5e-4 / 1e-2);
        let capped = CoupledSettings { dt_max: 1.2, ..s };
        assert_eq!(next_dt(&capped, 1.0, 0.0, 0.0), 1.2);
        assert_eq!(next_dt(&s, 1e-3, 10.0, 0.0), 1e-3);
    }

    /// The predictor adds the last change scaled by the ratio of the dts, not on blocked
    /// unknowns, and nothing before a first step or for another number of bodies.
    #[test]
    fn predictor_extrapolates_the_last_change() {
        let p = Predictor {
            change: vec![
                (Vec3::new(1., 2., 3.), Vec3::new(4., 5., 6.)),
                (Vec3::new(-1., 0., 1.), Vec3::new(0., 2., 0.)),
            ],
            dt: 2.0,
            weight: 1.0,
        };
        let start = vec![(Vec3::new(10., 10., 10.), Vec3::zeros()); 2];
        let mut m = start.clone();
        p.extrapolate(&mut m, 1.0, &[]);
        assert_eq!(m[0], (Vec3::new(10.5, 11., 11.5), Vec3::new(2., 2.5, 3.)));
        assert_eq!(m[1], (Vec3::new(9.5, 10., 10.5), Vec3::new(0., 1., 0.)));
        let mut held = start.clone();
        let blocked = [[false; 6], [true, false, false, false, true, false]];
        p.extrapolate(&mut held, 1.0, &blocked);
        assert_eq!(held[0], m[0]);
        assert_eq!(held[1], (Vec3::new(10., 10., 10.5), Vec3::zeros()));
        let mut fresh = start.clone();
        Predictor::default().extrapolate(&mut fresh, 1.0, &[]);
        assert_eq!(fresh, start);
        let mut three = vec![start[0]; 3];
        p.extrapolate(&mut three, 1.0, &[]);
        assert_eq!(three, vec![start[0]; 3]);
        let mut half = start.clone();
        Predictor { weight: 0.5, ..p }.extrapolate(&mut half, 2.0, &[]);
        assert_eq!(half, m);
    }

    /// The weight is the least-squares factor of the prediction against the change that came,
    /// within [0, 1]; zero after a first step.
    #[test]
    fn predictor_learns_its_weight() {
        let radius = [2.0];
        let mut p = Predictor::default();
        let change = |s: f64| vec![(Vec3::new(s, 0., 0.), Vec3::new(0., 0., s))];
        p.record(change(1.0), 1.0, &radius);
        assert_eq!(p.weight, 0.0);
        // Half the change over twice the dt: the prediction was four times too large.
        p.record(change(0.5), 2.0, &radius);
        assert_eq!((p.weight, p.dt), (0.25, 2.0));
        p.record(change(0.5), 2.0, &radius);
        assert_eq!(p.weight, 1.0);
        p.record(change(2.0), 2.0, &radius);
        assert_eq!(p.weight, 1.0, "clamped");
        p.record(change(-2.0), 2.0, &radius);
        assert_eq!(p.weight, 0.0, "clamped");
    }

    /// The default law and a pair of unit spheres of the default material in a fluid of unit
    /// viscosity (ε = 10⁻³, keps = 3).
    fn unit_pair() -> (LubricationLaw, PairParams) {
        let fluid = crate::law::FluidParams {
            eta: 1.0,
            eps: 1e-3,
            keps: 3.0,
        };
        let m = crate::law::Material::default();
        let p = PairParams::from_materials(&m, 1.0, &m, 1.0, &fluid);
        (LubricationLaw::default(), p)
    }

    /// The asperity contact ahead of a film pair: the un-closing that brings u to 2εa through
    /// the series spring, and the contact branch's resistance; none in contact or without a
    /// film.
    #[test]
    fn film_kink_is_where_the_film_meets_the_asperities() {
        let (law, p) = unit_pair();
        let (dt, height) = (1e-2, 2. * p.eps * p.a);
        let u = 1.5 * height;
        let kink = film_kink(&law, &p, u, false, dt).expect("a film pair");
        let k_lub = 1.5 * p.nun / u / (law.theta * dt);
        let expected = 0.5 * height * (p.kn + k_lub) / p.kn;
        assert!((kink.d_un / expected - 1.0).abs() < 1e-12, "{kink:?}");
        assert!(kink.d_un > 0.5 * height);
        assert_eq!(kink.c_contact, normal_resistance(&law, &p, u, true, dt));
        assert!(kink.c_contact > normal_resistance(&law, &p, u, false, dt));
        assert_eq!(film_kink(&law, &p, 0.5 * height, true, dt), None);
        let dry = PairParams {
            eta: 0.,
            nun: 0.,
            ..p
        };
        assert_eq!(film_kink(&law, &dry, u, false, dt), None);
    }

    /// The normal resistance: kn dt where the dashpot is infinitely stiff (u → 0), the
    /// dashpot's where it is much softer than the spring, kn keps/(kn + keps) dt without fluid
    /// in asperity contact, 0 without fluid nor contact.
    #[test]
    fn normal_resistance_is_the_series_of_spring_and_dashpot() {
        let (law, p) = unit_pair();
        let dt = 1e-9;
        assert!((normal_resistance(&law, &p, 1e-300, false, dt) / (dt * p.kn) - 1.0).abs() < 1e-9);
        let u = 1e3; // a soft dashpot: ≈ 3/2 ν_n/(u θ)
        let soft = normal_resistance(&law, &p, u, false, 1.0);
        assert!((soft / (1.5 * p.nun / u / law.theta) - 1.0).abs() < 1e-6);
        let dry = PairParams {
            eta: 0.,
            nun: 0.,
            ..p
        };
        let both = dry.kn * dry.keps / (dry.kn + dry.keps);
        assert!((normal_resistance(&law, &dry, 1e-4, true, dt) / (dt * both) - 1.0).abs() < 1e-12);
        assert_eq!(normal_resistance(&law, &dry, 1e-4, false, dt), 0.0);
    }
}
