//! Newton's equations for spheres: YADE's `NewtonIntegrator` (`pkg/dem/NewtonIntegrator.cpp`,
//! `NewtonIntegrator::action`, `leapfrogTranslate`, `leapfrogSphericalRotate`) with no damping,
//! with its gravity and its blocked degrees of freedom.
//!
//! Leapfrog: v ← v + dt ((F/m + g) + L_prev v) (the convective term only for homoDeform = 2,
//! gravity g only when the scene sets one), ω ← ω + dt T/I, then — the homothetic part —
//! v ← v + ΔL x when the velocity gradient L changed since the last step (homoDeform ≥ 1), and
//! finally x ← x + dt v; the spheres also take up the spin of that change,
//! ω ← ω + (−R₁₂, R₀₂, −R₀₁) with R = ½(ΔL − ΔLᵀ), so a simple shear switched on at step 0 sets
//! every sphere spinning at −γ̇/2 about z.
//! A velocity gradient set by the user takes effect at the start of this stage.
//!
//! Blocked degrees of freedom (measured on Debian's YADE 2023.02a, bit for bit): a blocked
//! component gets no acceleration from the force, torque or gravity, yet its velocity is not
//! zeroed, and the convective term L_prev v still enters every component. A body with all six
//! blocked (a fixed body) takes no force at all: only v ← v + (dt L_prev) v (the product taken
//! with dt·L_prev first), and its spin is left alone. The homothetic velocity and spin, and
//! x ← x + dt v, apply to every body, fixed or not: a fixed body at rest in a sheared cell starts
//! moving with the mean flow at its position and spinning at −γ̇/2.

use crate::engine::cell::PeriodicCell;
use crate::engine::particles::BlockedDofs;
use crate::engine::self_coupling::SelfBlock;
use crate::vec3::{mat_vec, Mat3, Vec3};

/// How velocities are updated from the forces of the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Integrator {
    /// YADE's explicit leapfrog (`NewtonIntegrator`): the default, bit for bit YADE's.
    #[default]
    Leapfrog,
    /// Leapfrog with each sphere's own viscous coupling (roll, twist and tangential
    /// lubrication on its own velocities) taken implicitly ([`crate::engine::self_coupling`]): stable
    /// for time steps up to the contact-stiffness limit. Not in YADE; opt-in.
    Implicit,
    /// Backward Euler for all spheres together, implicit in every pair force, with an adaptive
    /// dt ([`crate::engine::coupled`]): steps set by accuracy, not by stiffness. Not in YADE;
    /// opt-in.
    Coupled,
}

impl Integrator {
    /// The scene-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::Leapfrog => "leapfrog",
            Self::Implicit => "implicit",
            Self::Coupled => "coupled",
        }
    }
    /// From the scene-file spelling.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "leapfrog" => Some(Self::Leapfrog),
            "implicit" => Some(Self::Implicit),
            "coupled" => Some(Self::Coupled),
            _ => None,
        }
    }
}

/// The integrator's settings and memory: the velocity gradient of the previous step (YADE
/// `prevVelGrad`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Newton {
    /// YADE `Cell.homoDeform` (0, 1 or 2).
    pub homo_deform: u8,
    /// L of the previous step [1/s].
    pub prev_vel_grad: Mat3,
    /// The gravitational acceleration g (YADE `NewtonIntegrator.gravity`) [m/s²].
    pub gravity: Vec3,
}

impl Newton {
    /// A fresh integrator (`prevVelGrad` = 0) without gravity.
    pub fn new(homo_deform: u8) -> Self {
        Self {
            homo_deform,
            prev_vel_grad: Mat3::zeros(),
            gravity: Vec3::zeros(),
        }
    }

    /// The same integrator with the gravitational acceleration `gravity`.
    pub fn with_gravity(mut self, gravity: Vec3) -> Self {
        self.gravity = gravity;
        self
    }

    /// Start the integration of a step: a pending velocity gradient takes effect, and what
    /// every sphere's update shares is worked out once. Each sphere is then moved by
    /// [`BodyUpdate::advance`] (in any order: they are independent), and the step is closed
    /// by [`Newton::finish`].
    pub fn begin(&self, cell: &mut PeriodicCell, dt: f64, torques: bool) -> BodyUpdate {
        cell.commit_vel_grad();
        let d_vel_grad = cell.vel_grad - self.prev_vel_grad;
        let r = (d_vel_grad - d_vel_grad.transpose()) * 0.5;
        BodyUpdate {
            dt,
            prev_vel_grad: self.prev_vel_grad,
            d_vel_grad,
            d_spin: Vec3::new(-r[(1, 2)], r[(0, 2)], -r[(0, 1)]),
            convective: self.homo_deform > 1,
            homothetic_change: self.homo_deform > 0 && d_vel_grad != Mat3::zeros(),
            torques,
            gravity: self.gravity,
            has_gravity: self.gravity != Vec3::zeros(),
        }
    }

