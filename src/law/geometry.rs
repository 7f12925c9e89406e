//! What the law reads of a pair's geometry: YADE's `ScGeom` (`pkg/dem/ScGeom.hpp`) as plain
//! data, with the two relative velocities that `Law2_ScGeom_ImplicitLubricationPhys::go` takes
//! from the bodies (YADE `pkg/dem/Lubrication.cpp`) already reduced to what the law uses.
//!
//! The engine's geometry stage fills it ([`crate::engine::geometry`], as
//! `Ig2_Sphere_Sphere_ScGeom::go` and `ScGeom::precompute` do); the law only reads it and never
//! looks at the bodies. The tangent plane turns with the normal from step to step: a tangential
//! vector carried by the pair (its shear force) is brought into the current plane by the two
//! small-angle rotations `orthonormal_axis = n_prev × n` and
//! `twist_axis = (dt/2) n_prev·(ω₁ + ω₂) n_prev` ([`ScGeom::rotate`]).

use super::formulas;
use crate::vec3::Vec3;

/// The geometry of one sphere pair at the current step, and its relative motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScGeom {
    /// Unit normal n from body 1 towards (the image of) body 2.
    pub normal: Vec3,
    /// R₁ + R₂ − distance \[m\]: positive when the spheres overlap; the undeformed gap is
    /// un = −penetration depth.
    pub penetration_depth: f64,
    /// Middle of the overlap (or of the gap) on the line of centres \[m\].
    pub contact_point: Vec3,
    /// Radius of body 1 \[m\].
    pub radius1: f64,
    /// Radius of body 2 \[m\].
    pub radius2: f64,
    /// Normal relative velocity u̇n = n · (v₂ + ω₂ × (c − x₂) − v₁ − ω₁ × (c − x₁)) at the
    /// contact point c, with the image velocity of body 2 (`ScGeom::getIncidentVel` without the
    /// ratchet correction, as Law2 takes it) \[m/s\].
    pub normal_velocity: f64,
    /// Relative angular velocity ω₂ − ω₁ [rad/s], which the roll and twist torques split.
    pub relative_spin: Vec3,
    /// Tangential relative displacement over the last step \[m\] (zero where the kernel has no
    /// tangential force).
    pub shear_inc: Vec3,
    /// Rotation vector of the twist of the tangent plane about the normal over the step.
    pub twist_axis: Vec3,
    /// Rotation vector that turns the previous normal into the current one (small angle).
    pub orthonormal_axis: Vec3,
}

impl ScGeom {
    /// The mean radius a = (R₁ + R₂)/2 \[m\].
    #[inline]
    pub fn mean_radius(&self) -> f64 {
        (self.radius1 + self.radius2) / 2.
    }

    /// Carry a tangential vector into the current tangent plane (`ScGeom::rotate`).
    #[inline]
    pub fn rotate(&self, v: &Vec3) -> Vec3 {
        formulas::rotate_with_pair(*v, &self.orthonormal_axis, &self.twist_axis)
    }
}
