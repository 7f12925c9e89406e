//! Newton's equations for free spheres: YADE's `NewtonIntegrator` (`pkg/dem/NewtonIntegrator.cpp`)
//! with no damping, no gravity and no blocked degrees of freedom.
//!
//! Leapfrog: v ← v + dt (F/m + L_prev v) (the convective term only for homoDeform = 2),
//! ω ← ω + dt T/I, then — the homothetic part — v ← v + ΔL x when the velocity gradient L
//! changed since the last step (homoDeform ≥ 1), and finally x ← x + dt v; the spheres also
//! take up the spin of that change, ω ← ω + (−R₁₂, R₀₂, −R₀₁) with R = ½(ΔL − ΔLᵀ)
//! (`leapfrogSphericalRotate`), so a simple shear switched on at step 0 sets every sphere
//! spinning at −γ̇/2 about z.
//! A velocity gradient set by the user takes effect at the start of this stage.

use crate::engine::cell::PeriodicCell;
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

/// The integrator's memory: the velocity gradient of the previous step (YADE `prevVelGrad`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Newton {
    /// YADE `Cell.homoDeform` (0, 1 or 2).
    pub homo_deform: u8,
    /// L of the previous step [1/s].
    pub prev_vel_grad: Mat3,
}

impl Newton {
    /// A fresh integrator (`prevVelGrad` = 0).
    pub fn new(homo_deform: u8) -> Self {
        Self {
            homo_deform,
            prev_vel_grad: Mat3::zeros(),
        }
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
}

impl BodyUpdate {
    /// The velocity and spin a sphere at `x` moving with `v`, `w` has at the end of the step
    /// without any force or torque: the convective term (homoDeform = 2) and the homothetic
    /// velocity and spin of a change of L, as [`BodyUpdate::advance`] adds them (the coupled
    /// integrator's v*, ω*: [`crate::engine::coupled`]).
    #[inline]
    pub fn free_motion(&self, x: &Vec3, v: &Vec3, w: &Vec3) -> (Vec3, Vec3) {
        let mut v_free = *v;
        if self.convective {
            v_free += mat_vec(&self.prev_vel_grad, v) * self.dt;
        }
        let mut w_free = *w;
        if self.homothetic_change {
            v_free += mat_vec(&self.d_vel_grad, x);
            w_free += self.d_spin;
        }
        (v_free, w_free)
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
        if self.homothetic_change {
            *v += mat_vec(&self.d_vel_grad, x);
        }
        *x += *v * dt;
        if self.homothetic_change {
            *w += self.d_spin;
        }
    }
}