    /// Close the step: remember its velocity gradient (YADE `prevVelGrad`).
    pub fn finish(&mut self, cell: &PeriodicCell) {
        self.prev_vel_grad = cell.vel_grad;
    }
}

/// One step's update of a sphere from its force and torque (made by [`Newton::begin`]).
#[derive(Debug, Clone, Copy)]
pub struct BodyUpdate {
    dt: f64,
    /// L of the previous step, for the convective term.
    prev_vel_grad: Mat3,
    /// ΔL, the change of the velocity gradient since the previous step.
    d_vel_grad: Mat3,
    /// The spin of that change, (−R₁₂, R₀₂, −R₀₁) with R = ½(ΔL − ΔLᵀ).
    d_spin: Vec3,
    /// homoDeform = 2: the convective term L_prev v.
    convective: bool,
    /// homoDeform ≥ 1 and L changed: the homothetic velocity and spin.
    homothetic_change: bool,
    /// The kernel makes torques (otherwise ω changes only by the homothetic spin).
    torques: bool,
    /// The gravitational acceleration g.
    gravity: Vec3,
    /// g ≠ 0: the scenes without gravity never add it (the same bits as before it existed).
    has_gravity: bool,
}

impl BodyUpdate {
    /// The velocity and spin a sphere at `x` moving with `v`, `w` has at the end of the step
    /// without any pair force or torque: gravity, the convective term (homoDeform = 2) and the
    /// homothetic velocity and spin of a change of L, as [`BodyUpdate::advance`] adds them (the
    /// coupled integrator's v*, ω*: [`crate::engine::coupled`]).
    #[inline]
    pub fn free_motion(&self, x: &Vec3, v: &Vec3, w: &Vec3) -> (Vec3, Vec3) {
        let mut v_free = *v;
        if self.convective {
            let mut accel = mat_vec(&self.prev_vel_grad, v);
            if self.has_gravity {
                accel = self.gravity + accel;
            }
            v_free += accel * self.dt;
        } else if self.has_gravity {
            v_free += self.gravity * self.dt;
        }
        let mut w_free = *w;
        if self.homothetic_change {
            v_free += mat_vec(&self.d_vel_grad, x);
            w_free += self.d_spin;
        }
        (v_free, w_free)
    }

    /// [`BodyUpdate::free_motion`] of a body with blocked degrees of freedom `dofs`, as
    /// [`BodyUpdate::advance_blocked`] moves it without force or torque: gravity on its free
    /// translations only, the convective term on all three ((dt L_prev) v for a fixed body),
    /// and the homothetic velocity and spin (the coupled integrator's v*, ω*, which its blocked
    /// components keep).
    pub fn free_motion_blocked(
        &self,
        dofs: BlockedDofs,
        x: &Vec3,
        v: &Vec3,
        w: &Vec3,
    ) -> (Vec3, Vec3) {
        let (mut x1, mut v1, mut w1) = (*x, *v, *w);
        let none = (Vec3::zeros(), Vec3::zeros());
        self.advance_blocked(dofs, (1.0, 1.0), none, &mut x1, &mut v1, &mut w1);
        (v1, w1)
    }

    /// Move one sphere of mass `mass` and inertia `inertia` under `force` and `torque`; with a
    /// `block` (the implicit integrator) the velocity increments are those of
    /// [`SelfBlock::solve`] instead of the explicit ones.
    #[inline]
    pub fn advance(
        &self,
        (mass, inertia): (f64, f64),
        (force, torque): (Vec3, Vec3),
        block: Option<&SelfBlock>,
        x: &mut Vec3,
        v: &mut Vec3,
        w: &mut Vec3,
    ) {
        let dt = self.dt;
        let mut accel = Vec3::new(force.x / mass, force.y / mass, force.z / mass);
        if self.has_gravity {
            accel += self.gravity;
        }
        if self.convective {
            accel += mat_vec(&self.prev_vel_grad, v);
        }
        let ang_accel = Vec3::new(torque.x / inertia, torque.y / inertia, torque.z / inertia);
        match block {
            None => {
                *v += accel * dt;
                if self.torques {
                    *w += ang_accel * dt;
                }
            }
            Some(block) => {
                let (dv, dw) = block.solve(mass, inertia, dt, accel * dt, ang_accel * dt);
                *v += dv;
                *w += dw;
            }
        }
        self.translate_and_spin(x, v, w);
    }

