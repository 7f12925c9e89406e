//! The tangential direction and the torques.
//!
//! The tangential force is a Maxwell element: the contact spring ks in series with the tangential
//! lubrication dashpot ν_t = (π η / 2) [−2a + (2a + u) ln((2a + u)/u)], integrated by backward
//! Euler over the shear increment of the step. In asperity contact the spring acts alone up to
//! the Coulomb limit μ |F_n,contact|; beyond it the contact force is capped and the capped value
//! relaxes through the dashpot. Roll and twist lubrication torques are linear in the relative
//! angular velocity with logarithmic gap dependence:
//!
//! ```text
//!   C_roll  = ν_n (3a/2 + 63u/500) ln(a/u) (ω₂ − ω₁)_⊥
//!   C_twist = ν_n u ln(a/u) (ω₂ − ω₁)_∥
//! ```
//!
//! Ported from `Law2_ScGeom_VirtualLubricationPhys::shearForce_firstOrder`,
//! `shearForce_firstOrder_log`, `computeShearForceAndTorques` and
//! `computeShearForceAndTorques_log` (YADE `pkg/dem/Lubrication.cpp`). The two gap variables
//! (u for resolutions 0 and 3, δ = ln(u/a) for 1 and 2) share one control flow,
//! `LubricationLaw::shear_force_and_torques`, generic over the terms a kernel computes
//! ([`Switches`]).

use super::terms::Switches;
use super::{formulas, LawEvents, LubricationLaw, LubricationState, PairParams, ScGeom};
use crate::vec3::Vec3;
use std::f64::consts::PI;

/// The tangential lubrication coefficient ν_t = (π η / 2) [−2a + (2a + u)(ln(2a + u) − ln u)]
/// [N·s/m] at gap `u` (`ln_u` = ln u), as `computeShearForceAndTorques` evaluates it.
#[inline]
pub(super) fn tangential_dashpot(p: &PairParams, u: f64, ln_u: f64, a: f64) -> f64 {
    formulas::tangential_dashpot(p.eta, a, u, (2. * a + u).ln(), ln_u)
}

/// The same with δ = ln(u/a): ν_t = (π η a / 2) [−2 + (2 + e^δ)(ln(2 + e^δ) − δ)], as
/// `computeShearForceAndTorques_log` evaluates it.
#[inline]
pub(super) fn tangential_dashpot_log(p: &PairParams, delta: f64, a: f64) -> f64 {
    let ed = delta.exp();
    PI * p.eta / 2. * a * (-2. + (2. + ed) * ((2. + ed).ln() - delta))
}

impl LubricationLaw {
    /// The Maxwell tangential force, given ν_t; shared by both gap variables.
    ///
    /// `log_variant` selects the algebraically equal but differently rounded slip update of
    /// `shearForce_firstOrder_log`. With `friction` the Coulomb limit is μ |F_n,contact| as
    /// YADE computes it; without, the limit is 0, which is the same number whenever the pair's μ
    /// is +0 and the normal contact force is finite (the frictionless kernels).
    #[inline(always)]
    fn maxwell_shear_force(
        p: &PairParams,
        s: &mut LubricationState,
        geom: &ScGeom,
        (nut, dt): (f64, f64),
        friction: bool,
        log_variant: bool,
    ) {
        let ft_prev = geom.rotate(&s.shear_force);
        s.cs = nut;
        let coulomb = s.contact.then(|| {
            if friction {
                formulas::coulomb_limit(&s.normal_contact_force, p.mum)
            } else {
                0.
            }
        });
        let ft =
            formulas::maxwell_step(ft_prev, geom.shear_inc, p.ks, nut, dt, coulomb, log_variant);
        s.shear_force = ft.force;
        s.shear_contact_force = ft.contact;
        s.shear_lubrication_force = ft.lubrication;
        s.slip = ft.slip;
    }

    /// Zero tangential force when tangential lubrication is switched off.
    #[inline(always)]
    fn no_shear_force(s: &mut LubricationState) {
        s.shear_force = Vec3::zeros();
        s.shear_contact_force = Vec3::zeros();
        s.shear_lubrication_force = Vec3::zeros();
    }

