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

use rayon::prelude::*;

use crate::cell::PeriodicCell;
use crate::particles::Particles;
use crate::self_coupling::SelfBlock;
use crate::vec3::{mat_vec, Mat3};

/// How velocities are updated from the forces of the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Integrator {
    /// YADE's explicit leapfrog (`NewtonIntegrator`): the default, bit for bit YADE's.
    #[default]
    Leapfrog,
    /// Leapfrog with each sphere's own viscous coupling (roll, twist and tangential
    /// lubrication on its own velocities) taken implicitly ([`crate::self_coupling`]): stable
    /// for time steps up to the contact-stiffness limit. Not in YADE; opt-in.
    Implicit,
}

impl Integrator {
    /// The scene-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::Leapfrog => "leapfrog",
            Self::Implicit => "implicit",
        }
    }
    /// From the scene-file spelling.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "leapfrog" => Some(Self::Leapfrog),
            "implicit" => Some(Self::Implicit),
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

    /// Integrate every sphere over `dt` with the forces and torques of the step; with
    /// `self_blocks` (one per body) the velocity increments are those of
    /// [`SelfBlock::solve`] instead of the explicit ones. With `torques = false` (the scene's
    /// kernel makes no torque) the angular velocities change only by the homothetic spin.
    pub fn step(
        &mut self,
        cell: &mut PeriodicCell,
        p: &mut Particles,
        dt: f64,
        self_blocks: Option<&[SelfBlock]>,
        torques: bool,
    ) {
        cell.commit_vel_grad();
        let d_vel_grad = cell.vel_grad - self.prev_vel_grad;
        let changed = d_vel_grad != Mat3::zeros();
        let convective = self.homo_deform > 1;
        let homothetic = self.homo_deform > 0;
        let prev = self.prev_vel_grad;
        let r = (d_vel_grad - d_vel_grad.transpose()) * 0.5;
        let d_spin = crate::vec3::Vec3::new(-r[(1, 2)], r[(0, 2)], -r[(0, 1)]);
        let Particles {
            mass,
            inertia,
            pos,
            vel,
            ang_vel,
            force,
            torque,
            ..
        } = p;
        pos.par_iter_mut()
            .zip(vel.par_iter_mut())
            .zip(ang_vel.par_iter_mut())
            .enumerate()
            // A few microseconds of work per thousand bodies: split only where that pays for
            // waking another thread.
            .with_min_len(crate::par::MIN_BODIES_PER_TASK)
            .for_each(|(b, ((x, v), w))| {
                let m = mass[b];
                let f = force[b];
                let mut accel = crate::vec3::Vec3::new(f.x / m, f.y / m, f.z / m);
                if convective {
                    accel += mat_vec(&prev, v);
                }
                let t = torque[b];
                let i = inertia[b];
                let ang_accel = crate::vec3::Vec3::new(t.x / i, t.y / i, t.z / i);
                match self_blocks {
                    None => {
                        *v += accel * dt;
                        if torques {
                            *w += ang_accel * dt;
                        }
                    }
                    Some(blocks) => {
                        let (dv, dw) = blocks[b].solve(m, i, dt, accel * dt, ang_accel * dt);
                        *v += dv;
                        *w += dw;
                    }
                }
                if homothetic && changed {
                    *v += mat_vec(&d_vel_grad, x);
                }
                *x += *v * dt;
                if homothetic && changed {
                    *w += d_spin;
                }
            });
        self.prev_vel_grad = cell.vel_grad;
    }
}