    /// Move one body with blocked degrees of freedom `dofs` (not free: free bodies go through
    /// [`BodyUpdate::advance`]), explicitly, as YADE's `NewtonIntegrator::action` does: a
    /// blocked translation or rotation takes a zero acceleration (its velocity is kept, not
    /// zeroed) while the free ones take F/m + g and T/I; the convective term L_prev v is added
    /// to all three translations; a fixed body (all six blocked) takes only (dt L_prev) v.
    /// Then the homothetic velocity and spin and x ← x + dt v, as for every body.
    #[inline]
    pub fn advance_blocked(
        &self,
        dofs: BlockedDofs,
        (mass, inertia): (f64, f64),
        (force, torque): (Vec3, Vec3),
        x: &mut Vec3,
        v: &mut Vec3,
        w: &mut Vec3,
    ) {
        let dt = self.dt;
        if dofs.is_fixed() {
            if self.convective {
                *v += mat_vec(&(self.prev_vel_grad * dt), v);
            }
        } else {
            // A free component starts from +0 and adds its acceleration, as YADE's does.
            let linear = |k: usize| {
                if dofs.translation(k) {
                    0.0
                } else {
                    0.0 + (force[k] / mass + self.gravity[k])
                }
            };
            let mut accel = Vec3::new(linear(0), linear(1), linear(2));
            if self.convective {
                accel += mat_vec(&self.prev_vel_grad, v);
            }
            *v += accel * dt;
            if self.torques {
                let angular = |k: usize| {
                    if dofs.rotation(k) {
                        0.0
                    } else {
                        0.0 + torque[k] / inertia
                    }
                };
                *w += Vec3::new(angular(0), angular(1), angular(2)) * dt;
            }
        }
        self.translate_and_spin(x, v, w);
    }

    /// The end of every body's update (YADE `leapfrogTranslate`, `leapfrogSphericalRotate`):
    /// the homothetic velocity ΔL x, x ← x + dt v, the homothetic spin.
    #[inline(always)]
    fn translate_and_spin(&self, x: &mut Vec3, v: &mut Vec3, w: &mut Vec3) {
        if self.homothetic_change {
            *v += mat_vec(&self.d_vel_grad, x);
        }
        *x += *v * self.dt;
        if self.homothetic_change {
            *w += self.d_spin;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn update(vel_grad: Mat3, prev: Mat3, gravity: Vec3) -> BodyUpdate {
        let mut cell = PeriodicCell::new(Mat3::identity() * 10.0, vel_grad);
        let newton = Newton {
            homo_deform: 2,
            prev_vel_grad: prev,
            gravity,
        };
        newton.begin(&mut cell, 0.5, true)
    }

    /// A blocked component keeps its velocity and gets no force or gravity; a free one gets
    /// both; the spin of a blocked rotation is kept.
    #[test]
    fn blocked_components_keep_their_velocity() {
        let u = update(Mat3::zeros(), Mat3::zeros(), Vec3::new(0.0, -2.0, 0.0));
        let dofs = BlockedDofs::parse("xzY").unwrap();
        let (mut x, mut v, mut w) = (Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0), Vec3::zeros());
        let force = (Vec3::new(4.0, 4.0, 4.0), Vec3::new(2.0, 2.0, 2.0));
        u.advance_blocked(dofs, (2.0, 1.0), force, &mut x, &mut v, &mut w);
        assert_eq!(v, Vec3::new(1.0, 1.0 + 0.5 * (2.0 - 2.0), 1.0));
        assert_eq!(w, Vec3::new(1.0, 0.0, 1.0));
        assert_eq!(x, v * 0.5);
    }

    /// A fixed body ignores its force and gravity but follows the cell: the convective term
    /// and the homothetic velocity and spin.
    #[test]
    fn fixed_body_follows_only_the_cell() {
        let l = Mat3::new(0.0, 0.2, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0, 0.0);
        let u = update(l, l, Vec3::new(0.0, -2.0, 0.0));
        let (mut x, mut v, mut w) = (
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.4, -0.2, 0.0),
            Vec3::new(0.0, 0.0, 0.3),
        );
        let force = (Vec3::new(4.0, 4.0, 4.0), Vec3::new(2.0, 2.0, 2.0));
        let v0 = v;
        u.advance_blocked(BlockedDofs::ALL, (2.0, 1.0), force, &mut x, &mut v, &mut w);
        assert_eq!(v, v0 + mat_vec(&(l * 0.5), &v0));
        assert_eq!(w, Vec3::new(0.0, 0.0, 0.3));
    }

    /// Gravity of zero is never added: a free body's update is that of a scene without it.
    #[test]
    fn zero_gravity_changes_no_bit() {
        let l = Mat3::new(0.0, 0.2, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0, 0.0);
        let with = update(l, l, Vec3::zeros());
        let mut without = with;
        without.has_gravity = false;
        let start = (
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.4, -0.2, 0.0),
            Vec3::zeros(),
        );
        let force = (Vec3::new(-1e-310, 4.0, 0.0), Vec3::zeros());
        let (mut a, mut b) = (start, start);
        with.advance((2.0, 1.0), force, None, &mut a.0, &mut a.1, &mut a.2);
        without.advance((2.0, 1.0), force, None, &mut b.0, &mut b.1, &mut b.2);
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        assert!(!with.has_gravity);
    }
}