    /// Mirrors `computeShearForceAndTorques` (resolutions 0 and 3) and
    /// `computeShearForceAndTorques_log` (resolutions 1 and 2, with δ = ln(u/a)): the
    /// tangential force, the normal damping coefficient, and the torques on bodies 1 and 2
    /// from the tangential force at the contact point plus the roll and twist lubrication
    /// torques. `sw` says which terms are computed ([`Switches`]).
    ///
    /// With u: where a fluid is present and u ≤ 0 YADE skips the whole computation, leaving
    /// the previous tangential force in place (and applied) and no torque. With δ: the torques
    /// vanish unless δ > 0, i.e. whenever u < a (YADE's behaviour, kept).
    // `!(u > 0)`, not `u <= 0`: a NaN gap takes the early return, as in YADE.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    #[inline(always)]
    pub(super) fn shear_force_and_torques<S: Switches>(
        &self,
        sw: S,
        p: &PairParams,
        s: &mut LubricationState,
        (geom, dt): (&ScGeom, f64),
        events: &mut LawEvents,
    ) -> (Vec3, Vec3) {
        let log = self.resolution.uses_log_gap();
        let a = geom.mean_radius();
        if !log && sw.skips_closed_gap(p) && !(s.u > 0.) {
            events.negative_gap += 1;
            return (Vec3::zeros(), Vec3::zeros());
        }
        // ln u serves both the tangential dashpot and the torques (YADE takes it twice).
        let ln_u = if !log && sw.needs_ln_gap(self, p) {
            s.u.ln()
        } else {
            0.
        };
        if sw.tangential(self) {
            let nut = match (sw.fluid(p), log) {
                (false, _) => 0.,
                (true, false) => tangential_dashpot(p, s.u, ln_u, a),
                (true, true) => tangential_dashpot_log(p, s.delta, a),
            };
            Self::maxwell_shear_force(p, s, geom, (nut, dt), sw.friction(), log);
        } else {
            Self::no_shear_force(s);
        }
        if p.nun > 0. {
            s.cn = formulas::normal_damping(p.nun, s.u);
        }
        if !sw.any_torque(self, p) {
            return (Vec3::zeros(), Vec3::zeros());
        }
        let (roll, twist) = (sw.roll(self, p), sw.twist(self, p));
        let (mut cr, mut ct) = (Vec3::zeros(), Vec3::zeros());
        if roll || twist {
            let (roll_vel, twist_vel) = formulas::roll_and_twist(geom.relative_spin, &geom.normal);
            let coefficients = if log {
                self.roll_twist_coefficients_log(p, s.delta, a)
            } else {
                self.roll_twist_coefficients(p, s.u, ln_u, a)
            };
            if let Some((c_roll, c_twist)) = coefficients {
                if roll {
                    cr = roll_vel * c_roll;
                }
                if twist {
                    ct = twist_vel * c_twist;
                }
            }
        }
        let arms = (geom.radius1, geom.radius2, geom.penetration_depth);
        formulas::torques(&s.shear_force, &geom.normal, arms, cr, ct)
    }

    /// Resolutions 0 and 3: the roll and twist lubrication coefficients [N·m·s] at gap `u`
    /// (`ln_u` = ln u), c_roll = ν_n (3a/2 + 63u/500) ln(a/u) and c_twist = ν_n u ln(a/u), or
    /// `None` where YADE applies no lubrication torque (u ≥ a). Whether each torque is switched
    /// on is the caller's business.
    pub fn roll_twist_coefficients(
        &self,
        p: &PairParams,
        u: f64,
        ln_u: f64,
        a: f64,
    ) -> Option<(f64, f64)> {
        if a > u {
            Some(formulas::roll_twist_coefficients(
                p.nun,
                a,
                u,
                p.ln_a - ln_u,
            ))
        } else {
            None
        }
    }

    /// Resolutions 1 and 2: the roll and twist coefficients [N·m·s] with δ = ln(u/a),
    /// c_roll = −(3/2) ν_n a (21 e^δ/250 + 1) δ and c_twist = −ν_n a e^δ δ, or `None` where YADE
    /// applies no torque (δ ≤ 0, i.e. u ≤ a; where it does apply them they are negative).
    pub fn roll_twist_coefficients_log(
        &self,
        p: &PairParams,
        delta: f64,
        a: f64,
    ) -> Option<(f64, f64)> {
        if delta > 0. {
            Some(formulas::roll_twist_coefficients_log(p.nun, a, delta))
        } else {
            None
        }
    }
}
