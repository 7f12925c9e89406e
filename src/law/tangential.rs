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
//! `computeShearForceAndTorques_log` (YADE `pkg/dem/Lubrication.cpp`).

use super::{formulas, BodyMotion, LawEvents, LubricationLaw, LubricationState, PairParams};
use crate::engine::geometry::ScGeom;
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
    /// `shearForce_firstOrder_log`. `FRICTION` computes the Coulomb limit μ |F_n,contact| as
    /// YADE does; without it the limit is 0, which is the same number whenever the pair's μ is
    /// +0 and the normal contact force is finite (the frictionless kernels of
    /// [`super::kernel`]). The full kernel always takes `FRICTION = true`.
    pub(super) fn maxwell_shear_force<const FRICTION: bool>(
        &self,
        p: &PairParams,
        s: &mut LubricationState,
        geom: &ScGeom,
        nut: f64,
        dt: f64,
        log_variant: bool,
    ) {
        let ft_prev = geom.rotate(&s.shear_force);
        s.cs = nut;
        let coulomb = s.contact.then(|| {
            if FRICTION {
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
    pub(super) fn no_shear_force(s: &mut LubricationState) {
        s.shear_force = Vec3::zeros();
        s.shear_contact_force = Vec3::zeros();
        s.shear_lubrication_force = Vec3::zeros();
    }

    /// Torques from the tangential force acting at the contact point plus the lubrication torques.
    pub(super) fn total_torques(
        geom: &ScGeom,
        shear_force: &Vec3,
        roll: Vec3,
        twist: Vec3,
    ) -> (Vec3, Vec3) {
        let arms = (geom.radius1, geom.radius2, geom.penetration_depth);
        formulas::torques(shear_force, &geom.normal, arms, roll, twist)
    }

    /// Relative angular velocity split into its roll (tangent) and twist (normal) parts.
    pub(super) fn roll_and_twist_velocity(geom: &ScGeom, m: &BodyMotion) -> (Vec3, Vec3) {
        formulas::roll_and_twist(m.ang_vel2 - m.ang_vel1, &geom.normal)
    }

    /// Resolutions 0 and 3: mirrors `computeShearForceAndTorques`. Returns the torques on
    /// bodies 1 and 2. With a fluid and u ≤ 0 YADE skips the whole computation, leaving the
    /// previous tangential force in place (and applied) and no torque.
    pub(super) fn shear_force_and_torques(
        &self,
        p: &PairParams,
        s: &mut LubricationState,
        geom: &ScGeom,
        m: &BodyMotion,
        dt: f64,
        events: &mut LawEvents,
    ) -> (Vec3, Vec3) {
        let a = (geom.radius1 + geom.radius2) / 2.;
        if !(p.eta <= 0. || s.u > 0.) {
            events.negative_gap += 1;
            return (Vec3::zeros(), Vec3::zeros());
        }
        // ln u serves both the tangential dashpot and the torques (YADE takes it twice).
        let ln_u = if p.eta > 0. { s.u.ln() } else { 0. };
        if self.tangential {
            let nut = if p.eta > 0. {
                tangential_dashpot(p, s.u, ln_u, a)
            } else {
                0.
            };
            self.maxwell_shear_force::<true>(p, s, geom, nut, dt, false);
        } else {
            Self::no_shear_force(s);
        }
        if p.nun > 0. {
            s.cn = formulas::normal_damping(p.nun, s.u);
        }
        let (roll_vel, twist_vel) = Self::roll_and_twist_velocity(geom, m);
        let (mut cr, mut ct) = (Vec3::zeros(), Vec3::zeros());
        if let Some((c_roll, c_twist)) = self.roll_twist_coefficients(p, s.u, ln_u, a) {
            if self.roll && p.eta > 0. {
                cr = roll_vel * c_roll;
            }
            if self.twist && p.eta > 0. {
                ct = twist_vel * c_twist;
            }
        }
        Self::total_torques(geom, &s.shear_force, cr, ct)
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

    /// Resolutions 1 and 2: mirrors `computeShearForceAndTorques_log`, with ln(u/a) = δ. The
    /// torques vanish unless δ > 0, i.e. whenever u < a (YADE's behaviour, kept).
    pub(super) fn shear_force_and_torques_log(
        &self,
        p: &PairParams,
        s: &mut LubricationState,
        geom: &ScGeom,
        m: &BodyMotion,
        dt: f64,
    ) -> (Vec3, Vec3) {
        let a = (geom.radius1 + geom.radius2) / 2.;
        if self.tangential {
            let nut = if p.eta > 0. {
                tangential_dashpot_log(p, s.delta, a)
            } else {
                0.
            };
            self.maxwell_shear_force::<true>(p, s, geom, nut, dt, true);
        } else {
            Self::no_shear_force(s);
        }
        if p.nun > 0. {
            s.cn = formulas::normal_damping(p.nun, s.u);
        }
        let (roll_vel, twist_vel) = Self::roll_and_twist_velocity(geom, m);
        let (mut cr, mut ct) = (Vec3::zeros(), Vec3::zeros());
        if let Some((c_roll, c_twist)) = self.roll_twist_coefficients_log(p, s.delta, a) {
            if self.roll && p.eta > 0. {
                cr = roll_vel * c_roll;
            }
            if self.twist && p.eta > 0. {
                ct = twist_vel * c_twist;
            }
        }
        Self::total_torques(geom, &s.shear_force, cr, ct)
    }
}
